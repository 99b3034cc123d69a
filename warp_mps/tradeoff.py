"""`python -m warp_mps tradeoff`: wall time against error, one knob at a time (docs/tradeoff.md).

Every run is a pair at one particle spacing l0 = a / (a/l0): the Koshizuka & Oka dam break to T = 3.2
(front RMS of Z - Z_exp against Martin & Moyce for T <= 3, warp_mps.validation.run_dam_break) and a still
tank 0.2 m deep at the same l0 (warp_mps.validation.run_still_water: bottom-pressure error |p_b / rho g h - 1|,
particle-level scatter, volume drift |mean interior n / n0 - 1|). Knobs, each varied about the baseline
(a/l0 = 20, the default parameters) with the others held: resolution a/l0, CG tolerance, Courant number,
CG precision, r_e set (preset), the CG's preconditioner (Jacobi or multigrid); `--grid` picks which.
"""

from __future__ import annotations

import csv
import json
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["GRIDS", "tradeoff"]

REFERENCE = ("reference: a/l0 = 40, courant = 0.05, cg_tolerance = 1e-7", 40, {"courant": 0.05, "cg_tolerance": 1e-7})

# knob -> [(label, a/l0, parameter changes)]
GRIDS: dict[str, list[tuple[str, int, dict]]] = {
    "resolution": [(f"a/l0 = {r}", r, {}) for r in (10, 20, 40)],
    "tolerance": [(f"cg_tolerance = {t:g}", 20, {"cg_tolerance": t}) for t in (1e-2, 1e-3, 1e-4)],
    "courant": [(f"courant = {c:g}", 20, {"courant": c}) for c in (0.05, 0.2)]
    + [("a/l0 = 40, courant = 0.2", 40, {"courant": 0.2})],
    "precision": [("cg_precision = float64", 20, {"cg_precision": "float64"})],
    "radii": [("preset textbook (r_e 2.1/2.1/3.1, compressibility)", 20, {"preset": "textbook"})],
    "preconditioner": [
        ("pressure_preconditioner = multigrid", 20, {"pressure_preconditioner": "multigrid"}),
        ("a/l0 = 40, multigrid", 40, {"pressure_preconditioner": "multigrid"}),
        ("a/l0 = 40", 40, {}),
    ],
}


def _params(changes: dict):
    from .params import PRESETS, MPSParams

    changes = dict(changes)
    preset = changes.pop("preset", "default")
    return MPSParams(**PRESETS[preset], **changes)


def run_pair(label: str, resolution: int, changes: dict, *, device=None, assets=None):
    """(the dam-break result, the row of figures) of one knob setting."""
    from .validation import run_dam_break, run_still_water

    params = _params(changes)
    # Process CPU time beside wall time: on a shared CPU it is the cost of the run itself (Warp's CPU
    # kernels run on the calling thread); on a GPU the wall time is the cost.
    cpu0 = time.process_time()
    dam = run_dam_break(resolution, device=device, params=params, assets=assets)
    cpu1 = time.process_time()
    depth = 0.2
    water_resolution = max(4, round(depth / (0.146 / resolution)))
    still = run_still_water(water_resolution, device=device, params=params, depth=depth, width=depth)
    cpu2 = time.process_time()
    return dam, {
        "label": label,
        "a_over_l0": resolution,
        "changes": json.dumps(changes),
        "front_rms": dam.front["rms"],
        "dam_seconds": dam.wall_seconds,
        "dam_cpu_seconds": cpu1 - cpu0,
        "dam_steps": dam.steps,
        "dam_mean_cg_iterations": dam.mean_cg_iterations,
        "dam_max_n_deviation": dam.max_n_deviation,
        "bottom_error": abs(still.bottom_ratio - 1.0),
        "pressure_scatter": still.scatter,
        "volume_drift": abs(still.mean_n_ratio - 1.0),
        "still_seconds": still.wall_seconds,
        "still_cpu_seconds": cpu2 - cpu1,
        "h_over_l0": water_resolution,
        "device": dam.device,
    }


def _plot(rows, path, cost: str = "seconds"):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
    knobs = list(dict.fromkeys(r["knob"] for r in rows))
    panels = (
        (f"dam_{cost}", "front_rms", "front RMS of Z - Z_exp, Martin & Moyce (T <= 3)", False),
        (f"dam_{cost}", "front_vs_reference", "front RMS of Z - Z_reference (finest run)", False),
        (f"still_{cost}", "pressure_scatter", "still-water pressure scatter / (rho g h)", True),
    )
    for ax, (x, y, ylabel, log_y) in zip(axes, panels, strict=True):
        for k, knob in enumerate(knobs):
            sel = [r for r in rows if r["knob"] == knob and r[y] > 0]
            ax.scatter([r[x] for r in sel], [r[y] for r in sel], s=40, color=f"C{k}", label=knob)
            for r in sel:
                ax.annotate(r["label"][:34], (r[x], r[y]), fontsize=6, xytext=(3, 3), textcoords="offset points")
        # the Pareto front: no other run is both faster and more accurate
        pts = sorted((r[x], r[y]) for r in rows if r[y] > 0)
        front, best = [], float("inf")
        for px, py in pts:
            if py < best:
                front.append((px, py))
                best = py
        ax.plot(*zip(*front, strict=True), "k--", lw=0.8, label="Pareto front")
        ax.set_xscale("log")
        if log_y:
            ax.set_yscale("log")
        what = "CPU time of the process" if cost == "cpu_seconds" else "wall time"
        ax.set(xlabel=f"{what} [s] ({rows[0]['device']})", ylabel=ylabel)
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def tradeoff(args) -> int:
    import warp as wp
    from tqdm import tqdm

    wp.config.log_level = wp.LOG_WARNING
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    unknown = [g for g in args.grid if g not in GRIDS]
    if unknown:
        raise ValueError(f"--grid {unknown}: allowed values are {', '.join(GRIDS)}")
    # The finest, most careful run first: the other fronts are also measured against it (self-convergence;
    # Martin & Moyce's front lags every MPS front by the gate's opening, so the experiment alone cannot
    # rank resolutions).
    jobs = [("reference", REFERENCE[0], REFERENCE[1], REFERENCE[2]), ("baseline", "baseline (defaults)", 20, {})]
    queued = {(res, json.dumps(changes, sort_keys=True)) for _, _, res, changes in jobs}
    for knob in args.grid:
        for label, res, changes in GRIDS[knob]:
            key = (res, json.dumps(changes, sort_keys=True))  # a setting two knobs share (a/l0 = 40) runs once
            if key not in queued:
                queued.add(key)
                jobs.append((knob, label, res, changes))
    rows = []
    reference = None
    for knob, label, res, changes in tqdm(jobs, desc="tradeoff", unit="run", disable=args.quiet):
        dam, figures = run_pair(label, res, changes, device=args.device, assets=args.assets)
        reference = reference or dam
        early = dam.T <= 3.0
        deviation = dam.Z[early] - np.interp(dam.T[early], reference.T, reference.Z)
        row = {"knob": knob, **figures, "front_vs_reference": float(np.sqrt(np.mean(deviation**2)))}
        rows.append(row)
        print(json.dumps(row), file=sys.stderr)
        with open(out / "tradeoff.csv", "w", newline="") as f:  # rewritten after each run: nothing lost
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    cost = "cpu_seconds" if rows[0]["device"] == "cpu" else "seconds"
    _plot(rows, out / "tradeoff.png", cost)
    print(
        "| run | front RMS vs experiment | vs finest run | dam-break wall [s] | its CPU time [s] | steps "
        "| CG it./step | bottom error | scatter | volume drift |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['label']} | {r['front_rms']:.3f} | {r['front_vs_reference']:.3f} | {r['dam_seconds']:.1f} | "
            f"{r['dam_cpu_seconds']:.1f} | "
            f"{r['dam_steps']} | "
            f"{r['dam_mean_cg_iterations']:.0f} | {100 * r['bottom_error']:.1f} % | "
            f"{100 * r['pressure_scatter']:.1f} % | {r['volume_drift']:.1e} |"
        )
    print(f"wrote {out / 'tradeoff.csv'} and {out / 'tradeoff.png'}", file=sys.stderr)
    return 0
