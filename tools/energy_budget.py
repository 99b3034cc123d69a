"""Energy budget per stage of the MPS step on a linear standing wave (issue 4; warp_mps.energy_budget).

    python tools/energy_budget.py --resolution 15 --periods 10 --label default --json docs/breaking/budget.jsonl \
        --npz /tmp/budget_default_15.npz [--set KEY=VALUE ...] [--amplitude 0.05]

Sloshing mode 1 of a closed tank (length 2h, depth h = 0.15 m, the l0 of tools/wave_damping.py at the same h/l0),
started from the flat surface with the linear velocity field. Prints: the mode's frequency and decay from a
damped-cosine fit of its amplitude A(t) against linear theory, then per stage the mode's energy removed per period
(the cumulative modal work, each step's divided by the mode's energy then, sampled where the surface is flat and
fitted by a line: a fraction of the wave energy, logarithmic), and the whole fluid's energy change per period
(noise included) in units of the initial wave energy E0.
"""

import argparse
import json
import math
import time

import numpy as np
import warp as wp

from warp_mps import MPSParams
from warp_mps.cli import parse_set_options
from warp_mps.energy_budget import (
    PRESSURE_PARTS,
    STAGES,
    BudgetSolver,
    fit_damped_cosine,
    flat_surface_times,
    losses_per_period,
    standing_wave,
    standing_wave_viscous_decay,
)

parser = argparse.ArgumentParser()
parser.add_argument("--resolution", type=int, default=15, help="h / l0")
parser.add_argument("--depth", type=float, default=0.15)
parser.add_argument("--amplitude", type=float, default=0.05, help="a / h")
parser.add_argument("--periods", type=float, default=5.0)
parser.add_argument(
    "--settle", type=float, default=1.0, help="s of still water before the mode's velocity is added (0: the lattice)"
)
parser.add_argument("--device", default="cpu")
parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="MPSParams field")
parser.add_argument("--label", default="default")
parser.add_argument("--json", default=None, help="append the result as one JSON line to this file")
parser.add_argument("--npz", default=None, help="save the time series here")
args = parser.parse_args()
wp.config.log_level = wp.LOG_WARNING

changes, scene_changes = parse_set_options("still_water", args.set)
if scene_changes:
    raise SystemExit(f"scene options are not taken here: {scene_changes}")
p = MPSParams(particle_spacing=args.depth / args.resolution, **changes)
scene, wave = standing_wave(p, depth=args.depth, amplitude=args.amplitude)
velocities = scene.velocities.copy()
scene.velocities[:] = 0.0
solver = BudgetSolver(scene, p, device=args.device)
if args.settle > 0.0:
    solver.advance_to(args.settle)  # the still water's own noise settles in first
    solver.reset_budget()
t_mode = solver.time
if args.amplitude:
    if args.settle > 0.0:
        solver.add_mode(wave.velocity)
    else:
        solver.add_mode(lambda x, y: velocities[scene.kinds == 0].astype(np.float64))
T, E0 = wave.period, wave.energy(p.density)
if E0 == 0.0:  # still water: the whole-fluid budget in units of the a/h = 0.05 wave's energy
    E0 = p.density * p.gravity * (0.05 * wave.depth) ** 2 * wave.length / 4.0
start = solver.energies()
series = {"t": [0.0], "KE": [start["KE"]], "PE": [0.0]}
if args.amplitude:
    series["A"] = [start["A"]]
for key in solver.keys:
    series[key] = [0.0]
wall = time.time()
while solver.time - t_mode < args.periods * T - 1e-9:
    solver.step()
    e = solver.energies()
    series["t"].append(solver.time - t_mode)
    series["KE"].append(e["KE"])
    series["PE"].append(e["PE"] - start["PE"])
    if args.amplitude:
        series["A"].append(e["A"])
    for key in solver.keys:
        series[key].append(solver.totals[key])
wall = time.time() - wall
s = {k: np.asarray(v) for k, v in series.items()}
t = s["t"]
duration = t[-1]
fluid = int((scene.kinds == 0).sum())
print(
    f"{args.label} ({' '.join(args.set) or 'defaults'}): h/l0 {args.resolution}, a/h {args.amplitude}, settled "
    f"{args.settle} s, {fluid} fluid, "
    f"L {wave.length:.3f} m, h {wave.depth:.3f} m, T {T:.4f} s, {solver.step_index} steps, {wall:.0f} s"
)
record = {
    "label": args.label,
    "set": args.set,
    "h_over_l0": args.resolution,
    "amplitude": args.amplitude,
    "settle": args.settle,
    "periods": duration / T,
    "steps": solver.step_index,
    "wall_seconds": wall,
    "E0": E0,
    "T_theory": T,
}

# the whole fluid's budget (noise included), per period in units of E0
per_period = {k: float(s[k][-1]) / E0 / (duration / T) for k in solver.keys}
rows = [f"W_{x}" for x in STAGES] + [f"W_pressure_{x}" for x in PRESSURE_PARTS]
rows += ["W_pressure_surface", "W_pressure_interior", "dPE_update", "time_integration", "dKE", "dPE", "dE"]
closure = s["dE"][-1] - sum(
    s[k][-1] for k in ("W_viscosity", "W_collision", "W_pressure", "W_shift", "time_integration", "dPE_shift")
)
print(f"whole fluid, per period / E0 (E0 = {E0:.4g} J/m; closure of the sum {closure:.2e} J/m):")
print(" | ".join(f"{k} {per_period[k]:+.3f}" for k in rows))
record["whole"] = per_period
record["closure"] = closure

if args.amplitude:
    fit = fit_damped_cosine(t, s["A"], wave.omega)
    theory = standing_wave_viscous_decay(wave, p.kinematic_viscosity)
    omega_err = fit["omega"] / wave.omega - 1.0
    loss = 1.0 - math.exp(-2.0 * fit["gamma"] * T)
    print(
        f"mode: omega {fit['omega']:.4f} +- {fit['omega_err']:.4f} rad/s against {wave.omega:.4f} "
        f"({100 * omega_err:+.2f} %); "
        f"decay gamma {fit['gamma']:.4f} +- {fit['gamma_err']:.4f} 1/s: {100 * loss:.1f} % of the energy per period "
        f"(viscous theory gamma {theory['total']:.2e} 1/s, {100 * (1 - math.exp(-2 * theory['total'] * T)):.3f} %); "
        f"fit residual {fit['residual_rms']:.3f} of A"
    )
    # each stage's modal work between the first and last flat-surface times (the conservative restoring work is
    # zero over them), over the time integral of the mode's energy (the fitted envelope)
    flat = flat_surface_times(fit, duration)

    def envelope(x):
        return E0 * (fit["amplitude"] * np.exp(-fit["gamma"] * x)) ** 2

    keys = [f"M_{x}" for x in STAGES] + [f"M_pressure_{x}" for x in PRESSURE_PARTS]
    keys += ["M_pressure_surface", "M_pressure_interior", "dKE_mode"]
    modal = {k: losses_per_period(t, s[k], flat, envelope, T) for k in keys}
    print(
        f"mode's energy change per period, share of d ln E per period ({len(flat) - 1} half periods; dKE_mode = the "
        f"sum; the fit's -2 gamma T = {-2 * fit['gamma'] * T:+.4f}):"
    )
    print(" | ".join(f"{k} {modal[k]:+.4f}" for k in keys))
    record.update(
        omega=fit["omega"],
        omega_err=fit["omega_err"],
        omega_theory=wave.omega,
        omega_error=omega_err,
        gamma=fit["gamma"],
        gamma_err=fit["gamma_err"],
        energy_lost_per_period=loss,
        viscous_gamma=theory["total"],
        residual=fit["residual_rms"],
        modal=modal,
    )
if args.json:
    with open(args.json, "a") as f:
        f.write(json.dumps(record) + "\n")
if args.npz:
    np.savez(args.npz, label=args.label, E0=E0, T=T, **s)
