"""The thermal band against the half space (issue 9, item 1; docs/boiling.md, "Computing points concentrated in the
boundary layer"): a still pool on a wall raised by 14 K, with the particles alone and with the band at several
refinements, from a step at t = 0 (a layer 1.8 l0 thick at 0.05 s) and in the nucleate boiling scene's developed layer
(t_w = 0.7 s, 6.8 l0 thick). Prints the table and plots the profiles at the end of the step case.

    PYTHONPATH=$PWD python tools/band_conduction.py --png docs/boiling/band_profile.png
"""

import argparse
import math
import time

import numpy as np
import warp as wp

wp.config.log_level = wp.LOG_WARNING

from warp_mps.thermal_band import band_pool_conduction  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("--refinements", default="1,2,4,8", help="l0 / h_0 values (1: the particles alone)")
parser.add_argument("--device", default="cpu")
parser.add_argument("--png", default=None, help="plot of the step case's profiles")
args = parser.parse_args()

cases = [("step, 0.05 s", dict(waiting=0.0, end_time=0.05)), ("t_w = 0.7 s, +20 ms", dict(waiting=0.7, end_time=0.02))]
profiles = {}
print(
    "| case | band l0 / h_0 | steps | heat / half space | heat / exact T at the particles | max error / dT (particles) "
    "| max error / dT (band) | wall [s] |"
)
print("|---|---|---|---|---|---|---|---|")
for label, kw in cases:
    for r in (float(v) for v in args.refinements.split(",")):
        start = time.perf_counter()
        res = band_pool_conduction(r, device=args.device, **kw)
        wall = time.perf_counter() - start
        band = "-" if r <= 1 else f"{r:g}"
        band_error = "-" if r <= 1 else f"{res.band_max_error:.4f}"
        print(
            f"| {label} | {band} | {res.steps} | {res.heat_ratio:.4f} | {res.sampled_ratio:.4f} | "
            f"{res.max_error:.4f} | {band_error} | {wall:.1f} |"
        )
        if kw["waiting"] == 0.0:
            s = res.solver
            f = s.kinds.numpy() == 0
            x = s.global_positions()
            profiles[r] = (x[f, 1], s.thermal.numpy()[f], s.thermal_band.numpy() if s.thermal_band else None, s.time)

if args.png:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.special import erfc

    from warp_mps.boiling import boiling_params
    from warp_mps.thermal import thermal_diffusivity

    alpha = thermal_diffusivity(boiling_params())
    fig, ax = plt.subplots(figsize=(7, 4.5))
    t_end = next(iter(profiles.values()))[3]
    yy = np.linspace(0.0, 6e-4, 300)
    ax.plot(1e3 * yy, 14.0 * erfc(yy / (2 * math.sqrt(alpha * t_end))), "k-", lw=1, label="exact (half space)")
    marks = {1.0: "o", 2.0: "s", 4.0: "^", 8.0: "v"}
    for r, (y, t, band, _) in profiles.items():
        order = np.argsort(y)
        label = "particles alone" if r <= 1 else f"particles, band l0/h_0 = {r:g}"
        ax.plot(1e3 * y[order], t[order] - 369.15, marks.get(r, "x"), ms=3, alpha=0.5, label=label)
        if band is not None and r == max(profiles):
            core = band["role"] == 0
            ax.plot(
                1e3 * band["positions"][core, 1],
                band["temperature"][core] - 369.15,
                ".",
                ms=1.5,
                color="tab:red",
                alpha=0.3,
                label=f"band points (l0/h_0 = {r:g})",
            )
    ax.set_xlim(0, 0.6)
    ax.set_xlabel("height above the heated wall [mm]")
    ax.set_ylabel("T - T_b [K]")
    ax.set_title(f"Still pool, wall raised 14 K at t = 0, t = {1e3 * t_end:.0f} ms (l0 = 0.1 mm)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.png, dpi=130)
    print("wrote", args.png)
