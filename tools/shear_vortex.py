"""Does the particle system resist shear like a solid? A divergence-free cell vortex in a still tank (session 9,
docs/stability.md "The grid-scale velocity filter, measured").

The tank of the validation's still water, W x H = 0.1 x 0.1 m of water at l0 = 5 mm (h/l0 = 20, 400 fluid
particles), from the lattice, gets the velocity of the stream function psi = sin(pi x / W) sin(pi y / H), scaled to
--speed at most: its normal velocity is zero on the walls, the bed and the free surface, so the surface stays flat
and no wave is made. A liquid has no restoring force for it: the vortex only decays (viscously). An elastic solid
turns it back (the amplitude changes sign and oscillates). Prints the mode's amplitude A(t), the projection of the
fluid's velocities on the same field at their current positions, over its initial value, and the rms speed.

    PYTHONPATH=$PWD python tools/shear_vortex.py [--set velocity_filter=0.1] [--set gravity=0]
"""

import argparse

import numpy as np
import warp as wp

from warp_mps import MPSParams, MPSSolver
from warp_mps.cli import parse_param_options
from warp_mps.scenes import build_scene

wp.config.log_level = wp.LOG_WARNING

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--spacing", type=float, default=0.005, help="l0 [m]")
parser.add_argument("--speed", type=float, default=0.05, help="the vortex's largest speed [m/s]")
parser.add_argument("--end-time", type=float, default=1.0)
parser.add_argument("--every", type=float, default=0.05, help="[s] between printed amplitudes")
parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="MPSParams field")
parser.add_argument("--device", default="cpu")
args = parser.parse_args()

W = H = 0.1
p = MPSParams(particle_spacing=args.spacing).replace(**parse_param_options(args.set))
scene = build_scene("still_water", p, water_depth=H, tank_width=W, tank_height=1.5 * H)
solver = MPSSolver(scene, p, device=args.device)
fluid = scene.kinds == 0


def vortex(xy: np.ndarray) -> np.ndarray:
    """u = d psi / dy, v = -d psi / dx of psi = sin(pi x / W) sin(pi y / H), scaled to args.speed at most."""
    sx, sy = np.pi * xy[:, 0] / W, np.pi * xy[:, 1] / H
    u = np.zeros((len(xy), 3), np.float32)
    u[:, 0] = np.sin(sx) * np.cos(sy) / H
    u[:, 1] = -np.cos(sx) * np.sin(sy) / W
    return u * (args.speed / np.abs(u[:, :2]).max())


velocities = solver.velocities.numpy()
velocities[fluid] = vortex(scene.positions[fluid])
solver.velocities.assign(velocities)
print(f"{fluid.sum()} fluid particles, l0 = {args.spacing} m, --set {args.set}")
print("   t [s]    A / A_0   rms |u| [m/s]")
for t in np.arange(args.every, args.end_time + 1e-9, args.every):
    solver.advance_to(float(t))
    snap = solver.snapshot()
    x, u = snap["positions"][fluid], snap["velocities"][fluid]
    mode = vortex(x)
    amplitude = float((u * mode).sum() / (mode * mode).sum())
    print(f"  {t:6.2f}   {amplitude:+7.3f}   {np.sqrt((u**2).sum(axis=1).mean()):.4f}")
