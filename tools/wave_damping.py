"""Numerical damping of the wave tank's waves along the flat bed (issue 4): two gauges, one wavelength apart by
default, zero-up-crossing heights in the window before the beach's reflection returns, the decay rate per
wavelength against linear viscous theory (warp_mps.wave_damping).

    python tools/wave_damping.py --resolution 15 --period 0.8 --set relaxation=0.5 --label relax0.5 \
        --json docs/breaking/damping.jsonl --npz /tmp/damping_relax0.5.npz

The beach is steep (slope 1) and far: the flat bed is long enough that `--waves` complete waves pass the last
gauge after the ramp (first full-height wave: ramp end + x / c_g) before the wave reflected from the beach
comes back (ramp end + (2 x_shore - x) / c_g). Every gauge uses the same window length (that of the last gauge),
so each measures the same number of waves of the steady train.
"""

import argparse
import json
import math
import time

import numpy as np
import warp as wp

from warp_mps import MPSParams, MPSSolver, build_scene
from warp_mps.analysis import surface_elevation
from warp_mps.cli import parse_set_options
from warp_mps.run import simulate
from warp_mps.wave_damping import damping_rate, gauge_heights, viscous_damping_rates
from warp_mps.wavemaker import make_motion

parser = argparse.ArgumentParser()
parser.add_argument("--period", type=float, default=0.8)
parser.add_argument("--wave-height", type=float, default=0.05)
parser.add_argument("--depth", type=float, default=0.15)
parser.add_argument("--resolution", type=int, default=15, help="h / l0")
parser.add_argument("--first-gauge", type=float, default=0.3, help="x of the first gauge [m] (2h)")
parser.add_argument("--spacing", type=float, default=1.0, help="gauge spacing in wavelengths")
parser.add_argument("--gauges", type=int, default=2)
parser.add_argument("--waves", type=int, default=3, help="complete waves in the window of the last gauge")
parser.add_argument("--device", default="cpu")
parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="MPSParams field / scene option")
parser.add_argument("--label", default="default")
parser.add_argument("--json", default=None, help="append the result as one JSON line to this file")
parser.add_argument("--npz", default=None, help="save t, eta(t) of the gauges here")
parser.add_argument("--from-npz", default=None, help="no run: analyse the gauge records of an earlier --npz")
args = parser.parse_args()
wp.config.log_level = wp.LOG_WARNING


def report(run):
    """Heights at the gauges (zero-up-crossings, running mean T/10, up-crossings whose crest lasts < T/4 skipped),
    the decay rate between the first and last gauge, and viscous theory; print a table, append a JSON line."""
    T, H, L = float(run["T"]), float(run["H"]), float(run["wavelength"])
    gauges, windows = [float(x) for x in run["gauges"]], np.asarray(run["windows"])
    stats = [
        gauge_heights(run["t"], run["eta"][:, g], *windows[g], smooth=0.1 * T, min_crest=0.25 * T)
        for g in range(len(gauges))
    ]
    theory = viscous_damping_rates(
        float(run["k"]), float(run["depth"]), float(run["omega"]), float(run["nu"]), float(run["c_g"])
    )
    rate = damping_rate(gauges[0], stats[0]["height"], gauges[-1], stats[-1]["height"])
    per_wavelength = 1.0 - math.exp(-rate * L)
    print(
        f"{run['label']} ({' '.join(str(x) for x in run['set']) or 'defaults'}): h/l0 {int(run['resolution'])}, "
        f"H {H} m, T {T} s, L {L:.3f} m, c_g {float(run['c_g']):.3f} m/s, {int(run['fluid'])} fluid, "
        f"{int(run['steps'])} steps, {float(run['wall']):.0f} s"
    )
    print("| gauge x [m] | waves | H [cm] (std) | H / H_request | T [s] |")
    print("|---|---|---|---|---|")
    for x, st in zip(gauges, stats, strict=True):
        print(
            f"| {x:.3f} | {st['waves']} | {st['height'] * 100:.2f} ({st['height_std'] * 100:.2f}) | "
            f"{st['height'] / H:.3f} | {st['period']:.3f} |"
        )
    print(
        f"decay rate {rate:.3f} 1/m = {100 * per_wavelength:.1f} % of H per wavelength; viscous theory "
        f"{theory['total']:.2e} 1/m (interior {theory['interior']:.2e}, bottom {theory['bottom']:.2e}) "
        f"= {100 * (1 - math.exp(-theory['total'] * L)):.3f} % per wavelength"
    )
    record = {
        "label": str(run["label"]),
        "set": [str(x) for x in run["set"]],
        "h_over_l0": int(run["resolution"]),
        "H": H,
        "T": T,
        "wavelength": L,
        "gauges": gauges,
        "heights": [st["height"] for st in stats],
        "height_std": [st["height_std"] for st in stats],
        "waves": [st["waves"] for st in stats],
        "periods": [st["period"] for st in stats],
        "rate": rate,
        "per_wavelength": per_wavelength,
        "viscous_rate": theory["total"],
        "steps": int(run["steps"]),
        "wall_seconds": float(run["wall"]),
    }
    if args.json:
        with open(args.json, "a") as f:
            f.write(json.dumps(record) + "\n")


if args.from_npz:
    report(dict(np.load(args.from_npz)))
    raise SystemExit(0)

changes, scene_changes = parse_set_options("wave_breaking", args.set)
p = MPSParams(particle_spacing=args.depth / args.resolution, **changes)
h, H, T = args.depth, args.wave_height, args.period
ramp_periods = scene_changes.pop("ramp_periods", 2.0)
probe = make_motion("stokes2", H, T, h, ramp_periods=ramp_periods, gravity=p.gravity)
wavelength, c_g = probe.wavelength, probe.group_velocity
gauges = [args.first_gauge + g * args.spacing * wavelength for g in range(args.gauges)]
# the last gauge sees `waves` complete waves (+ half a period of slack for the crossings) before the reflection
window = (args.waves + 0.75) * T
slope = 1.0
toe = gauges[-1] + 0.5 * window * c_g  # the steep beach reflects from its toe on
scene = build_scene(
    "wave_breaking",
    p,
    slope=slope,
    flat_length=toe,
    wave_period=T,
    wave_height=H,
    water_depth=h,
    ramp_periods=ramp_periods,
    **scene_changes,
)
m = scene.wall_motion
shore = scene.info["shoreline"]
windows = [(m.ramp_time + x / c_g, m.ramp_time + x / c_g + window) for x in gauges]
end = windows[-1][1]
solver = MPSSolver(scene, p, device=args.device)
l0 = p.particle_spacing
times, eta = [], []


def on_frame(s, k):
    snap = s.snapshot()
    times.append(s.time)
    eta.append([surface_elevation(snap["positions"], snap["kinds"], x, l0, scene.info["water_depth"]) for x in gauges])


wall = time.time()
summary = simulate(solver, end_time=end, frame_dt=0.01, on_frame=on_frame)
wall = time.time() - wall
depth = scene.info["water_depth"]
run = dict(
    t=np.array(times),
    eta=np.array(eta),
    gauges=np.array(gauges),
    windows=np.array(windows),
    H=H,
    T=T,
    label=args.label,
    k=m.wavenumber,
    depth=depth,
    omega=m.omega,
    nu=p.kinematic_viscosity,
    c_g=c_g,
    wavelength=wavelength,
    steps=summary.steps,
    wall=wall,
    fluid=int((scene.kinds == 0).sum()),
    resolution=args.resolution,
    set=np.array(args.set, dtype=str),
)
if args.npz:
    np.savez(args.npz, **run)
report(run)
