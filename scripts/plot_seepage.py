#!/usr/bin/env python3
"""Pore pressure and plastic strain of a seepage snapshot (a .vtu that tanah wrote).

usage: scripts/plot_seepage.py SNAPSHOT.vtu OUT.png [XMIN XMAX YMIN YMAX]
needs: meshio, matplotlib
"""
import sys

import matplotlib
import meshio
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    m = meshio.read(argv[1])
    d = {k: (v.ravel() if v.shape[1] == 1 else v) for k, v in m.point_data.items()}
    x, kind = m.points, d["kind"]
    soil, water, wall = kind == 2, kind == 0, kind == 1
    fig, ax = plt.subplots(2, 1, figsize=(11, 8))
    a = ax[0].scatter(x[soil, 0], x[soil, 1], c=d["pore_pressure"][soil] / 1e3, s=4, cmap="viridis")
    plt.colorbar(a, ax=ax[0], label="pore pressure (kPa)")
    ax[0].set_title("pore pressure at the soil particles")
    a = ax[1].scatter(x[soil, 0], x[soil, 1], c=d["plastic_strain"][soil], s=4, cmap="magma", vmax=np.percentile(d["plastic_strain"][soil], 99))
    plt.colorbar(a, ax=ax[1], label="plastic strain")
    ax[1].set_title("accumulated plastic strain")
    for a in ax:
        a.scatter(x[wall, 0], x[wall, 1], c="0.6", s=2)
        a.set_aspect("equal")
        if len(argv) >= 7:
            a.set_xlim(float(argv[3]), float(argv[4]))
            a.set_ylim(float(argv[5]), float(argv[6]))
    plt.tight_layout()
    plt.savefig(argv[2], dpi=80)


if __name__ == "__main__":
    main(sys.argv)
