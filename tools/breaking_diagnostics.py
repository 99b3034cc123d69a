"""Why a sweep case does not break: crest height and crest speed / celerity along the tank, from one run.

    python tools/breaking_diagnostics.py --slope 0.1 --period 1.2 --resolution 15

Bins the tank in x (width h); in each bin, over the run after the ramp, prints the highest surface elevation
(the envelope of eta) and the largest u_crest / sqrt(g (d + eta)) seen there (the onset criterion of
warp_mps.breaking is 0.85).
"""

import argparse
import math

import numpy as np
import warp as wp

from warp_mps import MPSParams, MPSSolver, build_scene
from warp_mps.analysis import main_body
from warp_mps.breaking import bed_height
from warp_mps.cli import parse_set_options
from warp_mps.run import simulate

parser = argparse.ArgumentParser()
parser.add_argument("--slope", type=float, default=0.1)
parser.add_argument("--period", type=float, default=1.2)
parser.add_argument("--wave-height", type=float, default=0.05)
parser.add_argument("--depth", type=float, default=0.15)
parser.add_argument("--resolution", type=int, default=15)
parser.add_argument("--device", default="cpu")
parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="MPSParams field")
args = parser.parse_args()
wp.config.log_level = wp.LOG_WARNING

changes, _ = parse_set_options("wave_breaking", args.set)
p = MPSParams(particle_spacing=args.depth / args.resolution, **changes)
scene = build_scene(
    "wave_breaking", p, slope=args.slope, wave_period=args.period, wave_height=args.wave_height, water_depth=args.depth
)
solver = MPSSolver(scene, p, device=args.device)
m = scene.wall_motion
toe, shore = scene.info["toe"], scene.info["shoreline"]
end = m.ramp_time + shore / m.group_velocity + 1.5 * args.period
edges = np.arange(0.0, shore + args.depth, args.depth)
eta_max = np.full(len(edges) - 1, -np.inf)
ratio_max = np.zeros(len(edges) - 1)
l0 = p.particle_spacing


def on_frame(s, k):
    if s.time < m.ramp_time:
        return
    snap = s.snapshot()
    x, v, kinds = snap["positions"], snap["velocities"], snap["kinds"]
    body = main_body(x, kinds, l0)
    xb, yb, ub = x[body, 0], x[body, 1], v[body, 0]
    b = np.digitize(xb, edges) - 1
    for i in range(len(edges) - 1):
        sel = b == i
        if not sel.any():
            continue
        top = np.argmax(np.where(sel, yb, -np.inf))
        eta = yb[top] + 0.5 * l0 - args.depth
        d = max(args.depth - float(bed_height(np.array([xb[top]]), toe, args.slope)[0]), l0)
        near = sel & (np.abs(xb - xb[top]) < 1.5 * l0) & (yb > yb[top] - 1.5 * l0)
        c = math.sqrt(p.gravity * max(d + eta, l0))
        eta_max[i] = max(eta_max[i], eta)
        ratio_max[i] = max(ratio_max[i], float(ub[near].max()) / c)


simulate(solver, end_time=end, frame_dt=0.02, on_frame=on_frame)
print(f"slope {args.slope}, T {args.period} s, H {args.wave_height} m, h/l0 {args.resolution}: toe x = {toe:.2f} m")
print("| x [m] | still depth [m] | max eta [m] | max eta / (H/2) | max u_crest / c |")
print("|---|---|---|---|---|")
for i in range(len(edges) - 1):
    xc = 0.5 * (edges[i] + edges[i + 1])
    d = args.depth - float(bed_height(np.array([xc]), toe, args.slope)[0])
    relative = eta_max[i] / (0.5 * args.wave_height)
    print(f"| {xc:.2f} | {d:.3f} | {eta_max[i]:.4f} | {relative:.2f} | {ratio_max[i]:.2f} |")
