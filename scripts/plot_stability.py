#!/usr/bin/env python3
"""Stability maps from `tanah stability` output: one panel per case, a row per scheme and
kernel, each tried solver.cfl marked by its class; the case's default cfl as a dashed line.

    python3 scripts/plot_stability.py out/stability/dam_break out/stability/column_collapse ... \
        -o docs/images/stability_maps.png
"""
import argparse, json, math, os
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

STYLE = {"stable": ("o", "#2a9d3f"), "unphysical": ("s", "#e9a227"), "diverged": ("X", "#c0392b"), "refused": ("_", "#777777")}

ap = argparse.ArgumentParser()
ap.add_argument("dirs", nargs="+")
ap.add_argument("-o", "--out", default="stability_maps.png")
a = ap.parse_args()
n = len(a.dirs)
cols = 2 if n > 1 else 1
rows = math.ceil(n / cols)
fig, axes = plt.subplots(rows, cols, figsize=(6.4 * cols, 3.0 * rows), squeeze=False)
for ax, d in zip(axes.flat, a.dirs):
    m = json.load(open(os.path.join(d, "stability.json")))
    combos = [(e["scheme"], e["kernel"]) for e in m["edges"]]
    for y, (s, k) in enumerate(combos):
        for r in m["runs"]:
            if r["key"] is None and r["scheme"] == s and r["kernel"] == k:
                mk, c = STYLE[r["class"]]
                ax.plot(r["cfl"], y, mk, color=c, ms=8)
        e = m["edges"][y]
        if e["largest_stable_cfl"] is not None:
            ax.plot([0, e["largest_stable_cfl"]], [y, y], "-", color="#2a9d3f", lw=1, alpha=0.5)
    ax.axvline(m["edges"][0]["default_cfl"], ls="--", color="k", lw=1)
    ax.set_yticks(range(len(combos)), [f"{s} / {k}" for s, k in combos], fontsize=8)
    ax.set_xlim(0, 1.05)
    ax.set_xlabel("solver.cfl")
    ax.set_title(f"{m['case']} ({m['until']:g} s per run)", fontsize=10)
for ax in list(axes.flat)[n:]:
    ax.axis("off")
handles = [plt.Line2D([], [], marker=mk, color=c, ls="", ms=8, label=k) for k, (mk, c) in STYLE.items()]
fig.legend(handles=handles, loc="lower center", ncol=4, frameon=False)
fig.tight_layout(rect=(0, 0.06, 1, 1))
fig.savefig(a.out, dpi=110)
print("wrote", a.out)
