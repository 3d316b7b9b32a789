#!/usr/bin/env python3
"""The validation figures from the curves `tanah validate` writes next to validation.json.

    tanah validate dam_break column_collapse --out out/validate
    python3 scripts/plot_validation.py out/validate docs/images

draws dam_break_martin_moyce.png (the front on the anchored clock and the residual height at
the wall on the measured clock against Martin & Moyce 1952) and column_collapse_deposit.png (the final deposit
against the points digitised from Bui et al. 2008). Needs matplotlib.
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def dam_break(src, dst):
    hist = rows(src / "dam_break_history.csv")
    ref = rows(src / "dam_break_reference.csv")
    t_anch = [float(r["T_anchored"]) for r in hist]
    t_raw = [float(r["T_sim"]) for r in hist]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.plot(t_anch, [float(r["Z"]) for r in hist], label="tanah, clock anchored at Z = 1.44, T = 1.19")
    a.plot(t_raw, [float(r["Z"]) for r in hist], "--", color="grey", label="tanah, t = 0 at release")
    pts = [(float(r["T"]), float(r["value"])) for r in ref if r["table"] == "front"]
    a.plot(*zip(*pts), "o", color="k", label="Martin & Moyce 1952, Table 2 (n² = 2)")
    a.plot([1.19], [1.44], "x", color="r", ms=10, label="anchor")
    a.set(xlabel="T = t √(2g/a)", ylabel="Z = z/a", xlim=(0, 3.6), ylim=(1, 4.5), title="surge front")
    a.legend(fontsize=8)
    sqrt2 = 2 ** 0.5
    b.plot([t / sqrt2 for t in t_raw], [float(r["H"]) for r in hist], label="tanah, t = 0 at release")
    pts = [(float(r["T"]) / sqrt2, float(r["value"])) for r in ref if r["table"] == "height"]
    b.plot(*zip(*pts), "o", color="k", label="Martin & Moyce 1952, Table 6 (n² = 2)")
    b.axvspan(0, 1.84, color="#eee", zorder=0, label="bounded, τ ≤ 1.84")
    b.set(xlabel="τ = t √(g/a)", ylabel="H = h/(2a)", xlim=(0, 3.6), ylim=(0, 1.05),
          title="residual height at the wall")
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(dst / "dam_break_martin_moyce.png", dpi=110)


def collapse(src, dst):
    prof = rows(src / "column_collapse_deposit.csv")
    pts = rows(src / "column_collapse_points.csv")
    fig, a = plt.subplots(figsize=(9, 3))
    a.fill_between([0, 0.2], [0.1, 0.1], color="#eee", label="initial column")
    a.plot([float(r["x"]) for r in prof], [float(r["thickness"]) for r in prof], label="tanah, final deposit")
    a.plot([float(r["x"]) for r in pts], [float(r["h_exp"]) for r in pts], "o", color="k",
           label="experiment (Bui et al. 2008, ±3 mm)")
    a.axhline(0.002, color="grey", lw=0.5, ls=":")
    a.set(xlabel="x (m) from the wall", ylabel="h (m)", xlim=(0, 0.6), ylim=(0, 0.11), aspect="equal",
          title="column collapse: final deposit")
    a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(dst / "column_collapse_deposit.png", dpi=110)


if __name__ == "__main__":
    src, dst = Path(sys.argv[1]), Path(sys.argv[2] if len(sys.argv) > 2 else "docs/images")
    if (src / "dam_break_history.csv").exists():
        dam_break(src, dst)
    if (src / "column_collapse_deposit.csv").exists():
        collapse(src, dst)
