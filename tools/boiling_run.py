"""Run the nucleate boiling scene (issue 9, engineer C) and save its histories (warp_mps.boiling_analysis) and frames.

    PYTHONPATH=$PWD python tools/boiling_run.py --wall 110 --end-time 0.08 --out /tmp/boil110.npz
    PYTHONPATH=$PWD python tools/boiling_plots.py /tmp/boil106.npz /tmp/boil110.npz /tmp/boil114.npz

Prints the equivalent radius every 5 ms, the departure (if any) against Fritz, and the heat split at the end.
"""

import argparse
import pickle
import time

import numpy as np
import warp as wp

from warp_mps import MPSSolver, build_scene
from warp_mps.boiling import RELEASE_TIME_RATIO, VISCOSITY_FACTOR, fritz_departure_diameter
from warp_mps.boiling_analysis import DEPARTURE_HOLD, departure, run_boiling, run_params
from warp_mps.cli import parse_param_options
from warp_mps.solver import SimulationDiverged

wp.config.log_level = wp.LOG_WARNING

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--wall", type=float, default=110.0, help="T_w [C]")
parser.add_argument("--end-time", type=float, default=0.08)
parser.add_argument("--frame-dt", type=float, default=2.0e-3)
parser.add_argument("--spacing", type=float, default=1.0e-4)
parser.add_argument("--viscosity-factor", type=float, default=VISCOSITY_FACTOR)
parser.add_argument(
    "--release-time-ratio", type=float, default=RELEASE_TIME_RATIO, help="tau alpha / l0^2 (0: engineer B's rule)"
)
parser.add_argument("--land-on-frames", action="store_true", help="steps shortened to land on each frame (advance_to)")
parser.add_argument("--unbalanced-start", action="store_true", help="balanced_start = False (the first slice's start)")
parser.add_argument("--contact-angle", type=float, default=45.0, help="[deg], in the liquid (the paper's: 45)")
parser.add_argument("--vent-fragments", action="store_true", help="bubble_keep_fragment_vapour = False (B's rule)")
parser.add_argument(
    "--band", type=float, default=1.0, help="thermal band refinement l0 / h_0 (warp_mps.thermal_band; 1: no band)"
)
parser.add_argument("--band-height", type=float, default=None, help="top of the band's core [m] (default: the scene's)")
parser.add_argument("--out", type=str, required=True, help="pickle of histories and frames")
parser.add_argument("--device", default="cpu", help="Warp device (cpu, cuda:0)")
parser.add_argument("--wall-limit", type=float, default=0.0, help="[s] of wall time, then the run stops (0: none)")
parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="any other MPSParams field")
args = parser.parse_args()

# the rule tools/boiling_tracks.py and boiling_plots.py rebuild it by (the pickle keeps these arguments)
run_args = {**vars(args), **parse_param_options(args.set)}
p = run_params({"args": run_args})
run_args["thermal_wall"] = p.thermal_wall  # the pickle names it (run_params reads older ones as "fixed")
scene = build_scene(
    "nucleate_boiling",
    p,
    wall_temperature=273.15 + args.wall,
    balanced_start=not args.unbalanced_start,
    contact_angle=args.contact_angle,
    band_refinement=args.band,
    band_height=args.band_height,
)
solver = MPSSolver(scene, p, device=args.device)
print(
    f"T_w = {args.wall} C, t_w = {scene.info['waiting_time']:.4f} s, layer 2 sqrt(alpha t_w) = "
    f"{1e3 * scene.info['boundary_layer']:.3f} mm, {scene.particle_count} particles, nu = {p.kinematic_viscosity:.3g}, "
    f"tau = {p.interface_release_time:.4g} s"
    + (
        f", band: {solver.thermal_band.layout.count} points, h_0 = {1e6 * scene.thermal_band.wall_spacing:.1f} um"
        if solver.thermal_band
        else ""
    )
)
start = time.perf_counter()
failure = None
try:
    deadline = start + args.wall_limit
    h = run_boiling(
        solver,
        end_time=args.end_time,
        frame_dt=args.frame_dt,
        land_on_frames=args.land_on_frames,
        stop=(lambda: time.perf_counter() > deadline) if args.wall_limit > 0 else None,
    )
except SimulationDiverged as exc:
    h, failure = exc.history, str(exc)
    print("DIVERGED:", failure)
wall = time.perf_counter() - start
a = h.arrays()
for t_print in np.arange(0.005, args.end_time + 1e-9, 0.005):
    k = int(np.searchsorted(a["times"], t_print - 1e-12))
    if k < len(a["times"]):
        print(
            f"t = {1e3 * a['times'][k]:5.1f} ms: R_eq = {1e3 * a['radius'][k]:.3f} mm, centroid y = "
            f"{1e3 * a['centroid'][k][1]:.3f} mm, touching {bool(a['touching'][k])}, bubbles {a['count'][k]}"
        )
fritz = 0.5 * fritz_departure_diameter(p, args.contact_angle)
k = departure(a["times"], a["touching"], hold=DEPARTURE_HOLD)
if k is None:
    print(f"no departure by t = {1e3 * a['times'][-1]:.1f} ms (Fritz: R_d = {1e3 * fritz:.3f} mm)")
else:
    print(
        f"departure at t = {1e3 * a['times'][k]:.2f} ms, R_eq = {1e3 * a['radius'][k]:.3f} mm against Fritz "
        f"R_d = {1e3 * fritz:.3f} mm ({a['radius'][k] / fritz - 1:+.1%})"
    )
T = a["times"][-1]
width = scene.options.tank_width
print(
    f"heat to t = {1e3 * T:.1f} ms [J/m]: latent {a['latent'][-1]:.4f}, conduction (wall) {a['conduction'][-1]:.4f}, "
    f"convection (through y = {1e3 * scene.info['boundary_layer']:.2f} mm) {a['convection'][-1]:.4f}; "
    f"wall - latent - sensible rise = {a['conduction'][-1] - a['latent'][-1] - a['sensible'][-1]:.2e}"
)
print(
    f"mean fluxes over the wall [W/m^2]: latent {a['latent'][-1] / (T * width):.4g}, conduction "
    f"{a['conduction'][-1] / (T * width):.4g}, convection {a['convection'][-1] / (T * width):.4g}"
)
print(f"removed above the side walls: {int(a['removed'][-1]) if len(a['removed']) else 0} particles")
print(f"{len(a['times'])} steps in {wall:.0f} s on {args.device} ({1e3 * wall / max(len(a['times']), 1):.1f} ms/step)")
with open(args.out, "wb") as f:
    info = {k: v for k, v in scene.info.items() if isinstance(v, float | int | tuple)}
    pickle.dump(
        dict(args=run_args, history=a, frames=h.frames, failure=failure, info=info, fritz_radius=fritz, wall=wall), f
    )
