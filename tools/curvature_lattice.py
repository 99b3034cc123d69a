"""Curvature of lattice discs (issue 9): the error of kernels.surface_tension against R / l0.

Particles at the cell centres (k + 1/2) l0 inside a circle of radius R (a drop, exact kappa = 1/R) or outside it
(a void, i.e. a bubble in the liquid, kappa = -1/R); the surface particles are eq. 11's (n* < beta n0). Prints
the mean and rms of kappa R - (+-1) over them and writes docs/boiling/curvature_lattice.png.

    python tools/curvature_lattice.py
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import warp as wp

from warp_mps import MPSParams
from warp_mps.surface_tension import interface_curvature


def lattice_disc(radius: float, l0: float, *, void: bool) -> np.ndarray:
    m = int(math.ceil(radius / l0)) + 8
    ix = (np.arange(-m, m) + 0.5) * l0
    gx, gy = np.meshgrid(ix, ix, indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    r = np.hypot(xy[:, 0], xy[:, 1])
    xy = xy[r >= radius] if void else xy[r < radius]
    x = np.zeros((len(xy), 3))
    x[:, :2] = xy
    return x


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--ratios", default="8,12,16,24,32", help="R / l0 values")
    parser.add_argument("--plot", default="docs/boiling/curvature_lattice.png", help="PNG path, or None")
    args = parser.parse_known_args()[0]
    wp.config.log_level = wp.LOG_WARNING
    l0 = 1.0e-4
    p = MPSParams(particle_spacing=l0)
    ratios = [float(r) for r in args.ratios.split(",")]
    table = {False: [], True: []}
    print("  R/l0  case    surface  mean kappa R   |mean err|   rms err (of 1/R)   rms err l0   max err (of 1/R)")
    for ratio in ratios:
        for void in (False, True):
            x = lattice_disc(ratio * l0, l0, void=void)
            out = interface_curvature(x, np.zeros(len(x), np.int8), p, device=args.device)
            r = np.hypot(x[:, 0], x[:, 1]) / l0
            sel = out["free_surface"] & (r < ratio + 4)
            sign = -1.0 if void else 1.0
            k = out["smoothed"][sel] * ratio * l0 * sign  # kappa R / (+-1): 1 exact
            mean, rms, worst = float(k.mean()), float(np.sqrt(np.mean((k - 1) ** 2))), float(np.abs(k - 1).max())
            table[void].append((ratio, mean, rms, worst))
            print(
                f"  {ratio:4g}  {'bubble' if void else 'drop':6s}  {sel.sum():7d}  {mean:12.4f}   {abs(mean - 1):10.4f}"
                f"   {rms:16.4f}   {rms / ratio:10.4f}   {worst:16.4f}"
            )
    if args.plot == "None":
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for void, marker in ((False, "o"), (True, "s")):
        a = np.array(table[void])
        name = "bubble (void disc)" if void else "drop (disc)"
        ax.loglog(a[:, 0], np.abs(a[:, 1] - 1.0), marker + "-", label=f"{name}: |mean kappa R - 1|")
        ax.loglog(a[:, 0], a[:, 2], marker + "--", label=f"{name}: rms of kappa R - 1")
    r = np.array(ratios)
    ax.loglog(r, 1.0 / r, "k:", label="l0 / R (mean bound of the tests)")
    ax.loglog(r, 0.014 * r, "k-.", lw=0.8, label="0.014 R / l0 (rms bound)")
    ax.set_xlabel("R / l0")
    ax.set_ylabel("relative error")
    ax.legend(fontsize=7)
    ax.set_title("Curvature of lattice discs (tools/curvature_lattice.py)")
    fig.tight_layout()
    fig.savefig(args.plot, dpi=110)


if __name__ == "__main__":
    main()
