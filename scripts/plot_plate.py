#!/usr/bin/env python3
"""Load-settlement plot of one or more plate.csv files (tanah run ... writes them).

usage: scripts/plot_plate.py OUT.png LABEL=DIR/plate.csv [LABEL=DIR/plate.csv ...] [--ref Q_PA=LABEL]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [float(r["settlement"]) for r in rows], [float(r["pressure"]) / 1e3 for r in rows]


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out, refs, curves = argv[1], [], []
    args = iter(argv[2:])
    for a in args:
        if a == "--ref":
            q, label = next(args).split("=", 1)
            refs.append((float(q) / 1e3, label))
        else:
            label, path = a.split("=", 1)
            curves.append((label, path))
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    for label, path in curves:
        s, q = read(path)
        ax.plot(s, q, label=label, lw=1.4)
    for q, label in refs:
        ax.axhline(q, color="k", ls="--", lw=0.9, label=label)
    ax.set_xlabel("settlement (m)")
    ax.set_ylabel("mean contact pressure (kPa)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)


if __name__ == "__main__":
    main(sys.argv)
