#!/usr/bin/env python3
"""SPH against Kerr for impact plates: settlement against time from plate.csv files that have
a kerr_settlement column (`tanah run impact_kerr` writes one).

usage: scripts/plot_kerr.py OUT.png LABEL=DIR/plate.csv [LABEL=DIR/plate.csv ...] [--start T]

The time axis starts at the plate's start T (default 0.2 s, as in impact and impact_kerr).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out, start, curves = argv[1], 0.2, []
    args = iter(argv[2:])
    for a in args:
        if a == "--start":
            start = float(next(args))
        else:
            label, path = a.split("=", 1)
            curves.append((label, path))
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for k, (label, path) in enumerate(curves):
        with open(path, newline="") as f:
            rows = [r for r in csv.DictReader(f) if float(r["t"]) >= start - 1e-9]
        if not rows or "kerr_settlement" not in rows[0]:
            sys.exit(f"{path}: no kerr_settlement column (the case needs [kerr])")
        t = [float(r["t"]) - start for r in rows]
        colour = f"C{k}"
        ax.plot(t, [1e3 * float(r["settlement"]) for r in rows], color=colour, label=f"{label}: SPH")
        ax.plot(t, [1e3 * float(r["kerr_settlement"]) for r in rows], color=colour, ls="--",
                label=f"{label}: Kerr")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("time since impact (s)")
    ax.set_ylabel("settlement (mm)")
    ax.invert_yaxis()
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv)
