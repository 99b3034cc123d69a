"""`python -m warp_mps bench`: time each stage of the MPS step on a representative dam-break state.

For each particle count: build the dam break at the resolution that gives about that many particles,
advance `--warmup-steps` steps at a fixed dt (the column starts to collapse, kernels compile), then time
each stage `--repeat` times, synchronising the device around each call. Medians and spread (p10-p90),
particle-steps per second for the whole step, neighbour interactions per second for the neighbour loops.
"""

from __future__ import annotations

import json
import math
import platform
import sys
import time
from datetime import date

import numpy as np

__all__ = ["bench", "benchmark_state"]


def _resolution_for(count: int, dim: int, base) -> int:
    """Smallest a/l0 whose dam-break scene holds at least `count` particles."""
    from .scenes import build_scene

    lo, hi = 2, 4

    def size(res: int) -> int:
        return build_scene("dam_break", base.replace(particle_spacing=0.146 / res), **_options(dim)).particle_count

    while size(hi) < count:
        lo, hi = hi, hi * 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if size(mid) < count else (lo, mid)
    return hi


def _options(dim: int) -> dict:
    return {"depth": 0.073} if dim == 3 else {}


def _time(fn, repeat: int, device) -> list[float]:
    import warp as wp

    out = []
    for _ in range(repeat):
        wp.synchronize_device(device)
        t0 = time.perf_counter()
        fn()
        wp.synchronize_device(device)
        out.append(time.perf_counter() - t0)
    return out


def benchmark_state(
    particle_count: int, *, device=None, dim: int = 2, repeat: int = 10, warmup_steps: int = 20, params=None
):
    """Stage timings [s] of one dam-break state of about `particle_count` particles, as a dict."""
    import warp as wp

    from . import kernels as K
    from .params import MPSParams
    from .scenes import build_scene
    from .solver import MPSSolver

    base = (params or MPSParams()).replace(dim=dim)
    res = _resolution_for(particle_count, dim, base)
    p = base.replace(particle_spacing=0.146 / res)
    scene = build_scene("dam_break", p, **_options(dim))
    s = MPSSolver(scene, p, device=device)
    dt = 0.1 * p.particle_spacing / math.sqrt(2 * p.gravity * 0.292)  # Courant 0.1 at the collapse speed
    for _ in range(warmup_steps):
        s.step(dt)
    # the state every stage is timed on: neighbours, r*, n*, surface, matrix of the next step
    s._build_neighbors()
    s._apply_explicit_forces(dt)
    s._compute_number_density()
    s._detect_free_surface()
    s._assemble_pressure(dt)

    # neighbour interactions: pairs inside r_e of each loop, counted on the host once
    x = s.positions_star.numpy()
    nbr, cnt = s.neighbors.numpy(), s.neighbor_counts.numpy()
    rows = np.repeat(np.arange(len(cnt)), cnt)
    cols = np.concatenate([nbr[i, : cnt[i]] for i in range(len(cnt))]) if len(rows) else np.zeros(0, int)
    dist = np.linalg.norm(x[cols] - x[rows], axis=1)
    l0 = p.particle_spacing
    pairs = {
        "list": int(len(rows)),
        "number_density": int((dist < p.radius_number_density * l0).sum()),
        "laplacian": int((dist < p.radius_laplacian * l0).sum()),
        "gradient": int((dist < p.radius_gradient * l0).sum()),
    }
    pcg = s.pcg
    matrix = (s.matrix_columns, s.matrix_counts, s.off_diagonal, s.diagonal)

    def cg_solve():
        wp.launch(
            K.initial_pressure_guess,
            dim=s.particle_count,
            inputs=[s.kinds, s.free_surface, s.pressure],
            outputs=[pcg.x],
            device=s.device,
        )
        s._solve_pressure()

    iter_batch = 50

    def cg_iterations():
        # tolerance 0: the batch never converges, every iteration does its full work
        pcg.x.zero_()
        pcg.start(matrix, s.inv_diagonal, s.rhs, tolerance=0.0, max_iterations=10**9)
        pcg._iterations(matrix, s.inv_diagonal, iter_batch)

    stages = {
        "hash-grid build": lambda: s.grid.build(s.positions, s.search_radius),
        "neighbour list": s._build_neighbors,
        "explicit viscosity + gravity": lambda: s._apply_explicit_forces(dt),
        "number density": s._compute_number_density,
        "free-surface flags": s._detect_free_surface,
        "pressure assembly": lambda: s._assemble_pressure(dt),
        f"CG start + {iter_batch} iterations (uncaptured)": cg_iterations,
        "CG solve": cg_solve,
        "pressure-gradient correction": lambda: s._correct(dt),
    }
    if p.collision:
        stages["collision"] = lambda: s._apply_collisions(dt)
    if p.particle_shifting > 0.0:
        stages["particle shifting"] = s._shift_particles  # issue 8 (the other options time as their stage)
    rows_out = {}
    for name, fn in stages.items():
        fn()  # warm
        t = _time(fn, repeat, s.device)
        rows_out[name] = t
    cg = s.pcg.last
    # whole step last: it moves the state on
    step_times = _time(lambda: s.step(dt), repeat, s.device)
    rows_out["whole step"] = step_times

    def summary(ts):
        return {
            "median_s": float(np.median(ts)),
            "p10_s": float(np.percentile(ts, 10)),
            "p90_s": float(np.percentile(ts, 90)),
        }

    result = {
        "particles": s.particle_count,
        "fluid": scene.fluid_count,
        "a_over_l0": res,
        "dim": dim,
        "pairs": pairs,
        "cg": {"iterations": cg.iterations, "relative_residual": cg.relative_residual, "graph": pcg.graph},
        "stages": {k: summary(v) for k, v in rows_out.items()},
    }
    st = result["stages"]
    st[f"CG start + {iter_batch} iterations (uncaptured)"]["per_iteration_s"] = (
        st[f"CG start + {iter_batch} iterations (uncaptured)"]["median_s"] / iter_batch
    )
    result["particle_steps_per_s"] = s.particle_count / st["whole step"]["median_s"]
    result["interactions_per_s"] = {
        "neighbour list": pairs["list"] / st["neighbour list"]["median_s"],
        "number density": pairs["number_density"] / st["number density"]["median_s"],
        "explicit viscosity + gravity": pairs["laplacian"] / st["explicit viscosity + gravity"]["median_s"],
        "pressure-gradient correction": pairs["gradient"] / st["pressure-gradient correction"]["median_s"],
    }
    return result


def _markdown(report: dict) -> str:
    lines = [
        f"device {report['device']} ({report['device_name']}), warp {report['warp_version']}, "
        f"{report['precision']}, {report['dim']}D dam break, {report['date']}",
        "",
    ]
    for r in report["runs"]:
        lines.append(
            f"**{r['particles']:,} particles** ({r['fluid']:,} fluid, a/l0 = {r['a_over_l0']}); CG "
            f"{r['cg']['iterations']} iterations to {r['cg']['relative_residual']:.1e} ({r['cg']['graph']} graph); "
            f"{r['particle_steps_per_s']:.3g} particle-steps/s"
        )
        lines.append("")
        lines.append("| stage | median [ms] | p10-p90 [ms] | interactions/s |")
        lines.append("|---|---|---|---|")
        for name, t in r["stages"].items():
            ips = r["interactions_per_s"].get(name)
            extra = f" ({t['per_iteration_s'] * 1e3:.3f} per iteration)" if "per_iteration_s" in t else ""
            lines.append(
                f"| {name} | {t['median_s'] * 1e3:.3f}{extra} | {t['p10_s'] * 1e3:.3f}-{t['p90_s'] * 1e3:.3f} | "
                f"{'' if ips is None else f'{ips:.3g}'} |"
            )
        lines.append("")
    return "\n".join(lines)


def bench(args) -> int:
    import warp as wp
    from tqdm import tqdm

    from .params import MPSParams

    wp.config.log_level = wp.LOG_WARNING
    wp.init()
    dev = wp.get_device(args.device)
    report = {
        "date": date.today().isoformat(),
        "device": str(dev),
        "device_name": dev.name if dev.is_cuda else platform.processor() or platform.machine(),
        "warp_version": wp.__version__,
        "precision": "float32",
        "dim": args.dim,
        "repeat": args.repeat,
        "params": json.loads(MPSParams().to_json()),
        "runs": [],
    }
    for count in tqdm(args.particle_count, desc="bench", unit="size", disable=args.quiet):
        report["runs"].append(benchmark_state(count, device=args.device, dim=args.dim, repeat=args.repeat))
    text = _markdown(report)
    print(text)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
        print(f"wrote {args.json}", file=sys.stderr)
    return 0
