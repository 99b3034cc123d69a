"""Wave gauge of the wave tank: measured height and period against the request, with a plot.

`python tools/wave_gauge.py --device cpu --out docs/breaking/wave_gauge.png` (h/l0 = 15, H = 0.06 m,
T = 1.2 s, 2nd-order Stokes wavemaker; ~3 min on the CPU). The window is the one of
tests/test_wave_breaking.py::test_waves_as_asked.
"""

import argparse
import json

import matplotlib
import numpy as np
import warp as wp

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from warp_mps import MPSParams, MPSSolver, build_scene  # noqa: E402
from warp_mps.analysis import surface_elevation, wave_statistics  # noqa: E402
from warp_mps.run import simulate  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("--device", default=None)
parser.add_argument("--resolution", type=int, default=15)
parser.add_argument("--wave-height", type=float, default=0.06)
parser.add_argument("--wave-period", type=float, default=1.2)
parser.add_argument("--wavemaker", default="stokes2")
parser.add_argument("--out", default="docs/breaking/wave_gauge.png")
args = parser.parse_args()
wp.config.log_level = wp.LOG_WARNING

h, H, T = 0.15, args.wave_height, args.wave_period
p = MPSParams(particle_spacing=h / args.resolution)
scene = build_scene("wave_breaking", p, wave_height=H, wave_period=T, water_depth=h, wavemaker=args.wavemaker)
solver = MPSSolver(scene, p, device=args.device)
gauges = (2 * h, 4 * h)
times, eta = [], []


def on_frame(s, k):
    snap = s.snapshot()
    times.append(s.time)
    eta.append([surface_elevation(snap["positions"], snap["kinds"], x, p.particle_spacing, h) for x in gauges])


m = scene.wall_motion
shore = scene.info["shoreline"]
summary = simulate(solver, end_time=m.gauge_window(0.0, shore)[1] + T, frame_dt=0.02, on_frame=on_frame)
t = np.array(times)
eta = np.array(eta)
fig, ax = plt.subplots(figsize=(8, 3.4))
report = {"request": {"H": H, "T": T}, "wavemaker": args.wavemaker, "h_over_l0": args.resolution}
for g, x in enumerate(gauges):
    t0, t1 = m.gauge_window(x, shore)
    st = wave_statistics(t, eta[:, g], t0, t1, smooth=0.1 * T)
    report[f"x={x:.2f}"] = {
        "window": [t0, t1],
        **{k: st[k] for k in ("waves", "height", "period", "heights", "periods")},
    }
    ax.plot(t, eta[:, g] * 100, lw=1, label=f"x = {x:.2f} m: H = {st['height'] * 100:.2f} cm, T = {st['period']:.3f} s")
    ax.axvspan(t0, t1, color=f"C{g}", alpha=0.08)
ax.axhline(0, color="k", lw=0.5)
ax.set(
    xlabel="t [s]",
    ylabel="eta [cm]",
    title=f"Wave gauges, requested H = {H * 100:g} cm, T = {T:g} s ({args.wavemaker})",
)
ax.legend(fontsize=8, loc="lower right")
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(args.out, dpi=110)
report["steps"] = summary.steps
report["wall_seconds"] = summary.wall_seconds
print(json.dumps(report))
