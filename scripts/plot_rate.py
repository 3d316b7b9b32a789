#!/usr/bin/env python3
"""Load-settlement curves of several plate.csv files on one figure (a loading-rate study).

usage: scripts/plot_rate.py OUT.png LABEL=PLATE.csv [LABEL=PLATE.csv ...]
needs: matplotlib
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for arg in argv[2:]:
        label, path = arg.split("=", 1)
        rows = list(csv.DictReader(open(path)))
        s = [float(r["settlement"]) for r in rows]
        p = [float(r["pressure"]) / 1e3 for r in rows]
        ax.plot(s, p, label=label)
    ax.set_xlabel("settlement (m)")
    ax.set_ylabel("mean contact pressure (kPa)")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(argv[1], dpi=110)


if __name__ == "__main__":
    main(sys.argv)
