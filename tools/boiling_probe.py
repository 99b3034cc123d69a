"""Probe of a nucleate boiling run's fast particles (issue 9, session 7): runs the scene as tools/boiling_run.py
does (l0, wall temperature, contact angle, and any MPSParams field by --set) and, from the first step where a fluid
speed exceeds --speed, keeps every step's state (positions, velocities, pressure, surface Dirichlet values, flags,
number density, curvature, bubbles) for --keep steps; prints the radius every 10 ms and the departure, and with
--show the fastest particle of the kept steps and its nearest neighbours.

    PYTHONPATH=$PWD python tools/boiling_probe.py --wall 108 --contact-angle 20 --end-time 0.07 --speed 2 \
        --keep 60 --out /tmp/p.pkl --show
    PYTHONPATH=$PWD python tools/boiling_probe.py --wall 108 --contact-angle 20 --end-time 0.075 \
        --set clamp_negative_pressure=true --out /tmp/c.pkl
"""

import argparse
import pickle
import time

import numpy as np
import warp as wp

from warp_mps import MPSSolver, build_scene
from warp_mps.boiling_analysis import DEPARTURE_HOLD, departure, run_boiling, run_params
from warp_mps.cli import parse_param_options
from warp_mps.solver import SimulationDiverged

wp.config.log_level = wp.LOG_WARNING

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--wall", type=float, default=112.0, help="T_w [C]")
parser.add_argument("--spacing", type=float, default=1.0e-4)
parser.add_argument("--contact-angle", type=float, default=45.0)
parser.add_argument("--end-time", type=float, default=0.06)
parser.add_argument("--speed", type=float, default=2.0, help="[m/s] the speed from which the steps are kept")
parser.add_argument("--keep", type=int, default=40, help="steps kept from there (the run stops after them)")
parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="any other MPSParams field")
parser.add_argument("--show", action="store_true", help="print the fastest particle of the kept steps")
parser.add_argument("--out", required=True, help="pickle of the kept steps and the history")
args = parser.parse_args()

p = run_params({"args": {**vars(args), **parse_param_options(args.set)}})  # tools/boiling_run.py's, with --set
scene = build_scene(
    "nucleate_boiling", p, wall_temperature=273.15 + args.wall, balanced_start=True, contact_angle=args.contact_angle
)
solver = MPSSolver(scene, p, device="cpu")
kept, state = [], {"on": False, "previous": None, "vmax": []}


def grab():
    d = {
        k: getattr(solver, k).numpy().copy()
        for k in ("positions", "velocities", "pressure", "number_density", "free_surface", "kinds")
    }
    d["surface_pressure"] = solver.surface_pressure.numpy().copy()
    stage = solver.surface_tension
    if stage is not None and hasattr(stage, "curvature"):
        d["curvature"] = stage.curvature.numpy().copy()
    d["time"] = solver.time
    d["bubbles"] = [(b.ident, b.volume, b.pressure, tuple(b.centroid[:2])) for b in solver.bubbles.bubbles.values()]
    return d


def stop():
    v, k = solver.velocities.numpy(), solver.kinds.numpy()
    fastest = float(np.linalg.norm(v[k == 0], axis=1).max())
    state["vmax"].append((solver.time, fastest))
    if not state["on"] and fastest > args.speed:
        state["on"] = True
        if state["previous"] is not None:
            kept.append(state["previous"])
        print(f"speed {fastest:.3f} m/s at t = {1e3 * solver.time:.4f} ms", flush=True)
    if state["on"]:
        kept.append(grab())
        return len(kept) >= args.keep
    state["previous"] = grab()
    return False


start = time.perf_counter()
try:
    history = run_boiling(solver, end_time=args.end_time, stop=stop)
    print(f"ended at t = {1e3 * solver.time:.2f} ms")
except SimulationDiverged as exc:
    print("DIVERGED:", exc)
    history = exc.history
    kept.append(grab())
h = history.arrays()
for t in np.arange(0.01, args.end_time + 1e-9, 0.01):
    j = int(np.searchsorted(h["times"], t - 1e-12))
    if j < len(h["times"]):
        print(f"t = {1e3 * t:.0f} ms: R_eq {1e3 * h['radius'][j]:.3f} mm, touching {bool(h['touching'][j])}")
k = departure(h["times"], h["touching"], hold=DEPARTURE_HOLD)
print("departure:", "none" if k is None else f"t = {1e3 * h['times'][k]:.2f} ms, R_eq {1e3 * h['radius'][k]:.3f} mm")
print(
    f"{time.perf_counter() - start:.0f} s, {len(kept)} steps kept, fastest {max(v for _, v in state['vmax']):.3f} m/s"
)
if args.show:
    l0 = args.spacing
    for r in kept[:: max(1, len(kept) // 8)]:
        v = np.linalg.norm(r["velocities"], axis=1)
        fluid = r["kinds"] == 0
        i = int(np.argmax(np.where(fluid, v, -1.0)))
        x = r["positions"]
        dist = np.linalg.norm(x - x[i], axis=1)
        dist[i] = np.inf
        near = np.argsort(dist)[:4]
        print(
            f"t = {1e3 * r['time']:.4f} ms: particle {i} |u| {v[i]:.3f} m/s at "
            f"({1e3 * x[i, 0]:.3f}, {1e3 * x[i, 1]:.3f}) mm, surface row {r['free_surface'][i]}, "
            f"n* {r['number_density'][i]:.3f}, P {r['pressure'][i]:.1f} Pa; "
            f"nearest at {np.round(dist[near] / l0, 2)} l0 with P {np.round(r['pressure'][near], 1)} Pa, rows "
            f"{r['free_surface'][near]}"
        )
with open(args.out, "wb") as f:
    pickle.dump(dict(kept=kept, vmax=state["vmax"], args=vars(args), history=h), f)
