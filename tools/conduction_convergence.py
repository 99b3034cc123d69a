"""Conduction convergence of the energy equation (eq. 3, Laplacian model eq. 8): half-space erf and steady plate.

    OPENBLAS_NUM_THREADS=1 python tools/conduction_convergence.py [--device cpu] [--out docs/mafl/conduction.png]

Prints the L2 errors and observed orders quoted in docs/mafl.md and draws the profiles and the convergence plot.
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import warp as wp  # noqa: E402

from warp_mps import MPSParams  # noqa: E402
from warp_mps.thermal_validation import np_erf, observed_orders, run_half_space, run_steady_plate  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--out", default="docs/mafl/conduction.png")
    args = parser.parse_args()
    wp.config.log_level = wp.LOG_WARNING
    half = [run_half_space(r, device=args.device) for r in (4, 8, 16)]
    plate = [run_steady_plate(r, device=args.device) for r in (8, 16, 32)]
    mirror = [run_half_space(r, device=args.device, params=MPSParams(thermal_wall="mirror")) for r in (4, 8, 16)]
    for name, rs in (
        ("half-space erf", half),
        ("half-space erf, thermal_wall = mirror", mirror),
        ("steady plate", plate),
    ):
        orders = observed_orders(rs)
        print(f"{name}:")
        for k, r in enumerate(rs):
            order = f"{orders[k - 1]:.2f}" if k else "-"
            print(
                f"  resolution {r.resolution:3d}  l0 = {r.particle_spacing * 1e3:.3f} mm  steps {r.steps:5d}  "
                f"L2 {r.l2_error:.3e}  max {r.max_error:.3e}  order {order}"
            )
    # effective Dirichlet position of the half-space: the shift d of the erf that fits each run best
    for wall, r in [("fixed", r) for r in half] + [("mirror", r) for r in mirror]:
        shifts = np.linspace(-1.5, 1.5, 301)
        errs = [
            np.sqrt(np.mean((r.temperature - (373.15 - 80.0 * np_erf((r.y + s * r.particle_spacing) / 0.02))) ** 2))
            for s in shifts
        ]
        k = int(np.argmin(errs))
        print(
            f"  half-space {r.resolution} ({wall}): best-fit boundary {shifts[k]:.2f} l0 below the wall surface, "
            f"L2 {errs[k] / 80:.2e}"
        )

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    y = np.linspace(0.0, 0.04, 200)
    ax[0].plot(y * 1e3, 373.15 - 80.0 * np_erf(y / 0.02), "k-", lw=1.5, label="exact (erf)")
    for r, mk in zip(half, "os^", strict=True):
        order = np.argsort(r.y)
        ax[0].plot(r.y[order] * 1e3, r.temperature[order], mk, ms=3, mfc="none", label=f"L / l0 = {r.resolution}")
    ax[0].set_xlim(0, 40)
    ax[0].set_xlabel("y above the wall surface [mm]")
    ax[0].set_ylabel("T [K]")
    ax[0].set_title("half-space, sqrt(alpha t) = L = 10 mm, wall 373.15 K")
    ax[0].legend()
    for rs, mk, name in (
        (half, "o-", "half-space (fixed wall particles)"),
        (mirror, "^-", "half-space (mirrored wall particles)"),
        (plate, "s-", "steady plate (exact wall data)"),
    ):
        h = np.array([r.particle_spacing for r in rs])
        e = np.array([r.l2_error for r in rs])
        ax[1].loglog(h * 1e3, e, mk, label=name)
        for p_, ls in ((1, ":"), (2, "--")):
            ax[1].loglog(h * 1e3, e[0] * (h / h[0]) ** p_, "k" + ls, lw=0.7)
    ax[1].set_xlabel("l0 [mm]")
    ax[1].set_ylabel("L2 error / dT")
    ax[1].set_title("convergence (dotted: order 1, dashed: order 2)")
    ax[1].legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
