"""A frame of the nucleate boiling scene with the thermal band (issue 9, item 1): the particles and the band's points
coloured by temperature, the band's inactive points (in the void, or within the sampling radius of an interface,
where the band follows the particles) marked. Looks at what the band does at the wall and at the bubble's foot.

    PYTHONPATH=$PWD python tools/band_frame.py --time 0.02 --png docs/boiling/band_frame.png
"""

import argparse

import numpy as np
import warp as wp

wp.config.log_level = wp.LOG_WARNING

from warp_mps import MPSSolver, build_scene  # noqa: E402
from warp_mps.boiling import scene_params  # noqa: E402
from warp_mps.boiling_analysis import run_boiling  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("--time", type=float, default=0.02, help="[s] of the frame")
parser.add_argument("--wall", type=float, default=110.0, help="T_w [C]")
parser.add_argument("--band", type=float, default=4.0, help="l0 / h_0")
parser.add_argument("--device", default="cpu")
parser.add_argument("--png", required=True)
args = parser.parse_args()

p = scene_params()
scene = build_scene("nucleate_boiling", p, wall_temperature=273.15 + args.wall, band_refinement=args.band)
s = MPSSolver(scene, p, device=args.device)
h = run_boiling(s, end_time=args.time)
print(f"t = {1e3 * s.time:.1f} ms, R_eq = {1e3 * h.radius[-1]:.3f} mm, {len(h.times)} steps")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

x = s.global_positions()
kinds = s.kinds.numpy()
t = s.thermal.numpy() - 273.15
b = s.thermal_band.numpy()
shown = b["role"] != 2
xb, tb, active = b["positions"][shown], b["temperature"][shown] - 273.15, b["active"][shown] == 1
coupled = s.thermal_band.coupled.numpy() != 0.0
core = b["role"] == 0
on = core & (b["active"] == 1)
heights = b["positions"][on, 1]
print(
    f"band: {on.sum()} of {core.sum()} core points active ({on.sum() / core.sum():.0%}), 90 % of them below "
    f"{1e3 * np.quantile(heights, 0.9):.2f} mm (core top {1e3 * scene.thermal_band.height:.2f} mm); "
    f"{coupled.sum()} particles take T from the band"
)
centre = scene.info["bubble_centre"]
fig, axes = plt.subplots(1, 2, figsize=(12, 3.9), gridspec_kw=dict(width_ratios=[1.6, 1]), layout="constrained")
norm = plt.Normalize(96.0, args.wall)
for ax, (x0, x1, y1) in zip(axes, [(0.0, 6.0, 3.0), (centre[0] * 1e3 - 1.6, centre[0] * 1e3 + 1.6, 2.0)], strict=True):
    fluid = kinds == 0
    sc = ax.scatter(
        1e3 * x[fluid, 0], 1e3 * x[fluid, 1], c=t[fluid], s=14, cmap="inferno", norm=norm, marker="o", edgecolors="none"
    )
    ax.scatter(
        1e3 * x[fluid & coupled, 0],
        1e3 * x[fluid & coupled, 1],
        s=16,
        facecolors="none",
        edgecolors="c",
        linewidths=0.3,
    )
    ax.scatter(1e3 * xb[active, 0], 1e3 * xb[active, 1], c=tb[active], s=1.2, cmap="inferno", norm=norm)
    ax.scatter(1e3 * xb[~active, 0], 1e3 * xb[~active, 1], s=1.2, c="tab:blue")
    walls = kinds != 0
    ax.scatter(1e3 * x[walls, 0], 1e3 * x[walls, 1], s=6, c="0.6")
    ax.set_xlim(x0, x1)
    ax.set_ylim(-0.3, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
axes[0].set_ylabel("y [mm]")
axes[0].set_title(
    f"T_w = {args.wall:g} C, t = {1e3 * s.time:.0f} ms; particles: circles (cyan rim: T from the band)", fontsize=9
)
axes[1].set_title("band points: dots (blue: following the particles)", fontsize=9)
fig.colorbar(sc, ax=axes, label="T [C]", shrink=0.9)
fig.savefig(args.png, dpi=140)
print("wrote", args.png)
