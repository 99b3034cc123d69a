"""`python -m warp_mps bench`: time each stage of the MPS step on a representative dam-break state.

For each particle count: build the dam break at the resolution that gives about that many particles,
advance `--warmup-steps` steps at a fixed dt (the column starts to collapse, kernels compile), then time
each stage `--repeat` times, synchronising the device around each call. Medians and spread (p10-p90),
particle-steps per second for the whole step, neighbour interactions per second for the neighbour loops.
Last, the same state with the multigrid-preconditioned CG (issue 5, docs/multigrid.md): its set-up, solve and
whole step, and its iterations in the header.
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
    """a/l0 whose dam-break scene holds about `count` particles (within a few per cent): from a small scene,
    scaled by (count / size)^(1/dim) and corrected twice at the size reached (walls make it grow slower)."""
    from .scenes import build_scene

    def size(res: int) -> int:
        return build_scene("dam_break", base.replace(particle_spacing=0.146 / res), **_options(dim)).particle_count

    res = 8
    for _ in range(3):
        res = max(2, round(res * (count / size(res)) ** (1.0 / dim)))
    return res


def _options(dim: int) -> dict:
    return {"depth": 0.073} if dim == 3 else {}


def _time(fn, repeat: int, device, inner: int = 1) -> list[float]:
    """Wall times [s] of fn, synchronised around; with inner > 1, of `inner` back-to-back calls per sample,
    divided by inner (short kernels: the launch queue stays full, the sync is paid once)."""
    import warp as wp

    out = []
    for _ in range(repeat):
        wp.synchronize_device(device)
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        wp.synchronize_device(device)
        out.append((time.perf_counter() - t0) / inner)
    return out


def copy_bandwidth(device, nbytes: int = 1 << 30, repeat: int = 10) -> float:
    """Device-to-device copy bandwidth [B/s]: bytes read + written by wp.copy of one large array."""
    import warp as wp

    n = nbytes // 4
    src = wp.zeros(n, dtype=wp.float32, device=device)
    dst = wp.zeros_like(src)
    wp.copy(dst, src)  # warm
    t = float(np.median(_time(lambda: wp.copy(dst, src), repeat, device)))
    return 2.0 * n * 4 / t


def _listed_pairs(nbr: np.ndarray, cnt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of every stored slot of an ELL neighbour list."""
    mask = np.arange(nbr.shape[1])[None, :] < cnt[:, None]
    rows = np.broadcast_to(np.arange(len(cnt))[:, None], nbr.shape)[mask]
    return rows, nbr[mask]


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
    s._set_time_step(dt)  # the stages below read it from the device
    s._apply_explicit_forces()
    s._compute_number_density()
    s._detect_free_surface()
    s._assemble_pressure()

    # neighbour interactions: pairs inside r_e of each loop, counted on the host once
    x = s.positions_star.numpy()
    rows, cols = _listed_pairs(s.neighbors.numpy().T, s.neighbor_counts.numpy())
    dist = np.linalg.norm(x[cols] - x[rows], axis=1)
    l0 = p.particle_spacing
    pairs = {
        "list": int(len(rows)),
        "number_density": int((dist < p.radius_number_density * l0).sum()),
        "laplacian": int((dist < p.radius_laplacian * l0).sum()),
        "gradient": int((dist < p.radius_gradient * l0).sum()),
        "matrix": int(s.matrix_counts.numpy().sum()),
    }
    pcg = s.pcg
    matrix = (s.matrix_columns, s.matrix_counts, s.off_diagonal, s.diagonal)

    def cg_solve():
        s._initial_pressure_guess()
        s._solve_pressure()

    iter_batch = 50

    def cg_iterations():
        # tolerance 0: the batch never converges, every iteration does its full work
        pcg.x.zero_()
        pcg.start(matrix, s.inv_diagonal, s.rhs, tolerance=0.0, max_iterations=10**9)
        pcg._iterations(matrix, s.inv_diagonal, iter_batch)

    not_done = wp.zeros(1, dtype=wp.int32, device=s.device)  # the CG's stop flag, down: the product is computed

    def matvec():
        wp.launch(
            K.multiply_pressure_matrix,
            dim=s.particle_count,
            inputs=[*matrix, pcg.p, not_done],
            outputs=[pcg.q],
            device=s.device,
        )

    stages = {
        "hash-grid build": lambda: s.grid.build(s.positions, s.search_radius),
        "neighbour list": s._build_neighbors,
        "explicit viscosity + gravity": s._apply_explicit_forces,
        "number density": s._compute_number_density,
        "free-surface flags": s._detect_free_surface,
        "pressure assembly": s._assemble_pressure,
        f"CG start + {iter_batch} iterations (uncaptured)": cg_iterations,
        "CG mat-vec": matvec,
        "CG solve": cg_solve,
        "pressure-gradient correction": s._correct,
    }
    if p.collision:
        stages["collision"] = s._apply_collisions
    if p.particle_shifting > 0.0:
        stages["particle shifting"] = s._shift_particles  # issue 8 (the other options time as their stage)
    if p.velocity_filter > 0.0:
        stages[f"velocity filter (order {p.velocity_filter_order})"] = s._filter_grid_velocity  # sessions 8, 9
    stages["stages before the solve, launched"] = s._stages_before_solve
    if s._stage_graphs is not None:
        stages["stages before the solve, one graph"] = lambda: s._run_stages("before the solve", s._stages_before_solve)
    # Layout study (kernels/layout.py): the same loops over row-major copies of the list and the matrix
    # (the solver's are slot-major).
    n, m = s.particle_count, s.max_neighbors
    nbr_t = wp.zeros((n, m), dtype=wp.int32, device=s.device)
    cols_t = wp.zeros((n, m), dtype=wp.int32, device=s.device)  # the matrix row-major (the solver's is slot-major)
    vals_t = wp.zeros((n, m), dtype=float, device=s.device)
    wp.launch(K.transpose_slots, dim=n, inputs=[s.neighbors, s.neighbor_counts, nbr_t], device=s.device)
    wp.launch(K.transpose_slots, dim=n, inputs=[s.matrix_columns, s.matrix_counts, cols_t], device=s.device)
    wp.launch(K.transpose_slots, dim=n, inputs=[s.off_diagonal, s.matrix_counts, vals_t], device=s.device)
    density_t = wp.zeros_like(s.number_density)
    stages["number density, row-major list"] = lambda: wp.launch(
        K.compute_number_density_row_major,
        dim=n,
        inputs=[s.positions_star, nbr_t, s.neighbor_counts, s.constants.radius_number_density],
        outputs=[density_t],
        device=s.device,
    )
    stages["CG mat-vec, row-major matrix"] = lambda: wp.launch(
        K.multiply_pressure_matrix_row_major,
        dim=n,
        inputs=[cols_t, s.matrix_counts, vals_t, s.diagonal, pcg.p],
        outputs=[pcg.q],
        device=s.device,
    )
    inner = (
        {
            "CG mat-vec": 20,
            "number density": 5,
            "CG mat-vec, row-major matrix": 20,
            "number density, row-major list": 5,
        }
        if s.device.is_cuda
        else {}
    )
    rows_out = {}
    for name, fn in stages.items():
        fn()  # warm
        rows_out[name] = _time(fn, repeat, s.device, inner.get(name, 1))
    cg = s.pcg.last
    # the slot-major copies give the same numbers (else the timings compare different work)
    s._compute_number_density()
    stages["number density, row-major list"]()
    agrees = bool(np.array_equal(density_t.numpy(), s.number_density.numpy()))
    # the CG without its captured batches: the gain of the graphs
    graph_mode = pcg.graph
    pcg.graph = "none"
    rows_out["CG solve, no graph"] = _time(cg_solve, max(3, repeat // 2), s.device)
    pcg.graph = graph_mode
    # whole step last: it moves the state on
    step_times = _time(lambda: s.step(dt), repeat, s.device)
    rows_out["whole step"] = step_times
    if s._stage_graphs is not None:
        graphs, s._stage_graphs = s._stage_graphs, None
        rows_out["whole step, no stage graphs"] = _time(lambda: s.step(dt), repeat, s.device)
        s._stage_graphs = graphs

    # Issue 5: the multigrid-preconditioned CG on the same state (the Jacobi rows above are the default path):
    # its set-up (aggregation, Galerkin operators, coarsest factor; once per step), the solve, and the whole step.
    s._build_neighbors()  # the next step's system again, as timed above
    s._apply_explicit_forces()
    s._compute_number_density()
    s._detect_free_surface()
    s._assemble_pressure()
    multigrid = s.make_multigrid(p.replace(pressure_preconditioner="multigrid"), dtype=pcg.dtype)
    s.multigrid, pcg.preconditioner = multigrid, multigrid
    s._setup_multigrid()
    rows_out["multigrid set-up"] = _time(s._setup_multigrid, repeat, s.device)
    cg_solve()  # warm: compile, capture the batches
    rows_out["CG solve, multigrid"] = _time(cg_solve, repeat, s.device)
    cg_multigrid = pcg.last
    if s._stage_graphs is not None:
        s._stage_graphs = {}  # captured again, with the multigrid set-up in the stages before the solve
    s.step(dt)  # warm
    rows_out["whole step, multigrid"] = _time(lambda: s.step(dt), repeat, s.device)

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
        "cg_multigrid": {
            "iterations": cg_multigrid.iterations,
            "relative_residual": cg_multigrid.relative_residual,
            "levels": multigrid.describe(),
        },
        "stages": {k: summary(v) for k, v in rows_out.items()},
    }
    st = result["stages"]
    st[f"CG start + {iter_batch} iterations (uncaptured)"]["per_iteration_s"] = (
        st[f"CG start + {iter_batch} iterations (uncaptured)"]["median_s"] / iter_batch
    )
    result["particle_steps_per_s"] = s.particle_count / st["whole step"]["median_s"]
    result["particle_steps_per_s_multigrid"] = s.particle_count / st["whole step, multigrid"]["median_s"]
    # Compulsory traffic [B], each array element moved once (gathers of x / positions assumed cached):
    # mat-vec: counts, diagonal, x, y (4 B each per row) + column index and value per stored entry;
    # number density: positions (12 B) + count + n per particle, one 4 B index per listed neighbour.
    result["bytes"] = {
        "CG mat-vec": 16 * n + 8 * pairs["matrix"],
        "number density": 20 * n + 4 * pairs["list"],
    }
    result["bytes"]["CG mat-vec, row-major matrix"] = result["bytes"]["CG mat-vec"]
    result["bytes"]["number density, row-major list"] = result["bytes"]["number density"]
    result["particles_per_s"] = {k: n / st[k]["median_s"] for k in ("number density", "number density, row-major list")}
    # the copies give the same numbers (else the timings compare different work)
    result["slot_major_agrees"] = agrees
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
    if "copy_bandwidth_B_per_s" in report:
        bandwidth = report["copy_bandwidth_B_per_s"] / 1e9
        lines += [f"device copy bandwidth (wp.copy of 1 GiB, read + write): {bandwidth:.0f} GB/s", ""]
    for r in report["runs"]:
        lines.append(
            f"**{r['particles']:,} particles** ({r['fluid']:,} fluid, a/l0 = {r['a_over_l0']}); CG "
            f"{r['cg']['iterations']} iterations to {r['cg']['relative_residual']:.1e} ({r['cg']['graph']} graph); "
            f"{r['particle_steps_per_s']:.3g} particle-steps/s"
        )
        if "cg_multigrid" in r:
            mg = r["cg_multigrid"]
            lines.append("")
            lines.append(
                f"multigrid-preconditioned CG (pressure_preconditioner = multigrid; {mg['levels']}): "
                f"{mg['iterations']} iterations to {mg['relative_residual']:.1e}; "
                f"{r['particle_steps_per_s_multigrid']:.3g} particle-steps/s"
            )
        lines.append("")
        lines.append("| stage | median [ms] | p10-p90 [ms] | interactions/s | bytes moved | of copy bandwidth |")
        lines.append("|---|---|---|---|---|---|")
        for name, t in r["stages"].items():
            ips = r["interactions_per_s"].get(name)
            extra = f" ({t['per_iteration_s'] * 1e3:.3f} per iteration)" if "per_iteration_s" in t else ""
            nbytes = r.get("bytes", {}).get(name)
            frac = r.get("bandwidth_fraction", {}).get(name)
            lines.append(
                f"| {name} | {t['median_s'] * 1e3:.3f}{extra} | {t['p10_s'] * 1e3:.3f}-{t['p90_s'] * 1e3:.3f} | "
                f"{'' if ips is None else f'{ips:.3g}'} | {'' if nbytes is None else f'{nbytes / 1e6:.3g} MB'} | "
                f"{'' if frac is None else f'{100 * frac:.0f} %'} |"
            )
        lines.append("")
    return "\n".join(lines)


def bench(args) -> int:
    import warp as wp
    from tqdm import tqdm

    from .cli import parse_param_options
    from .params import MPSParams

    wp.config.log_level = wp.LOG_WARNING
    wp.init()
    params = MPSParams().replace(**parse_param_options(getattr(args, "set", None) or []))
    dev = wp.get_device(args.device)
    report = {
        "date": date.today().isoformat(),
        "device": str(dev),
        "device_name": dev.name if dev.is_cuda else platform.processor() or platform.machine(),
        "warp_version": wp.__version__,
        "precision": "float32",
        "dim": args.dim,
        "repeat": args.repeat,
        "params": json.loads(params.to_json()),
        "runs": [],
    }
    if dev.is_cuda:
        report["copy_bandwidth_B_per_s"] = copy_bandwidth(dev)
    for count in tqdm(args.particle_count, desc="bench", unit="size", disable=args.quiet):
        run = benchmark_state(count, device=args.device, dim=args.dim, repeat=args.repeat, params=params)
        if "copy_bandwidth_B_per_s" in report:
            run["bandwidth_fraction"] = {
                k: b / run["stages"][k]["median_s"] / report["copy_bandwidth_B_per_s"] for k, b in run["bytes"].items()
            }
        report["runs"].append(run)
    text = _markdown(report)
    print(text)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
        print(f"wrote {args.json}", file=sys.stderr)
    return 0
