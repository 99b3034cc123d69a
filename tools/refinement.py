"""Local refinement at a heated wall (issue 7, item 5; docs/mafl.md): 24 computing points over the half-space,
row spacing growing by a constant ratio away from the wall, against uniform rows at the same count.

    OPENBLAS_NUM_THREADS=1 python tools/refinement.py [--device cpu] [--out docs/mafl/refinement.png]
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import warp as wp  # noqa: E402

from warp_mps.thermal_validation import np_erf, run_refined_half_space  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--out", default="docs/mafl/refinement.png")
    args = parser.parse_args()
    wp.config.log_level = wp.LOG_WARNING
    print("| wall | Laplacian | rows | stretch | h at the wall [mm] | steps | L2 error / dT | max error / dT |")
    print("|---|---|---|---|---|---|---|---|")
    cases = [("fixed", "mps", 24, 1.0), ("fixed", "least_squares", 48, 1.0)]
    cases += [("fixed", "least_squares", 24, s) for s in (1.0, 1.05, 1.1, 1.15)]
    cases += [("image", "mps", 24, 1.0)] + [("image", "least_squares", 24, s) for s in (1.0, 1.02, 1.05, 1.1)]
    results = {}
    for wall, lap, rows, stretch in cases:
        r = run_refined_half_space(rows=rows, stretch=stretch, laplacian=lap, wall=wall, device=args.device)
        results[wall, lap, rows, stretch] = r
        print(
            f"| {wall} | {lap} | {rows} | {stretch:g} | {r.first_spacing * 1e3:.3f} | {r.steps} | "
            f"{r.l2_error:.3e} | {r.max_error:.3e} |"
        )
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    y = np.linspace(0, 0.03, 300)
    for k, (wall, stretches) in enumerate((("fixed", (1.0, 1.1)), ("image", (1.0, 1.02)))):
        ax[k].plot(y * 1e3, 373.15 - 80.0 * np_erf(y / 0.02), "k-", label="exact")
        for s, mk in zip(stretches, "os", strict=True):
            r = results[wall, "least_squares", 24, s]
            ax[k].plot(r.y * 1e3, r.temperature, mk, mfc="none", label=f"24 rows, ratio {s:g} (L2 {r.l2_error:.1e})")
        ax[k].set_xlim(0, 30)
        ax[k].set_xlabel("y [mm]")
        ax[k].set_ylabel("T [K]")
        ax[k].set_title(f"{wall} wall rows, least-squares Laplacian")
        ax[k].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
