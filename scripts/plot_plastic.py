#!/usr/bin/env python3
"""Accumulated plastic strain of one snapshot (log scale), walls and plate in grey: the
failure mechanism of a plate load test.

usage: scripts/plot_plastic.py SNAPSHOT.vtu OUT.png
"""
import sys

import matplotlib
import meshio
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    m = meshio.read(argv[1])
    kind = m.point_data["kind"].ravel()
    plastic = m.point_data["plastic_strain"].ravel()
    x = m.points
    soil = kind == 2
    fig, ax = plt.subplots(figsize=(8, 3.4), dpi=110)
    sc = ax.scatter(x[soil, 0], x[soil, 1], c=np.log10(plastic[soil] + 1e-4), s=1.5, cmap="viridis", vmin=-4, vmax=0)
    ax.scatter(x[~soil, 0], x[~soil, 1], c="0.55", s=1.5)
    ax.set_aspect("equal")
    fig.colorbar(sc, ax=ax, label="log10 plastic strain", shrink=0.8)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.tight_layout()
    fig.savefig(argv[2])


if __name__ == "__main__":
    main(sys.argv)
