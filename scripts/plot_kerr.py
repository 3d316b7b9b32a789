#!/usr/bin/env python3
"""SPH against Kerr for impact plates: settlement against time from plate.csv files that have
a kerr_settlement column (`tanah run impact_kerr` writes one).

usage: scripts/plot_kerr.py OUT.png LABEL=DIR/plate.csv [LABEL=DIR/plate.csv ...] [--start T]
           [--model LABEL=K,M,V ...]

--model draws the Kerr closed form of a block of mass M (kg/m) hitting a strip of stiffness
K (N/m2) at V (m/s), g = 9.81 (e.g. with the stiffness `tanah kerr --fit` found).

LABEL is the text before the first `=`.

The time axis starts at the plate's start T (default 0.2 s, as in impact and impact_kerr).
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def impact(stiff, mass, speed, g, t):
    """Settlement of a block on a tensionless spring (src/kerr/mod.rs, Impact::settlement)."""
    w = math.sqrt(stiff / mass)
    ws = mass * g / stiff
    tc = (math.pi + 2.0 * math.atan2(ws * w, speed)) / w
    tau = t % (tc + 2.0 * speed / g)
    if tau <= tc:
        return ws * (1.0 - math.cos(w * tau)) + speed / w * math.sin(w * tau)
    s = tau - tc
    return -speed * s + 0.5 * g * s * s


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out, start, curves, models = argv[1], 0.2, [], []
    args = iter(argv[2:])
    for a in args:
        if a == "--start":
            start = float(next(args))
        elif a == "--model":
            label, kmv = next(args).split("=", 1)
            models.append((label, [float(x) for x in kmv.split(",")]))
        else:
            label, path = a.split("=", 1)
            curves.append((label, path))
    fig, ax = plt.subplots(figsize=(9.5, 4.2))
    drawn = []
    for k, (label, path) in enumerate(curves):
        with open(path, newline="") as f:
            rows = [r for r in csv.DictReader(f) if float(r["t"]) >= start - 1e-9]
        if not rows or "kerr_settlement" not in rows[0]:
            sys.exit(f"{path}: no kerr_settlement column (the case needs [kerr])")
        t = [float(r["t"]) - start for r in rows]
        colour = f"C{k}"
        ax.plot(t, [1e3 * float(r["settlement"]) for r in rows], color=colour, label=f"{label}: SPH")
        kerr = [1e3 * float(r["kerr_settlement"]) for r in rows]
        peak = max(kerr)
        if all(abs(peak - d) > 1e-3 * peak for d in drawn):  # the same model for several runs: once
            drawn.append(peak)
            ax.plot(t, kerr, color=colour, ls="--", label=f"{label}: Kerr")
    t_end = max(float(r) for r in [0.0] + [t[-1]])
    for label, (stiff, mass, speed) in models:
        ts = [t_end * i / 600 for i in range(601)]
        ax.plot(ts, [1e3 * impact(stiff, mass, speed, 9.81, x) for x in ts], color="0.3", ls=":", label=label)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("time since impact (s)")
    ax.set_ylabel("settlement (mm)")
    ax.invert_yaxis()
    ax.grid(alpha=0.3)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv)
