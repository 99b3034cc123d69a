"""The heated wall's conduction away from the bubble against the half space's (issue 9, session 10; docs/boiling.md,
"The heated wall's conduction").

    PYTHONPATH=$PWD python tools/boiling_wall_heat.py boil_ca110.pkl boil_ma110.pkl ... --png wall_heat.png

The scene's liquid starts as the waiting period's half space (T_b + dT erfc(y / 2 sqrt(alpha t_w)), the wall surface at
y = 0), so away from the bubble the wall keeps conducting k dT / sqrt(pi alpha t) per unit area until the bubble's
flow reaches it: waiting_heat(t_w + t) - waiting_heat(t_w) (Carslaw & Jaeger 1959, 2.4). Prints, per run of
tools/boiling_run.py, the cumulative wall heat of the wall bins farther than --distance from the bubble's axis over
that reference at a few times, and plots the ratio against time.
"""

import argparse
import pickle

import numpy as np

from warp_mps.boiling import NucleateBoilingOptions
from warp_mps.boiling_analysis import far_wall_heat_ratio, run_params

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("runs", nargs="+", help="pickles of tools/boiling_run.py")
parser.add_argument("--distance", type=float, default=2.0e-3, help="[m] from the bubble's axis, the bins counted")
parser.add_argument("--times", type=float, nargs="+", default=[0.005, 0.01, 0.02, 0.04, 0.08, 0.15], help="[s]")
parser.add_argument("--png", default=None, help="plot of the ratio against time")
args = parser.parse_args()

curves = []
print(
    "| run | wall | l0 [mm] | far wall heat / half space at " + " / ".join(f"{1e3 * t:g}" for t in args.times) + " ms |"
)
print("|---|---|---|---|")
for path in args.runs:
    with open(path, "rb") as f:
        run = pickle.load(f)
    p = run_params(run)
    h, info = run["history"], run["info"]
    if len(h.get("wall_profile", [])) == 0:
        print(f"| {path} | - | - | no wall profile in the pickle (made before session 8), skipped |")
        continue
    t = np.asarray(h["times"])
    bulk = NucleateBoilingOptions().bulk_temperature  # tools/boiling_run.py keeps the scene's bulk (96 C)
    d_t = run["args"]["wall"] + 273.15 - bulk  # T_w - T_b [K]
    ratio = far_wall_heat_ratio(h["wall_profile"], t, p, info, d_t, distance=args.distance)
    l0 = p.particle_spacing
    cells = []
    for s in args.times:
        k = np.searchsorted(t, s)
        cells.append(f"{ratio[k]:.3f}" if k < t.size else "-")
    name = path.rsplit("/", 1)[-1]
    print(f"| {name} ({run['args']['wall']:g} C) | {p.thermal_wall} | {1e3 * l0:.4g} | " + " / ".join(cells) + " |")
    curves.append((name, p.thermal_wall, l0, t, ratio))

if args.png:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for name, wall, l0, t, ratio in curves:
        ax.plot(1e3 * t, ratio, ls="-" if wall == "mirror" else "--", label=f"{name}: {wall}, l0 = {1e3 * l0:.3g} mm")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("t [ms] after the bubble is placed")
    ax.set_ylabel(f"wall heat beyond {1e3 * args.distance:g} mm of the axis / half space")
    ax.set_title("the heated wall's conduction away from the bubble (eq. 3, the scene's wall particles)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.png, dpi=110)
    print(f"wrote {args.png}")
