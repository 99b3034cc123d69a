"""The still tank under tools/bubble_rise.py's bubble (issue 9, item 5, session 7): its MPS pressure around the place
where the bubble is cut in, against rho g (h - y), at a few times of the settling run.

Water 958 kg/m^3, nu 2.94e-7 m^2/s, tank 80 mm wide, 150 mm deep (rise_run's); the band is 20-50 mm above the bed
within 20 mm of the centre line (the R = 10 mm bubble's place; scaled with --depth and --width), h the mean height of
the top row + l0 / 2. Prints
the band's mean ratio, its scatter, h and the count of eq. 11's free-surface rows more than 4 l0 inside the liquid
(where they hold P = 0 against the hydrostatic rho g (h - y)) at each time, and where the motion is: the fastest
fluid speed, the share of the kinetic energy in the top fifth of the liquid, and the share of the vertical velocity
1-6 l0 under the surface that alternates from one lattice column to the next, row by row and half by half (1: every
column moves against its neighbours; ~0.2 for random motion of ~10 particles a row and half).

    PYTHONPATH=$PWD python tools/still_tank_pressure.py --spacing 0.002 --time-step-max 8e-4 --times 0.2 0.3 0.4
    PYTHONPATH=$PWD python tools/still_tank_pressure.py --set particle_shifting=0.03 --set radius_laplacian=2.1
    PYTHONPATH=$PWD python tools/still_tank_pressure.py --width 0.04 --time-step-max 2e-4 --lid --times 0.04 0.08

--solved-wall-layers N makes the first N wall layers solved (kind wall) and the rest dummies (the scene: 1);
--lid closes the tank on the water with 4 lattice layers (the first solved), so there is no free surface, and the
band's ratio is then (P - P of the top 3 fluid rows) / (rho g dy) (session 8).
"""

import argparse
import dataclasses

import numpy as np
import warp as wp

from warp_mps.bubbles import rise_tank
from warp_mps.cli import parse_param_options
from warp_mps.solver import MPSSolver

wp.config.log_level = wp.LOG_WARNING

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--spacing", type=float, default=0.002, help="l0 [m]")
parser.add_argument("--time-step-max", type=float, default=8.0e-4, help="[s] (rise_run's cap)")
parser.add_argument("--times", type=float, nargs="+", default=[0.2, 0.3, 0.4, 0.5, 0.6], help="[s]")
parser.add_argument("--depth", type=float, default=0.15)
parser.add_argument("--width", type=float, default=0.08)
parser.add_argument("--device", default="cpu")
parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="any other MPSParams field")
parser.add_argument("--solved-wall-layers", type=int, default=1, help="wall layers in the pressure solve (1-3)")
parser.add_argument("--lid", action="store_true", help="close the tank on the water: no free surface")
args = parser.parse_args()
if not 1 <= args.solved_wall_layers <= 3:
    parser.error("--solved-wall-layers: 1 to 3 (a 4th solved layer would be a free-surface row at the outside)")

l0 = args.spacing
scene, p = rise_tank(
    l0, width=args.width, depth=args.depth, time_step_max=args.time_step_max, changes=parse_param_options(args.set)
)
x0, kinds = scene.positions, scene.kinds.copy()
outside = np.maximum.reduce([-x0[:, 0], x0[:, 0] - args.width, -x0[:, 1]])  # distance out of the inner tank
kinds[(kinds == 2) & (np.ceil(outside / l0 - 1e-6) <= args.solved_wall_layers)] = 1
positions = x0
if args.lid:  # side walls cut at the water's top, 4 lattice rows over it (the first solved inside the tank)
    keep = (kinds == 0) | (x0[:, 1] < args.depth)
    lx = (np.arange(int(round(args.width / l0)) + 8) - 3.5) * l0
    ly = args.depth + (np.arange(4) + 0.5) * l0
    gx, gy = np.meshgrid(lx, ly, indexing="ij")
    lid = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1).astype(np.float32)
    lid_kinds = np.where((gy.ravel() < args.depth + l0) & (gx.ravel() > 0) & (gx.ravel() < args.width), 1, 2)
    positions = np.concatenate([x0[keep], lid])
    kinds = np.concatenate([kinds[keep], lid_kinds.astype(np.int8)])
scene = dataclasses.replace(scene, positions=positions, velocities=np.zeros_like(positions), kinds=kinds)
solver = MPSSolver(scene, p, device=args.device)
print(f"h / l0 = {args.depth / l0:.0f}, {scene.particle_count} particles, dt <= {args.time_step_max:g} s, {args.set}")
for t in args.times:
    solver.advance_to(t)
    snap = solver.snapshot()
    x, pressure, fluid = snap["positions"], snap["pressure"], snap["kinds"] == 0
    top = np.sort(x[fluid, 1])[-int(round(args.width / l0)) :].mean() + 0.5 * l0
    # the R = 10 mm bubble's place in rise_run's tank, 20-50 mm up and 20 mm either side, scaled with the tank
    y = x[:, 1] / args.depth
    band = fluid & (y > 0.02 / 0.15) & (y < 0.05 / 0.15) & (np.abs(x[:, 0] - 0.5 * args.width) < 0.25 * args.width)
    if args.lid:  # no P = 0 surface: the pressure difference to the top fluid rows
        rows = fluid & (x[:, 1] > args.depth - 3.0 * l0)
        ratio = (pressure[band] - pressure[rows].mean()) / (p.density * p.gravity * (x[rows, 1].mean() - x[band, 1]))
    else:
        ratio = pressure[band] / (p.density * p.gravity * (top - x[band, 1]))
    # eq. 11's rows inside the liquid: P = 0 where the hydrostatic pressure is rho g (h - y)
    inner = (
        fluid
        & (snap["free_surface"] != 0)
        & (x[:, 1] < top - 4.0 * l0)
        & (np.abs(x[:, 0] - 0.5 * args.width) < 0.5 * args.width - 4.0 * l0)
    )
    # where the motion is: the fastest fluid speed, the kinetic energy's share in the top fifth of the liquid, and
    # how much of the vertical motion 1-6 l0 under the surface alternates from one lattice column to the next
    speed = np.linalg.norm(snap["velocities"][fluid], axis=1)
    xf = x[fluid]
    top_share = (speed[xf[:, 1] > 0.8 * top] ** 2).sum() / max((speed**2).sum(), 1e-300)
    under = (xf[:, 1] < top - 0.5 * l0) & (xf[:, 1] > top - 6.5 * l0)
    vy = snap["velocities"][fluid][under, 1]
    column = np.floor(xf[under, 0] / l0).astype(int)
    row = np.floor((top - xf[under, 1]) / l0).astype(int)
    parity = 1.0 - 2.0 * (column % 2)
    # per row and per half of the tank (the mode is mirror-symmetric about the centre line, so its parity flips there)
    half = (xf[under, 0] > 0.5 * args.width).astype(int)
    key = 2 * row + half
    alternating = np.abs(np.bincount(key, weights=vy * parity)).sum()
    odd_even = alternating / max(np.abs(vy).sum(), 1e-300)
    print(
        f"t = {t:.2f} s: P / rho g (h - y) over the band {ratio.mean():.4f} (scatter {ratio.std():.4f}, "
        f"{band.sum()} particles); h = {1e3 * top:.2f} mm; free-surface rows 4 l0 inside the liquid: {inner.sum()}; "
        f"max |u| {speed.max():.4f} m/s, KE in the top fifth {top_share:.2f}, column-alternating share of v_y under "
        f"the surface {odd_even:.2f}"
    )
