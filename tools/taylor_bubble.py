"""Issue 9, item 5: a long 2D bubble rising in a vertical channel of water at rest, against the inviscid plane
Taylor bubble U = 0.23 sqrt(g h) (Garabedian 1957; Birkhoff & Carter 1957; Vanden-Broeck 1984), h the channel's
width (warp_mps.bubbles.taylor_run).

Water at 100 C (958 kg/m^3, nu 2.94e-7 m^2/s); h = 24 mm: Eo = rho g h^2 / sigma = 92 with water's sigma, so
surface tension is left out by default (--surface-tension adds it); N_f = sqrt(g h^3) / nu = 4e4: inviscid.
Prints the nose's history and the fitted rise velocity against the reference; writes taylor_bubble.png (nose
height against time, the fit and the reference slope) and taylor_bubble_frames.png to --out.

    PYTHONPATH=$PWD python tools/taylor_bubble.py [--spacing 0.001] [--set surface_gradient_matrix=true]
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

from warp_mps.bubbles import taylor_run  # noqa: E402
from warp_mps.cli import add_run_options, run_changes, wall_time_stop  # noqa: E402

wp.config.log_level = wp.LOG_WARNING

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--spacing", type=float, default=0.001, help="l0 [m]")
parser.add_argument("--width", type=float, default=0.024, help="h, the channel's width [m]")
parser.add_argument("--depth", type=float, default=0.24, help="water depth [m]")
parser.add_argument("--bubble-width", type=float, default=0.7, help="of h")
parser.add_argument("--bubble-length", type=float, default=2.0, help="of h")
parser.add_argument("--bottom", type=float, default=1.0, help="height of the bubble's bottom above the bed, of h")
parser.add_argument("--end-time", type=float, default=0.6, help="[s]")
parser.add_argument("--fit-start", type=float, default=0.15, help="[s]")
parser.add_argument("--time-step-max", type=float, default=4e-4, help="[s]")
parser.add_argument("--out", default="docs/boiling", help="folder of the two PNGs")
add_run_options(parser, "the rise")
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)  # fail now, not after the run

changes = run_changes(args)
t0 = time.time()
run = taylor_run(
    spacing=args.spacing,
    width=args.width,
    depth=args.depth,
    bubble_width=args.bubble_width,
    bubble_length=args.bubble_length,
    bottom=args.bottom,
    end_time=args.end_time,
    time_step_max=args.time_step_max,
    fit_start=args.fit_start,
    frames=6,
    device=args.device,
    changes=changes,
    stop=wall_time_stop(args.wall_limit),
)
if args.pickle:
    with open(args.pickle, "wb") as f:
        pickle.dump(dict(args=vars(args), run=run), f)
t, y = run["times"], run["nose"]
print(f"wall time {time.time() - t0:.0f} s, {run['steps']} steps, h / l0 = {args.width / args.spacing:.0f}")
print("   t [s]   nose [mm]   V_b / V_0   voids   V_2 / V_b")
for i in range(0, len(t), max(1, len(t) // 25)):
    print(f"  {t[i]:6.3f}   {y[i] * 1e3:8.2f}   {run['volume'][i] / run['volume'][0]:8.3f}   {run['count'][i]:5d}   "
          f"{run['second_volume'][i] / run['volume'][i]:7.3f}")  # fmt: skip
w = run["window"]
u, ref = run["rise_velocity"], run["reference"]
if w.any():
    print(f"fit {t[w][0]:.3f}-{t[w][-1]:.3f} s: U = {u:.4f} m/s (residual rms {run['fit_rms'] * 1e3:.2f} mm); "
          f"0.23 sqrt(g h) = {ref:.4f} m/s: U / reference = {u / ref:.3f}; Fr = U / sqrt(g h) = "
          f"{u / np.sqrt(9.81 * args.width):.3f}")  # fmt: skip
else:
    print("no fit window (the bubble split or the run ended before fit_start)")
late = t >= 0.2  # whatever the voids do: the nose's line fit from 0.2 s to the end (docs/boiling.md, session 11)
if late.sum() >= 5:
    u_late = np.polyfit(t[late], y[late], 1)[0]
    print(f"line fit over 0.2 s - {t[-1]:.3f} s: U = {u_late:.4f} m/s, U / reference = {u_late / ref:.3f}; "
          f"V_b / V_0 at the end {run['volume'][-1] / run['volume'][0]:.2f}")  # fmt: skip
fig, ax = plt.subplots(figsize=(5, 4))
ax.plot(t, y * 1e3, label="MPS: nose height")
if w.any():
    tw = t[w]
    ax.plot(tw, (y[w].mean() + u * (tw - tw.mean())) * 1e3, "--", label=f"fit: U = {u:.3f} m/s")
    ax.plot(tw, (y[w].mean() + ref * (tw - tw.mean())) * 1e3, ":", color="k",
            label=f"0.23 sqrt(g h) = {ref:.3f} m/s")  # fmt: skip
ax.set_xlabel("t [s]")
ax.set_ylabel("nose height [mm]")
ax.set_title(f"2D Taylor bubble, h = {args.width * 1e3:.0f} mm, h / l0 = {args.width / args.spacing:.0f}", fontsize=9)
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(f"{args.out}/taylor_bubble.png", dpi=120)
frames = run["frames"]
if frames:
    fig, axes = plt.subplots(1, len(frames), figsize=(1.3 * len(frames), 5), squeeze=False)
    for ax, (tf, x, kinds) in zip(axes[0], frames, strict=True):
        f = kinds == 0
        ax.scatter(x[f, 0] * 1e3, x[f, 1] * 1e3, s=0.1, c="tab:blue")
        ax.scatter(x[~f, 0] * 1e3, x[~f, 1] * 1e3, s=0.1, c="0.5")
        ax.set_aspect("equal")
        ax.set_title(f"{tf:.2f} s", fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(f"{args.out}/taylor_bubble_frames.png", dpi=150)
