"""Still water at a fine resolution, printed every 0.1 s: mean bottom pressure, largest speed, largest pressure.

    python tools/still_water_history.py --resolution 55 --courant 0.1 --time-step-max 1e-3

Shows the sloshing instability of docs/tradeoff.md (h/l0 = 55, tank 0.2 m x 0.2 m of water).
"""

import argparse

import numpy as np
import warp as wp

from warp_mps import MPSParams, MPSSolver, build_scene
from warp_mps.run import simulate

parser = argparse.ArgumentParser()
parser.add_argument("--resolution", type=int, default=55, help="h / l0")
parser.add_argument("--courant", type=float, default=0.1)
parser.add_argument("--time-step-max", type=float, default=1e-3)
parser.add_argument("--end-time", type=float, default=1.5)
parser.add_argument("--device", default="cpu")
parser.add_argument("--preconditioner", default="jacobi", choices=["jacobi", "multigrid"])
parser.add_argument("--cg-tolerance", type=float, default=1e-6)
args = parser.parse_args()
wp.config.log_level = wp.LOG_WARNING

depth = 0.2
p = MPSParams(
    particle_spacing=depth / args.resolution,
    courant=args.courant,
    time_step_max=args.time_step_max,
    pressure_preconditioner=args.preconditioner,
    cg_tolerance=args.cg_tolerance,
)
scene = build_scene("still_water", p, water_depth=depth, tank_width=depth, tank_height=1.25 * depth)
solver = MPSSolver(scene, p, device=args.device)
fluid = scene.kinds == 0
rho_g_h = p.density * p.gravity * depth


def on_frame(s, k):
    snap = s.snapshot()
    y, pr = snap["positions"][fluid, 1], snap["pressure"][fluid]
    bottom = pr[y < 2 * p.particle_spacing].mean()
    speed = np.linalg.norm(snap["velocities"][fluid], axis=1).max()
    print(
        f"t = {s.time:.2f} s, step {s.step_index}: bottom p / rho g h = {bottom / rho_g_h:.3f}, "
        f"max |u| = {speed:.3g} m/s, max p / rho g h = {pr.max() / rho_g_h:.2f}",
        flush=True,
    )


simulate(solver, end_time=args.end_time, frame_dt=0.1, on_frame=on_frame)
