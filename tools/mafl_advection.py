"""MAFL convection of a pulse and a step, Eulerian points, flow at 30 deg to the lattice (docs/mafl.md).

    OPENBLAS_NUM_THREADS=1 python tools/mafl_advection.py [--device cpu] [--out docs/mafl/advection.png]

Prints L2 / L1 error, numerical diffusion D / (|u| l0), overshoot and peak for every scheme (limiter off and
on) and plots the fields along the flow through the pulse / step centre.
"""

from __future__ import annotations

import argparse
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import warp as wp  # noqa: E402

from warp_mps.mafl_validation import run_oblique_advection  # noqa: E402

CASES = [("upwind", False), ("quick", False), ("quickest", False), ("quick", True), ("quickest", True)]


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--out", default="docs/mafl/advection.png")
    args = parser.parse_args()
    wp.config.log_level = wp.LOG_WARNING
    results = {}
    print("| profile | scheme | limiter | L2 error | L1 error | D / (abs(u) l0) | overshoot | peak |")
    print("|---|---|---|---|---|---|---|---|")
    for profile in ("pulse", "step"):
        for scheme, limiter in CASES:
            r = run_oblique_advection(scheme, profile, device=args.device, limiter=limiter)
            results[profile, scheme, limiter] = r
            l1 = float(np.abs(r.phi - r.exact)[r.window].mean())
            print(
                f"| {profile} | {scheme} | {'ULTIMATE' if limiter else 'off'} | {r.l2_error:.4f} | {l1:.4f} | "
                f"{r.diffusion:.4f} | {r.overshoot:.4f} | {r.peak:.3f} |"
            )
    theta = math.radians(30.0)
    e = np.array([math.cos(theta), math.sin(theta)])
    n = np.array([-e[1], e[0]])
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2))
    for k, profile in enumerate(("pulse", "step")):
        ref = results[profile, "upwind", False]
        centre = np.array([0.25, 0.2]) + 0.3 * e
        rel = ref.positions[:, :2] - centre
        s, lat = rel @ e, rel @ n
        line = ref.window & (np.abs(lat) < 0.006)  # the points nearest the line through the centre
        order = np.argsort(s[line])
        ax[k].plot(s[line][order] * 100, ref.exact[line][order], "k-", lw=1.5, label="exact")
        for (scheme, limiter), style in zip(CASES, ["o-", "x-", "s-", "+--", "^--"], strict=True):
            if scheme == "quick" and not limiter and profile == "step":
                continue  # off the scale (2.1)
            r = results[profile, scheme, limiter]
            label = scheme + (" + ULTIMATE" if limiter else "")
            ax[k].plot(s[line][order] * 100, r.phi[line][order], style, ms=3, lw=0.8, label=label)
        ax[k].set_xlabel("distance along the flow from the exact centre [cm] (l0 = 1 cm)")
        ax[k].set_ylabel("phi")
        ax[k].set_title(f"{profile}: 30 l0 at 30 deg to the lattice, C = 0.25, Eulerian points")
        ax[k].set_xlim(-15, 15)
        ax[k].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
