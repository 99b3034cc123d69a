"""Pressure-CG iterations and CPU time per solve against N: Jacobi against the multigrid preconditioner (issue 5).

`python tools/multigrid_study.py --counts 1000 4000 16000 64000 --json docs/multigrid/cpu_study.json`:
for each scene (still water: a square tank filled to 0.9 of its height; the dam break of the benchmark,
warp_mps.bench) at about each particle count, advance --warmup-steps steps with the Jacobi CG (the state is
the same for both preconditioners), run the next step up to the assembly of eq. 10, then solve that one
system with each preconditioner, from the warm start a run uses (last step's pressure) and from x = 0.
Times: the median of --repeat solves after one warm-up solve, as process CPU time (the machine's cores are
shared with other jobs, so wall time also counts their load) and wall time.
`--plot PNG` draws iterations and time per solve against N from the JSON (log-log).
`--variants --counts 16000 64000` varies one multigrid parameter at a time around the defaults instead.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
import warp as wp

from warp_mps import MPSParams, MPSSolver, build_scene
from warp_mps.bench import _options, _resolution_for

STILL_WATER = {"tank_width": 1.0, "water_depth": 0.9, "tank_height": 1.0}


def still_water_options(dim: int) -> dict:
    return {**STILL_WATER, "depth": 1.0} if dim == 3 else STILL_WATER  # 3D: a cubic tank


def still_water_spacing(count: int, base: MPSParams) -> float:
    """l0 giving about `count` particles (walls included) in the still-water tank, by two corrections."""
    l0 = 0.05
    for _ in range(3):
        n = build_scene(
            "still_water", base.replace(particle_spacing=l0), **still_water_options(base.dim)
        ).particle_count
        l0 *= (n / count) ** (1.0 / base.dim)
        l0 = 1.0 / round(1.0 / l0)  # whole cells in the unit tank
    return l0


def prepared_solver(scene_name: str, count: int, dim: int, warmup_steps: int, params: MPSParams) -> MPSSolver:
    base = params.replace(dim=dim)
    if scene_name == "dam_break":
        p = base.replace(particle_spacing=0.146 / _resolution_for(count, dim, base))
        scene = build_scene("dam_break", p, **_options(dim))
    else:
        p = base.replace(particle_spacing=still_water_spacing(count, base))
        scene = build_scene("still_water", p, **still_water_options(dim))
    s = MPSSolver(scene, p.replace(pressure_preconditioner="multigrid"), device="cpu")
    multigrid = s.multigrid
    use(s, None)  # the state: Jacobi steps, no multigrid set-up
    s.multigrid = None
    dt = 0.1 * p.particle_spacing / math.sqrt(2 * p.gravity * 0.292)  # Courant 0.1 at the collapse speed
    for _ in range(warmup_steps):
        s.step(dt)
    s._build_neighbors()
    s._set_time_step(dt)
    s._apply_explicit_forces()
    if p.collision:
        s._apply_collisions()
    s._compute_number_density()
    s._detect_free_surface()
    s.multigrid = multigrid
    s._assemble_pressure()  # and the multigrid set-up of this matrix
    return s


def use(s: MPSSolver, preconditioner) -> None:
    s.pcg.preconditioner = preconditioner  # the CG's captured batches are cached per preconditioner


def solve(s: MPSSolver, warm: bool):
    if warm:
        s._initial_pressure_guess()
    else:
        s.pcg.x.zero_()
    return s._solve_pressure()


def measure(s: MPSSolver, repeat: int, preconditioners: dict) -> dict:
    """Iterations and CPU / wall time per solve for each preconditioner, the repeats interleaved (J, M, J, M, ...)
    so that both see the same load from the machine's other jobs."""
    out = {name: {} for name in preconditioners}
    for warm in (True, False):
        key = "warm" if warm else "zero"
        times = {name: ([], []) for name in preconditioners}
        results = {}
        for preconditioner in preconditioners.values():
            use(s, preconditioner)
            solve(s, warm)  # warm-up: compile, capture the batches
        for _ in range(repeat):
            for name, preconditioner in preconditioners.items():
                use(s, preconditioner)
                c0, w0 = time.process_time(), time.perf_counter()
                results[name] = solve(s, warm)
                times[name][0].append(time.process_time() - c0)
                times[name][1].append(time.perf_counter() - w0)
        for name, (cpu, wall) in times.items():
            out[name][key] = {
                "iterations": results[name].iterations,
                "relative_residual": results[name].relative_residual,
                "converged": results[name].converged,
                "cpu_s": float(np.median(cpu)),
                "cpu_min_s": float(np.min(cpu)),
                "cpu_max_s": float(np.max(cpu)),
                "wall_s": float(np.median(wall)),
            }
    return out


def setup_time(s: MPSSolver, repeat: int) -> float:
    """Median CPU time [s] of the multigrid set-up (aggregation, Galerkin operators, coarsest factor; once a step)."""
    times = []
    for _ in range(repeat):
        c0 = time.process_time()
        s._setup_multigrid()
        times.append(time.process_time() - c0)
    return float(np.median(times))


def study(args) -> dict:
    wp.config.log_level = wp.LOG_WARNING
    params = MPSParams()
    report = {
        "date": time.strftime("%Y-%m-%d"),
        "warp_version": wp.__version__,
        "device": "cpu",
        "dim": args.dim,
        "runs": [],
    }
    for scene_name in args.scenes:
        for count in args.counts:
            s = prepared_solver(scene_name, count, args.dim, args.warmup_steps, params)
            timed = measure(s, args.repeat, {"jacobi": None, "multigrid": s.multigrid})
            run = {
                "scene": scene_name,
                "particles": s.particle_count,
                "unknowns": int(np.count_nonzero(s.multigrid.aggregate.numpy() >= 0)),
                "levels": s.multigrid.describe(),
                **timed,
                "multigrid_setup_cpu_s": setup_time(s, args.repeat),
            }
            print(json.dumps(run), flush=True)
            report["runs"].append(run)
    return report


VARIANTS = [
    {},
    {"multigrid_over_correction": 1.0},
    {"multigrid_over_correction": 1.3},
    {"multigrid_over_correction": 2.0},
    {"multigrid_jacobi_weight": 0.6},
    {"multigrid_jacobi_weight": 0.8},
    {"multigrid_jacobi_weight": 1.0},
    {"multigrid_sweeps": 2},
    {"multigrid_cell_ratio": 3.0},
    {"multigrid_coarsest_cells": 16},
    {"multigrid_coarsest_cells": 256},
]


def variants(args) -> None:
    """One-factor variations around the multigrid defaults on the same systems: iterations and CPU ms."""
    wp.config.log_level = wp.LOG_WARNING
    print("| scene | particles | variant | iterations (warm / x=0) | solve [ms CPU] | set-up [ms CPU] |")
    print("|---|---|---|---|---|---|")
    for scene_name in args.scenes:
        for count in args.counts:
            s = prepared_solver(scene_name, count, args.dim, args.warmup_steps, MPSParams())
            for variant in VARIANTS:
                s.multigrid = s.make_multigrid(s.params.replace(**variant), dtype=s.pcg.dtype)
                s._setup_multigrid()
                r = measure(s, args.repeat, {"multigrid": s.multigrid})["multigrid"]
                setup = setup_time(s, args.repeat)
                name = ", ".join(f"{k} = {v}" for k, v in variant.items()) or "defaults"
                print(
                    f"| {scene_name.replace('_', ' ')} | {s.particle_count:,} | {name} "
                    f"| {r['warm']['iterations']} / {r['zero']['iterations']} | {r['warm']['cpu_s'] * 1e3:.1f} "
                    f"| {setup * 1e3:.1f} |",
                    flush=True,
                )


def plot(report: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.2))
    styles = {"still_water": "o", "dam_break": "s"}
    for scene_name, marker in styles.items():
        runs = [r for r in report["runs"] if r["scene"] == scene_name]
        if not runs:
            continue
        n = np.array([r["particles"] for r in runs])
        for pre, colour in (("jacobi", "C0"), ("multigrid", "C3")):
            it = [r[pre]["warm"]["iterations"] for r in runs]
            t = [r[pre]["warm"]["cpu_s"] * 1e3 for r in runs]
            if pre == "multigrid":
                t = [(r[pre]["warm"]["cpu_s"] + r["multigrid_setup_cpu_s"]) * 1e3 for r in runs]
            label = f"{scene_name.replace('_', ' ')}, {pre}"
            ax0.loglog(n, it, marker=marker, color=colour, label=label)
            ax1.loglog(n, t, marker=marker, color=colour, label=label)
    n_ref = np.array([report["runs"][0]["particles"], report["runs"][-1]["particles"]], float)
    dim = report.get("dim", 2)
    ax0.loglog(n_ref, 20 * (n_ref / n_ref[0]) ** (1.0 / dim), "k:", label=f"~ N^(1/{dim})")
    ax0.set_xlabel("particles N")
    ax0.set_ylabel("CG iterations to 1e-6 (warm start)")
    ax1.set_xlabel("particles N")
    ax1.set_ylabel("CPU time per solve [ms] (multigrid: + set-up)")
    for ax in (ax0, ax1):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Pressure CG, Jacobi vs aggregation multigrid, {dim}D, CPU (1 thread), {report['date']}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def markdown(report: dict) -> str:
    """The table of docs/multigrid.md: iterations (warm start / from 0) and CPU ms per solve."""
    lines = [
        "| scene | particles | unknowns | Jacobi iterations (warm / x=0) | multigrid iterations (warm / x=0) "
        "| Jacobi solve [ms CPU] (min-max) | multigrid solve [ms CPU] (min-max) | multigrid set-up [ms CPU] "
        "| speed-up (solve + set-up) "
        "| cell levels |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in report["runs"]:
        j, m = r["jacobi"], r["multigrid"]
        total = m["warm"]["cpu_s"] + r["multigrid_setup_cpu_s"]
        its = " | ".join(f"{x['warm']['iterations']} / {x['zero']['iterations']}" for x in (j, m))
        ms = " | ".join(
            f"{x['warm']['cpu_s'] * 1e3:.1f} ({x['warm'].get('cpu_min_s', np.nan) * 1e3:.1f}-"
            f"{x['warm'].get('cpu_max_s', np.nan) * 1e3:.1f})"
            for x in (j, m)
        )
        ms += f" | {r['multigrid_setup_cpu_s'] * 1e3:.1f}"
        levels = r["levels"].split(" (")[1].split(" cells")[0]
        lines.append(
            f"| {r['scene'].replace('_', ' ')} | {r['particles']:,} | {r['unknowns']:,} | {its} | {ms} "
            f"| {j['warm']['cpu_s'] / total:.2f} | {levels} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--counts", type=int, nargs="+", default=[1000, 4000, 16000, 64000])
    parser.add_argument("--scenes", nargs="+", default=["still_water", "dam_break"])
    parser.add_argument("--dim", type=int, default=2)
    parser.add_argument("--warmup-steps", type=int, default=10)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", default=None)
    parser.add_argument("--plot", default=None, help="PNG path; with --from-json, plot only")
    parser.add_argument("--from-json", default=None)
    parser.add_argument("--variants", action="store_true", help="the parameter variations (docs/multigrid.md)")
    args = parser.parse_args()
    if args.variants:
        variants(args)
        return
    if args.from_json:
        with open(args.from_json) as f:
            report = json.load(f)
    else:
        report = study(args)
        if args.json:
            with open(args.json, "w") as f:
                json.dump(report, f, indent=2)
    print(markdown(report))
    if args.plot:
        plot(report, args.plot)


if __name__ == "__main__":
    main()
