"""The multigrid preconditioner of the pressure CG (issue 5; warp_mps.multigrid, kernels.multigrid).

References: the Galerkin coarse operators against P^T A P formed by scipy from the exported matrix of eq. 10;
the V-cycle M^-1 as an explicit matrix (applied to every unit vector) for symmetry and definiteness, the
properties PCG needs; the multigrid-PCG pressure against a float64 sparse direct solve; the dam break with
multigrid against the Jacobi run, with the spread of two equally valid Jacobi runs as the noise level.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
import warp as wp

from warp_mps import MPSParams, MPSSolver, build_scene, validation
from warp_mps.multigrid import level_shapes
from warp_mps.params import ParameterError

U32 = 2.0**-24  # float32 unit round-off
U64 = 2.0**-53
DT = 1.0e-3  # [s]: the first step of a run at rest

# Small tanks: coarsened to <= 8 cells (multigrid_coarsest_cells; the default 64 would leave them one stencil
# level above the dense one), so that the V-cycle passes through several stencil levels.
SCENES = {
    "still_water-2d": (2, 0.004, "still_water", {"water_depth": 0.1, "tank_width": 0.1, "tank_height": 0.12}),
    "dam_break-2d": (
        2,
        0.004,
        "dam_break",
        {"column_width": 0.05, "column_height": 0.1, "tank_width": 0.15, "tank_height": 0.12},
    ),
    "still_water-3d": (
        3,
        0.01,
        "still_water",
        {"water_depth": 0.1, "tank_width": 0.1, "tank_height": 0.12, "depth": 0.06},
    ),
}


def assembled(name: str, device: str, **changes) -> MPSSolver:
    """Scene `name` with the multigrid preconditioner, through the stages of one step up to the assembly of
    eq. 10 and the multigrid set-up (as tests/test_pressure_solve.py does for the Jacobi path)."""
    dim, spacing, scene_name, options = SCENES[name]
    settings = {"pressure_preconditioner": "multigrid", "multigrid_coarsest_cells": 8, **changes}
    params = MPSParams(dim=dim, particle_spacing=spacing, **settings)
    solver = MPSSolver(build_scene(scene_name, params, **options), params, device=device)
    solver._build_neighbors()
    solver._set_time_step(DT)
    solver._apply_explicit_forces()
    solver._apply_collisions()
    solver._compute_number_density()
    solver._detect_free_surface()
    solver._assemble_pressure()
    assert int(solver._overflow.numpy()[0]) == 0, "neighbour list overflowed: the stored rows are truncated"
    assert len(solver.multigrid.levels) >= 3, "too small: the V-cycle would have no stencil level below level 1"
    return solver


def particle_matrix(solver: MPSSolver) -> sp.csr_matrix:
    """The whole n x n matrix of eq. 10 (identity rows included), float64 copies of the float32 entries."""
    n = solver.particle_count
    cols = solver.matrix_columns.numpy().T  # slot-major [slot, row]
    counts = solver.matrix_counts.numpy()
    off = solver.off_diagonal.numpy().T.astype(np.float64)
    rows, slots = np.nonzero(np.arange(cols.shape[1])[None, :] < counts[:, None])
    full = sp.csr_matrix((off[rows, slots], (rows, cols[rows, slots])), shape=(n, n))
    return (full + sp.diags(solver.diagonal.numpy().astype(np.float64))).tocsr()


def stencil_matrix(level) -> sp.csr_matrix:
    """A cell level's stencil values [slot, cell] as a cells x cells matrix."""
    values = level.values.numpy().astype(np.float64)
    dims, half = np.array(level.dims), np.array(level.half)
    cells = level.cells
    c = np.stack(np.unravel_index(np.arange(cells), dims[::-1]), axis=1)[:, ::-1]  # (x, y, z), x fastest
    w = 2 * half + 1
    rows, cols, data = [], [], []
    for k in range(level.slots):
        d = np.array([k % w[0], (k // w[0]) % w[1], k // (w[0] * w[1])]) - half
        cj = c + d
        ok = np.all((cj >= 0) & (cj < dims), axis=1) & (values[k] != 0.0)
        rows.append(np.flatnonzero(ok))
        cols.append((cj[ok, 2] * dims[1] + cj[ok, 1]) * dims[0] + cj[ok, 0])
        data.append(values[k, ok])
    return sp.csr_matrix((np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))), shape=(cells, cells))


def merge_prolongation(fine, coarse) -> sp.csr_matrix:
    """P of a 2 x 2 (x 2) merge: fine cell (x, y, z) -> coarse cell (x // 2, y // 2, z // 2)."""
    dims, cdims = np.array(fine.dims), np.array(coarse.dims)
    c = np.stack(np.unravel_index(np.arange(fine.cells), dims[::-1]), axis=1)[:, ::-1] // 2
    parent = (c[:, 2] * cdims[1] + c[:, 1]) * cdims[0] + c[:, 0]
    return sp.csr_matrix((np.ones(fine.cells), (np.arange(fine.cells), parent)), shape=(fine.cells, coarse.cells))


def test_level_shapes():
    # r_e = 4 l0 over cells of 2 l0: half-width 2 (5 x 5 stencil); a 2 x 2 merge of a +-2 stencil reaches +-1.
    shapes = level_shapes(2, np.array([1.0, 0.5, 0.0]), 0.02, 0.04)
    assert shapes[0] == ((50, 25, 1), (2, 2, 0))
    assert [s[1] for s in shapes[1:]] == [(1, 1, 0)] * (len(shapes) - 1)
    assert [s[0] for s in shapes[1:]] == [(25, 13, 1), (13, 7, 1), (7, 4, 1)]  # 28 <= 64 cells: the coarsest
    assert level_shapes(3, np.array([0.1, 0.1, 0.1]), 0.02, 0.04)[0] == ((5, 5, 5), (2, 2, 2))


@pytest.mark.parametrize("name", list(SCENES))
def test_galerkin_operators(device, name):
    # Reference: A_1 = P^T A P with P_iI = 1 for the unknown row i in cell I (scipy, float64 from the float32 A),
    # then A_{l+1} = P_l^T A_l P_l for every 2 x 2 (x 2) merge, each built from the device's previous level.
    # Each device entry is a float32 sum of the same K terms in another order: |error| <= K u sum |terms|
    # (Higham, Accuracy and Stability, eq. 4.4), with K the entry's term count and sum |terms| = (P^T |A| P)_IJ.
    solver = assembled(name, device)
    mg = solver.multigrid
    A = particle_matrix(solver)
    aggregate = mg.aggregate.numpy()
    unknown = (solver.kinds.numpy() != 2) & (solver.free_surface.numpy() == 0)
    assert np.array_equal(aggregate >= 0, unknown), "aggregated rows are not the unknowns of eq. 10"
    rows = np.flatnonzero(aggregate >= 0)
    first = mg.levels[0]
    P = sp.csr_matrix((np.ones(len(rows)), (rows, aggregate[rows])), shape=(solver.particle_count, first.cells))
    fine_ops = [(A, P)]
    for fine, coarse in zip(mg.levels[:-1], mg.levels[1:], strict=True):
        fine_ops.append((stencil_matrix(fine), merge_prolongation(fine, coarse)))
    for (Af, Pf), level in zip(fine_ops, mg.levels, strict=True):
        expected = (Pf.T @ Af @ Pf).toarray()
        bound_terms = (Pf.T @ abs(Af) @ Pf).toarray()
        terms = (Pf.T @ (Af != 0).astype(np.float64) @ Pf).toarray()
        got = stencil_matrix(level).toarray()
        err = np.abs(got - expected)
        tol = terms * U32 * bound_terms + 1e-30
        assert np.all(err <= tol), f"level {level.dims}: worst |error| / bound {np.max(err / tol):.3g}"
        assert np.count_nonzero(expected) > level.cells // 4, "near-empty level: nothing tested"
    # The 2D level-1 stencil is the +-2 of the brief (r_e = 4 l0, cells of 2 l0), +-1 below.
    assert first.half[:2] == (2, 2) and all(lv.half[0] == 1 for lv in mg.levels[1:])


def explicit_preconditioner(solver: MPSSolver) -> tuple[np.ndarray, np.ndarray]:
    """(M^-1 restricted to the unknowns as a dense matrix, the unknowns' indices): one V-cycle per unit vector."""
    mg, n = solver.multigrid, solver.particle_count
    idx = np.flatnonzero(mg.aggregate.numpy() >= 0)
    dtype = solver.pcg.dtype
    r = wp.zeros(n, dtype=dtype, device=solver.device)
    z = wp.zeros(n, dtype=dtype, device=solver.device)
    status = wp.zeros(3, dtype=wp.int32, device=solver.device)  # running: every kernel works
    mg.apply(r, z, status)  # compile
    with wp.ScopedCapture(device=solver.device, force_module_load=True) as capture:  # one replay per column
        mg.apply(r, z, status)
    basis = np.zeros(n)
    columns = []
    for i in idx:
        basis[i] = 1.0
        r.assign(basis)
        basis[i] = 0.0
        wp.capture_launch(capture.graph)
        columns.append(z.numpy().astype(np.float64)[idx])
    return np.stack(columns, axis=1), idx


@pytest.mark.parametrize("name", ["still_water-2d", "dam_break-2d", "still_water-3d"])
def test_vcycle_symmetric_positive_definite(device, name):
    # In exact arithmetic M^-1 = the V-cycle is symmetric (the same Jacobi sweeps before and after, exact
    # coarsest solve) and positive definite (0 < omega lambda(D^-1 A) < 2; warp_mps.multigrid). In float64
    # (cg_precision) its columns are each a chain of ~(levels x stencil slots) roundings of size u |M|:
    # the asymmetry stays below 1e4 u ||M||; the smallest eigenvalue of the symmetric part is positive.
    solver = assembled(name, device, cg_precision="float64")
    M, _ = explicit_preconditioner(solver)
    scale = np.abs(M).max()
    asym = np.abs(M - M.T).max() / scale
    assert asym <= 1e4 * U64, f"max |M - M^T| / max |M| = {asym:.3g} > {1e4 * U64:.3g}"
    eig = np.linalg.eigvalsh(0.5 * (M + M.T))
    assert eig[0] > 0.0, f"smallest eigenvalue of M^-1 {eig[0]:.3g}: not positive definite"
    # x^T M y = y^T M x for random x, y, as the brief states it (follows from the above; here checked directly).
    rng = np.random.default_rng(5)
    x, y = rng.standard_normal((2, M.shape[0]))
    lhs, rhs = x @ M @ y, y @ M @ x
    assert abs(lhs - rhs) <= 1e4 * U64 * np.abs(x) @ np.abs(M) @ np.abs(y), (lhs, rhs)


def test_vcycle_float32_positive(device):
    # The float32 V-cycle (the default precision) is symmetric to float32 rounding, 1e4 u32 relative, and its
    # symmetric part stays definite: the property the CG's r.z > 0 relies on.
    solver = assembled("still_water-2d", device)
    M, _ = explicit_preconditioner(solver)
    asym = np.abs(M - M.T).max() / np.abs(M).max()
    assert asym <= 1e4 * U32, f"max |M - M^T| / max |M| = {asym:.3g}"
    assert np.linalg.eigvalsh(0.5 * (M + M.T))[0] > 0.0


def export_unknowns(solver: MPSSolver):
    A = particle_matrix(solver)
    idx = np.flatnonzero(solver.multigrid.aggregate.numpy() >= 0)
    return A[idx][:, idx].tocsr(), solver.rhs.numpy().astype(np.float64)[idx], idx


@pytest.mark.parametrize("name", list(SCENES))
def test_multigrid_pcg_agrees_with_direct_solve(device, name):
    # As tests/test_pressure_solve.py::test_pcg_agrees_with_direct_solve for the Jacobi CG: the reported
    # residual meets the tolerance, the true float64 residual of the float32 iterate is within the rounding
    # gap sqrt((it + 1) K) u (1 + || |A| |x| || / ||b||) of it, and the forward error is within cond(A) x the
    # true residual (exact: ||x - x*|| / ||x*|| <= cond ||b - A x|| / ||b||).
    solver = assembled(name, device)
    tol = solver.params.cg_tolerance
    A, b, idx = export_unknowns(solver)
    solver._initial_pressure_guess()
    iterations, reported, converged = solver._solve_pressure()
    x_all = solver.pcg.x.numpy().astype(np.float64)
    assert np.all(np.delete(x_all, idx) == 0.0), "P != 0 on a dummy or free-surface row (identity, b = 0)"
    assert converged and reported <= tol, f"converged {converged}, residual {reported:.3g} vs tol {tol:g}"
    x = x_all[idx]
    b_norm = np.linalg.norm(b)
    true_rel = np.linalg.norm(b - A @ x) / b_norm
    k_max = int(np.diff(A.indptr).max())
    gap = math.sqrt((iterations + 1) * k_max) * U32 * (1.0 + np.linalg.norm(abs(A) @ np.abs(x)) / b_norm)
    assert abs(true_rel - reported) <= gap, f"true residual {true_rel:.3g} vs reported {reported:.3g} (gap {gap:.3g})"
    x_direct = spla.spsolve(A.tocsc(), b)
    if A.shape[0] <= 2500:
        eig = np.linalg.eigvalsh(A.toarray())
        cond = eig[-1] / eig[0]
    else:
        cond = float(np.linalg.cond(A.toarray()))
    err = np.linalg.norm(x - x_direct) / np.linalg.norm(x_direct)
    assert err <= cond * true_rel * 1.001 + 1e-12, f"forward error {err:.3g} > cond {cond:.3g} x {true_rel:.3g}"
    # and the Jacobi CG on the same system needs more iterations: the point of the preconditioner
    solver.pcg.preconditioner = None
    solver.pcg._graphs.clear()
    solver._initial_pressure_guess()
    jacobi_iterations, jacobi_residual, _ = solver._solve_pressure()
    assert jacobi_residual <= tol
    assert iterations < jacobi_iterations, f"multigrid {iterations} >= Jacobi {jacobi_iterations} iterations"


def test_float64_cg_with_multigrid(device):
    # cg_precision = "float64": the V-cycle runs in float64 too; the true residual then tracks the reported
    # one to float64 rounding of the float32 matrix entries, far below a 1e-9 tolerance's gap.
    solver = assembled("still_water-2d", device, cg_precision="float64", cg_tolerance=1e-9)
    A, b, idx = export_unknowns(solver)
    solver._initial_pressure_guess()
    iterations, reported, converged = solver._solve_pressure()
    x = solver.pcg.x.numpy()[idx]
    true_rel = np.linalg.norm(b - A @ x) / np.linalg.norm(b)
    assert converged and reported <= 1e-9
    assert true_rel <= 1e-9 + math.sqrt((iterations + 1) * 60) * U64 * 1e3, true_rel


def test_default_allocates_no_multigrid():
    # "model only what a scene requires": the Jacobi default builds no multigrid arrays
    p = MPSParams(particle_spacing=0.146 / 8)
    s = MPSSolver(build_scene("dam_break", p), p, device="cpu")
    assert s.multigrid is None and s.pcg.preconditioner is None


@pytest.mark.parametrize(
    "field, value",
    [
        ("pressure_preconditioner", "amg"),
        ("multigrid_cell_ratio", 0.5),
        ("multigrid_sweeps", 0),
        ("multigrid_sweeps", 1.5),
        ("multigrid_jacobi_weight", 0.0),
        ("multigrid_jacobi_weight", 1.2),
        ("multigrid_over_correction", 4.0),
        ("multigrid_coarsest_cells", 0),
        ("multigrid_coarsest_cells", 8.0),
    ],
)
def test_parameters_validated(field, value):
    with pytest.raises(ParameterError, match=field):
        MPSParams(**{field: value})


def test_dam_break_front_agrees_with_jacobi():
    # The dam break at a/l0 = 10 to T = 2 with each preconditioner. Both CGs meet the same relative residual
    # (1e-6), so the runs differ by a solve error of that size amplified by the flow; the noise level is the
    # spread between two equally valid Jacobi runs (tolerance 1e-6 and 1e-7), max |dZ| = 7.7e-5 here. The
    # multigrid front Z(T) = z / a is a sample of the same perturbation: it must lie within 4x that spread (one
    # sample against another) plus 1e-4 (a floor, should the two Jacobi runs agree by chance) at every frame.
    # Measured: 1.4e-5. Martin & Moyce (assets/) as a check that both are the validated run: front RMS < 0.5.
    assets = str(Path(__file__).resolve().parent.parent / "assets")
    kw = {"T_end": 2.0, "device": "cpu", "assets": assets}
    jacobi = validation.run_dam_break(10, **kw)
    tighter = validation.run_dam_break(10, params=MPSParams(cg_tolerance=1e-7), **kw)
    multigrid = validation.run_dam_break(10, params=MPSParams(pressure_preconditioner="multigrid"), **kw)
    noise = np.max(np.abs(tighter.Z - jacobi.Z))
    diff = np.max(np.abs(multigrid.Z - jacobi.Z))
    bound = 4.0 * noise + 1e-4
    assert diff <= bound, f"multigrid front off the Jacobi one by {diff:.3g} > 4 x noise {noise:.3g} + 1e-4"
    assert multigrid.front["rms"] < 0.5, multigrid.front
    assert multigrid.outside == 0 and multigrid.fluid_count[1] == multigrid.fluid_count[0]


def dam_break_state(steps: int = 40, **changes) -> dict:
    p = MPSParams(particle_spacing=0.146 / 10, pressure_preconditioner="multigrid", **changes)
    solver = MPSSolver(build_scene("dam_break", p), p, device="cpu")
    for _ in range(steps):
        solver.step()
    return solver.snapshot()


def test_multigrid_runs_are_deterministic_on_the_cpu():
    # On the CPU Warp runs a kernel's threads in order, so the atomic sums of the set-up and of the restriction
    # (kernels.multigrid) add in a fixed order: two runs, and runs with and without the captured stage graphs and
    # CG batches, are bit-identical. (On CUDA the atomics' order varies: equal to rounding only.)
    a = dam_break_state()
    b = dam_break_state()
    c = dam_break_state(stage_graphs=False, cg_graph="none")
    for key in ("positions", "velocities", "pressure", "number_density", "free_surface"):
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
        np.testing.assert_array_equal(a[key], c[key], err_msg=key)
