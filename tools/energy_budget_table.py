"""Tables of the standing-wave budget runs (tools/energy_budget.py --json FILE), grouped by label and h/l0: mean and
standard error over the runs of a group (the settling times differ: the noisy state the wave starts in).

    python tools/energy_budget_table.py docs/breaking/budget.jsonl
"""

import argparse
import json
import math
from collections import defaultdict

import numpy as np

parser = argparse.ArgumentParser()
parser.add_argument("jsonl")
args = parser.parse_args()

groups = defaultdict(list)
with open(args.jsonl) as f:
    for line in f:
        r = json.loads(line)
        groups[(r["label"], r["h_over_l0"], " ".join(r["set"]))].append(r)


def stat(values):
    v = np.asarray(values, float)
    sem = v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else float("nan")
    return v.mean(), sem


def cell(values, scale=1.0, digits=2):
    m, e = stat(values)
    return f"{scale * m:+.{digits}f} +- {scale * e:.{digits}f}"


print("Mode 1: energy lost per period (fit), and each stage's work on the mode per period, as a fraction of the")
print("mode's energy (-d ln E per period; the stages sum to the fit's 2 gamma T up to the noise of A)")
print()
print(
    "| run | h/l0 | --set | runs | omega / theory - 1 | energy lost per period | viscosity | collision | gravity | "
    "pressure | pressure: interior | pressure: surface | pressure: grad P (P_i) | clamp | minimum |"
)
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for (label, res, sets), runs in groups.items():
    runs = [r for r in runs if "modal" in r]
    if not runs:
        continue

    def modal(key, runs=runs):
        return [-r["modal"][key] for r in runs]

    omega = [r["omega_error"] for r in runs]
    loss = [r["energy_lost_per_period"] for r in runs]
    print(
        f"| {label} | {res} | {sets or '-'} | {len(runs)} | {cell(omega, 100, 1)} % | {cell(loss, 100, 0)} % | "
        + " | ".join(
            f"{cell(modal(k), 100, 0)} %"
            for k in (
                "M_viscosity",
                "M_collision",
                "M_gravity",
                "M_pressure",
                "M_pressure_interior",
                "M_pressure_surface",
                "M_pressure_gradient",
                "M_pressure_clamp",
                "M_pressure_minimum",
            )
        )
        + " |"
    )
print()
print("Whole fluid (noise included): energy change per period by stage, in units of the a/h = 0.05 wave's E0")
print()
print("| run | h/l0 | a/h | runs | viscosity | collision | pressure | time integration | dKE | dPE | dE |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for (label, res, _sets), runs in groups.items():

    def whole(key, runs=runs):
        return [r["whole"][key] for r in runs]

    print(
        f"| {label} | {res} | {runs[0]['amplitude']} | {len(runs)} | "
        + " | ".join(
            cell(whole(k)) for k in ("W_viscosity", "W_collision", "W_pressure", "time_integration", "dKE", "dPE", "dE")
        )
        + " |"
    )
