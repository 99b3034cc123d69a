"""Issue 9, items 1 and 5: a liquid layer resting on a vapour layer (warp_mps.rayleigh_taylor), the roof of a
rising bubble in isolation. Prints the first mode's amplitude against linear theory, the roof's roughness and the
particles rained into the void; fits the growth rate; writes rayleigh_taylor.png (amplitude and rain against time)
and rayleigh_taylor_frames.png to --out.

    PYTHONPATH=$PWD python tools/rayleigh_taylor.py [--spacing 5e-4] [--width 0.024] [--surface-tension 0.0589] \
        [--set kinematic_viscosity=8.83e-6]
"""

import argparse
import os
import pickle
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import warp as wp  # noqa: E402

from warp_mps.cli import add_run_options, run_changes, wall_time_stop  # noqa: E402
from warp_mps.rayleigh_taylor import fitted_growth_rate, roof_run  # noqa: E402

wp.config.log_level = wp.LOG_WARNING

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--spacing", type=float, default=5e-4, help="l0 [m]")
parser.add_argument("--width", type=float, default=0.024, help="W, the tank's width [m]: the first mode k = pi / W")
parser.add_argument("--depth", type=float, default=0.0, help="H, the layer's depth [m] (0: W)")
parser.add_argument("--gap", type=float, default=0.0, help="G, the void's height [m] (0: W / 4)")
parser.add_argument("--amplitude", type=float, default=0.0, help="a_0 [m] of the underside's cos (0: W / 25)")
parser.add_argument("--end-time", type=float, default=0.12, help="[s]")
parser.add_argument("--settle", type=float, default=0.1, help="[s] of settling before the cut")
parser.add_argument("--time-step-max", type=float, default=4e-4, help="[s]")
parser.add_argument("--frames", type=int, default=6, help="snapshots evenly over the run, plotted")
parser.add_argument("--out", default="docs/boiling", help="folder of the two PNGs")
add_run_options(parser)
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)  # fail now, not after the run

changes = run_changes(args)
depth = args.depth or args.width
gap = args.gap or 0.25 * args.width
amplitude = args.amplitude or 0.04 * args.width
t0 = time.time()
run = roof_run(
    spacing=args.spacing,
    width=args.width,
    depth=depth,
    gap=gap,
    amplitude=amplitude,
    end_time=args.end_time,
    settle=args.settle,
    time_step_max=args.time_step_max,
    frames=args.frames,
    device=args.device,
    changes=changes,
    stop=wall_time_stop(args.wall_limit),
)
if args.pickle:
    with open(args.pickle, "wb") as f:
        pickle.dump(dict(args=vars(args), run=run), f)
t, a, theory = run["times"], run["mode"], run["theory"]
n2 = run["n2"][0]
if n2 == 0.0:
    kind = "is neutral (no gravity, no surface tension)"
elif n2 > 0.0:
    kind = f"grows at n = {np.sqrt(n2):.2f} / s"
else:
    kind = f"oscillates at {np.sqrt(-n2):.2f} / s"
ended = {"end_time": "", "filled": " (the liquid closed the void)", "stopped": " (the wall-time limit)"}[run["ended"]]
print(f"wall time {time.time() - t0:.0f} s, {run['steps']} steps to t = {t[-1]:.4f} s{ended}, "
      f"W / l0 = {args.width / args.spacing:.0f}; linear theory: the first mode {kind}")  # fmt: skip
print("   t [s]   a_1 [mm]   theory [mm]   roughness [mm]   rained   V_b / V_0   voids   p_b [Pa]   m_v / m_v0  vented")
m0 = run["vapour_mass"][0]
for i in range(0, len(t), max(1, len(t) // 25)):
    print(f"  {t[i]:6.4f}   {a[i] * 1e3:7.3f}   {theory[i] * 1e3:9.3f}   {run['roughness'][i] * 1e3:12.3f}   "
          f"{run['rain'][i]:6d}   {run['volume'][i] / run['volume'][0]:8.3f}   {run['count'][i]:5d}   "
          f"{run['pressure'][i]:8.1f}   {run['vapour_mass'][i] / m0:9.3f}   {run['vented'][i] / m0:6.3f}")  # fmt: skip
fit = fitted_growth_rate(run, args.width)
if fit is not None:
    n, n_theory, (ta, tb) = fit
    print(f"ln a_1 fitted over {ta:.4f}-{tb:.4f} s: slope {n:.2f} / s, linear theory's over the same times "
          f"{n_theory:.2f} / s (ratio {n / n_theory:.3f})")  # fmt: skip
else:
    print("no growth-rate fit (linear theory does not grow from 1.5 a_0 to 0.3 / k by the end, or a_1 <= 0 there)")
wet = np.flatnonzero(run["rain"] > 5)
print("more than 5 particles rained by t = " + (f"{t[wet[0]]:.4f} s" if wet.size else "(never)"))

fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
axes[0].plot(t, a * 1e3, label="MPS: a_1")
axes[0].plot(t, theory * 1e3, "--", color="k", label="linear theory")
axes[0].set_xlabel("t [s]")
axes[0].set_ylabel("first mode's amplitude [mm]")
reach = 1.3 * np.nanmax(np.abs(a)) * 1e3  # the linear theory runs on past the void's height: keep MPS's range
axes[0].set_ylim(-reach, reach)
axes[0].axhline(gap * 1e3, color="0.6", lw=0.8, ls=":")  # a_1 = G: the roof's trough reaches the bed
axes[0].legend(fontsize=7)
axes[1].plot(t, run["rain"], label="particles in the void")
axes[1].plot(t, run["roughness"] / args.spacing, label="roughness / l0")
axes[1].set_xlabel("t [s]")
axes[1].legend(fontsize=7)
fig.suptitle(f"liquid on vapour, W = {args.width * 1e3:g} mm, W / l0 = {args.width / args.spacing:.0f}, "
             f"sigma = {args.surface_tension:g} N/m {' '.join(args.set)}", fontsize=8)  # fmt: skip
fig.tight_layout()
fig.savefig(f"{args.out}/rayleigh_taylor.png", dpi=120)
frames = run["frames"]
if frames:
    top = (gap + depth) * 1e3 + 2.0  # the liquid and a little above: the tank is 50 mm taller
    fig, axes = plt.subplots(1, len(frames), figsize=(2.0 * len(frames), 2.6), squeeze=False)
    for ax, (tf, x, kinds) in zip(axes[0], frames, strict=True):
        f = kinds == 0
        ax.scatter(x[f, 0] * 1e3, x[f, 1] * 1e3, s=0.2, c="tab:blue")
        ax.scatter(x[~f, 0] * 1e3, x[~f, 1] * 1e3, s=0.2, c="0.5")
        ax.set_aspect("equal")
        ax.set_ylim(-1.5, top)
        ax.set_title(f"{tf * 1e3:.1f} ms", fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(f"{args.out}/rayleigh_taylor_frames.png", dpi=150)
