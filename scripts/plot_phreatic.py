#!/usr/bin/env python3
"""The phreatic surface of a seepage_embankment snapshot against Casagrande's basic parabola.

usage: scripts/plot_phreatic.py SNAPSHOT.vtu OUT.png H D X_TOE DX
  H the upstream water depth, D the parabola's d, X_TOE the downstream toe (its focus), DX the
  spacing; the surface is the top of each dam column's saturated water + DX/2.
needs: meshio, matplotlib
"""
import sys

import matplotlib
import meshio
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) < 7:
        sys.exit(__doc__)
    h, d, x_toe, dx = (float(a) for a in argv[3:7])
    m = meshio.read(argv[1])
    kind = m.point_data["kind"].ravel()
    x = m.points
    soil, water, wall = kind == 2, kind == 0, kind == 1
    y0 = np.hypot(d, h) - d
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.scatter(x[wall, 0], x[wall, 1], c="k", s=2)
    ax.scatter(x[soil, 0], x[soil, 1], c="tan", s=5, label="soil")
    ax.scatter(x[water, 0], x[water, 1], c="tab:blue", s=2, alpha=0.5, label="water")
    # the top water particle of each soil column
    cols = np.unique(np.round(x[soil, 0] / dx).astype(int))
    xs, ys = [], []
    for c in cols:
        xc = c * dx
        in_col = water & (np.abs(x[:, 0] - xc) < dx)
        soil_col = soil & (np.abs(x[:, 0] - xc) < 0.5 * dx)
        if in_col.any() and soil_col.any():
            # the saturated column: up from the base while the water particles stay within two
            # spacings of each other (a lone drop above the surface does not count)
            ys_col = np.sort(x[in_col, 1])
            top = ys_col[0]
            for y in ys_col[1:]:
                if y - top > 2.0 * dx:
                    break
                top = y
            if top <= x[soil_col, 1].max() + dx:
                xs.append(xc)
                ys.append(top + 0.5 * dx)
    ax.plot(xs, ys, "o-", c="navy", ms=3, label="phreatic surface (SPH)")
    xp = np.linspace(x_toe - d, x_toe, 200)
    ax.plot(xp, np.sqrt(y0 * y0 + 2 * y0 * (x_toe - xp)), "r--", label="Casagrande's basic parabola")
    ax.set_aspect("equal")
    ax.set_xlim(-0.2, x_toe + 0.3)
    ax.set_ylim(-0.05, 0.5)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)


if __name__ == "__main__":
    main(sys.argv)
