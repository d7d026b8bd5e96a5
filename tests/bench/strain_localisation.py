#!/usr/bin/python3
"""Does the strain localise? (issue 18, the finite-size check)

  strain_localisation.py TRAJ [TRAJ ...] [--from 0.20] [--to 0.30] [--cell 4] [--png OUT]

For each trajectory (biaxial-load output, forward snapshots), the deviatoric strain accumulated
between the forward snapshots nearest eps11 = FROM and TO, coarse-grained on square cells of about
CELL mean diameters: particle displacements in reduced (cell) coordinates, unwrapped with the
image flags, minus their mean, averaged per cell; their central-difference gradient plus the
cell's own (affine, logarithmic) strain gives the local strain tensor of each cell; the local
deviatoric strain sqrt(((e11 - e22) / 2)^2 + e12^2) is divided by the affine one.

A shear band is a line of cells that strains more than the rest. In a periodic cell a persistent
band must close on itself: along a row, a column or a diagonal of the grid. The 'band index' is
the largest mean over such lines (rows, columns, both diagonal families) of the normalised map,
and its null is the same maximum over random permutations of the map's cells (200, seeded): a
band gives an index well above the null's 95th percentile; a homogeneous, noisy field does not.
Prints a Markdown table; --png draws the maps.
"""
import argparse, os, sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from benchlib import h5_input  # noqa: E402

PROG = "strain_localisation.py"


def local_strain(path, e_from, e_to, cell):
    with h5_input(path, PROG, "biaxial-load trajectory") as f:
        eps = f["frames/strain"][:, 0]
        fw = f["frames/phase"][:] == f["frames/phase"][0]
        pick = lambda e: int(np.argmin(np.where(fw, np.abs(eps - e), np.inf)))
        t0, t1 = pick(e_from), pick(e_to)
        if t1 <= t0:
            raise SystemExit(f"{PROG}: {path}: no forward snapshots spanning eps11 {e_from:g}-{e_to:g}")
        P, I, B = f["particles/all/position/value"], f["particles/all/image/value"], f["particles/all/box/edges/value"]
        L0, L1 = B[t0], B[t1]
        ds = (P[t1] + I[t1] * L1) / L1 - (P[t0] + I[t0] * L0) / L0  # non-affine motion, reduced coordinates
        u = (ds - ds.mean(0)) * L1
        x = P[t1]
        d_mean = 2.0 * float(np.mean(f["particles/all/radius"][:]))
        strains = (float(eps[t0]), float(eps[t1]))
    nb = max(4, int(round(min(L1) / (cell * d_mean))))
    ix = np.floor(x[:, 0] / L1[0] * nb).astype(int) % nb
    iy = np.floor(x[:, 1] / L1[1] * nb).astype(int) % nb
    U = np.zeros((nb, nb, 2))
    C = np.zeros((nb, nb))
    np.add.at(U, (ix, iy), u)
    np.add.at(C, (ix, iy), 1)
    U /= np.maximum(C, 1)[:, :, None]
    grad = lambda A, ax, h: (np.roll(A, -1, ax) - np.roll(A, 1, ax)) / (2 * h)
    hx, hy = L1[0] / nb, L1[1] / nb
    a11, a22 = np.log(L1[0] / L0[0]), np.log(L1[1] / L0[1])
    e11 = a11 + grad(U[:, :, 0], 0, hx)
    e22 = a22 + grad(U[:, :, 1], 1, hy)
    e12 = 0.5 * (grad(U[:, :, 0], 1, hy) + grad(U[:, :, 1], 0, hx))
    dev = np.sqrt(0.25 * (e11 - e22) ** 2 + e12 ** 2) / (0.5 * abs(a11 - a22))
    return dev, strains, float(L1[0] / d_mean), nb


def band_index(D):
    n = D.shape[0]
    i, j = np.indices(D.shape)
    lines = [D.mean(0), D.mean(1),
             np.bincount(((i + j) % n).ravel(), D.ravel()) / n,
             np.bincount(((i - j) % n).ravel(), D.ravel()) / n]
    return max(float(v.max()) for v in lines) / float(D.mean())


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("traj", nargs="+")
    ap.add_argument("--from", dest="e_from", type=float, default=0.20)
    ap.add_argument("--to", dest="e_to", type=float, default=0.30)
    ap.add_argument("--cell", type=float, default=4.0, help="coarse-graining cell, in mean diameters")
    ap.add_argument("--png")
    a = ap.parse_args()
    rng = np.random.default_rng(1)
    print(f"Local deviatoric strain over the forward snapshots nearest eps11 = {a.e_from:g} and {a.e_to:g}, "
          f"cells of ~{a.cell:g} mean diameters, normalised by the cell's affine deviatoric strain.\n")
    print("| trajectory | N | L / d_mean | cells | eps11 from-to | sd | 95th pct | max | band index | null 95th pct |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    maps = []
    for p in a.traj:
        D, (ea, eb), Ld, nb = local_strain(p, a.e_from, a.e_to, a.cell)
        if D.shape[0] != D.shape[1]:
            raise SystemExit(f"{PROG}: {p}: grid {D.shape} is not square")
        null = [band_index(rng.permutation(D.ravel()).reshape(D.shape)) for _ in range(200)]
        with h5_input(p, PROG, "biaxial-load trajectory") as f:
            n = f["particles/all/radius"].shape[0]
        print(f"| {p} | {n} | {Ld:.0f} | {nb} x {nb} | {100 * ea:.1f}-{100 * eb:.1f} % | {D.std():.2f} | "
              f"{np.percentile(D, 95):.2f} | {D.max():.2f} | {band_index(D):.3f} | {np.percentile(null, 95):.3f} |")
        maps.append((p, D))
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, len(maps), figsize=(4.2 * len(maps), 3.8), squeeze=False)
        for k, (p, D) in enumerate(maps):
            im = ax[0, k].imshow(D.T, origin="lower", vmin=0, vmax=2.5, cmap="magma")
            ax[0, k].set_title("/".join(os.path.abspath(p).split("/")[-3:]), fontsize=8)
            ax[0, k].set_xticks([])
            ax[0, k].set_yticks([])
        fig.colorbar(im, ax=ax[0, :].tolist(), label="local / affine deviatoric strain")
        tmp = a.png + ".tmp.png"
        fig.savefig(tmp, dpi=90)
        os.replace(tmp, a.png)


if __name__ == "__main__":
    main()
