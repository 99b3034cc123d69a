"""Frames around the breaking point of a wave-tank HDF5 run, zoomed on the beach, coloured by speed.

`python tools/plot_breaking.py wave_breaking.h5 --out docs/img/wave_breaking.png` (finds the onset with
warp_mps.breaking.classify_breaking and draws four frames from it, every --step frames).
"""

import argparse
import json

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from warp_mps.breaking import classify_breaking  # noqa: E402
from warp_mps.h5part import frame_count, read_frame  # noqa: E402
from warp_mps.wavemaker import make_motion  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("h5")
parser.add_argument("--out", default="docs/img/wave_breaking.png")
parser.add_argument("--step", type=int, default=4, help="frames between panels")
args = parser.parse_args()

frames = [read_frame(args.h5, k) for k in range(frame_count(args.h5))]
first = frames[0]
opt = json.loads(__import__("h5py").File(args.h5, "r").attrs["scene_options"])
l0 = first["particle_spacing"]
motion = make_motion(
    opt["wavemaker"], opt["wave_height"], opt["wave_period"], opt["water_depth"], ramp_periods=opt["ramp_periods"]
)
result = classify_breaking(
    [(f["time"], f["positions"], f["velocities"], f["kind"]) for f in frames],
    spacing=l0,
    depth=opt["water_depth"],
    toe=opt["flat_length"],
    slope=opt["slope"],
    period=opt["wave_period"],
    wavelength=motion.wavelength,
    t_min=motion.ramp_time,
    wave_height=opt["wave_height"],
)
print(result)
k0 = int(np.argmin([abs(f["time"] - result.time) for f in frames])) - args.step
fig, axes = plt.subplots(4, 1, figsize=(9, 7.5), sharex=True)
for ax, k in zip(axes, range(k0, k0 + 4 * args.step, args.step), strict=True):
    f = frames[min(k, len(frames) - 1)]
    x = f["positions"]
    speed = np.linalg.norm(f["velocities"], axis=1)
    win = (x[:, 0] > result.x - 0.6) & (x[:, 0] < result.x + 0.4)
    fluid = win & (f["kind"] == 0)
    wall = win & (f["kind"] != 0)
    ax.scatter(x[wall, 0], x[wall, 1], s=6, c="0.6", marker="s", linewidths=0)
    sc = ax.scatter(x[fluid, 0], x[fluid, 1], s=9, c=speed[fluid], cmap="viridis", vmin=0, vmax=1.2, linewidths=0)
    ax.set_aspect("equal")
    ax.set_ylim(-0.02, opt["water_depth"] + 1.6 * opt["wave_height"])
    ax.set_title(f"t = {f['time']:.2f} s", fontsize=9)
fig.colorbar(sc, ax=axes.tolist(), shrink=0.6, label="speed [m/s]")
axes[-1].set_xlabel("x [m]")
fig.suptitle(
    f"Breaking on a 1/{1 / opt['slope']:.0f} slope: H = {opt['wave_height']} m, T = {opt['wave_period']} s; onset "
    f"t = {result.time:.2f} s, x = {result.x:.2f} m, d_b = {result.depth * 100:.1f} cm, "
    f"H_b = {result.height * 100:.1f} cm ({result.kind})",
    fontsize=9,
)
fig.savefig(args.out, dpi=110, bbox_inches="tight")
print(args.out)
