"""The pressure Poisson system (eq. 10 with the Laplacian model eq. 8) and its device Jacobi PCG.

The solver is run through the stages of one step up to the assembly; the matrix is read back into
scipy over the unknowns (fluid and wall particles off the free surface, paper 2.5 and eq. 11) and
checked against eq. 10, for symmetry and definiteness, and against a float64 sparse direct solve.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
import warp as wp
from scipy.spatial import cKDTree

from warp_mps import MPSParams, MPSSolver, build_scene

U32 = 2.0**-24  # float32 unit round-off
DT = 1.0e-3  # [s]: the default time_step_max, the first step of a run at rest

SCENES = {
    "still_water-2d": (2, 0.01, "still_water", {"water_depth": 0.1, "tank_width": 0.1, "tank_height": 0.12}),
    "dam_break-2d": (
        2,
        0.01,
        "dam_break",
        {"column_width": 0.05, "column_height": 0.1, "tank_width": 0.15, "tank_height": 0.12},
    ),
    "still_water-3d": (
        3,
        0.02,
        "still_water",
        {"water_depth": 0.1, "tank_width": 0.1, "tank_height": 0.12, "depth": 0.06},
    ),
}


def assembled(name: str, device: str, surface_values=None, **changes) -> MPSSolver:
    """A solver of scene `name` after the stages of one step up to the assembly of eq. 10; `surface_values`
    (host array, one per particle) become the free-surface rows' Dirichlet values when given."""
    dim, spacing, scene_name, options = SCENES[name]
    params = MPSParams(dim=dim, particle_spacing=spacing, **changes)
    solver = MPSSolver(build_scene(scene_name, params, **options), params, device=device)
    if surface_values is not None:
        values = wp.array(np.asarray(surface_values, np.float32), dtype=float, device=solver.device)
        target = solver.add_surface_pressure_source(lambda: wp.copy(target, values))
    solver._build_neighbors()
    solver._set_time_step(DT)
    solver._apply_explicit_forces()
    if params.collision:  # as in MPSSolver.step: the optional textbook collision stage moves r*, u*
        solver._apply_collisions()
    solver._compute_number_density()
    solver._detect_free_surface()
    if solver.surface_pressure is not None:
        solver._fill_surface_pressure()
    solver._assemble_pressure()
    assert int(solver._overflow.numpy()[0]) == 0, "neighbour list overflowed: the stored rows are truncated"
    return solver


def export_system(solver: MPSSolver) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
    """(A, b, unknowns): eq. 10 over the unknowns, float64 copies of the float32 entries, and their indices.

    Rows of non-unknowns (dummies, free surface) are the identity with b = 0 and are left out; an
    unknown's off-diagonal entries only name unknowns (a known P_j = 0 moves nothing to b).
    """
    n = solver.particle_count
    nb = solver.matrix_columns.numpy().T  # stored slot-major [slot, row]
    counts = solver.matrix_counts.numpy()
    off = solver.off_diagonal.numpy().T.astype(np.float64)
    diag = solver.diagonal.numpy().astype(np.float64)
    rhs = solver.rhs.numpy().astype(np.float64)
    slot = np.arange(nb.shape[1])[None, :] < counts[:, None]
    rows, slots = np.nonzero(slot & (off != 0.0))
    full = sp.csr_matrix((off[rows, slots], (rows, nb[rows, slots])), shape=(n, n)) + sp.diags(diag)
    unknown = (solver.kinds.numpy() != 2) & (solver.free_surface.numpy() == 0)
    idx = np.flatnonzero(unknown)
    # No entry may couple an unknown to a non-unknown, or the restriction would drop part of A x.
    coupling = full[idx][:, np.flatnonzero(~unknown)]
    assert coupling.nnz == 0, f"{coupling.nnz} entries couple unknowns to dummy / free-surface particles"
    non_unknown = np.flatnonzero(~unknown)
    assert np.all(diag[non_unknown] == 1.0) and np.all(rhs[non_unknown] == 0.0), "non-unknown rows not identity"
    assert not np.any(slot[non_unknown] & (off[non_unknown] != 0.0)), "non-unknown rows have off-diagonal entries"
    return full[idx][:, idx].tocsr(), rhs[idx], idx


@pytest.mark.parametrize("name", list(SCENES))
def test_matrix_is_eq10(device, name):
    # A_ij = -2d/(lambda n0) w(|r*_j - r*_i|) (r_e = radius_laplacian), b_i = relaxation rho/dt^2 (n*_i - n0)/n0,
    # recomputed on the host in float64 from the device's float32 r* and n*. Each float32 entry passes
    # through at most 8 roundings (difference, dot, sqrt, re, re/r, -1, coef = 2d/(lambda n0), product),
    # each relative to at most re/r + 1 times coef (w's own error is ~u re/r, largest where w -> 0).
    solver = assembled(name, device)
    p, lat = solver.params, solver.lattice
    A, b, idx = export_system(solver)
    assert len(idx) > 20 and np.count_nonzero(b) > 0, "trivial system: nothing to test"
    pos = solver.positions_star.numpy().astype(np.float64)
    re = p.radius_laplacian * p.particle_spacing
    coef = 2.0 * p.dim / (lat.lambda_laplacian * lat.n0_laplacian)
    coo = A.tocoo()
    off = coo.row != coo.col
    i, j = idx[coo.row[off]], idx[coo.col[off]]
    r = np.linalg.norm(pos[j] - pos[i], axis=1)
    expected = -coef * np.maximum(re / r - 1.0, 0.0)
    tol = 8.0 * U32 * coef * (re / r + 1.0)
    err = np.abs(coo.data[off] - expected)
    assert np.all(err <= tol), f"off-diagonal: worst |error| / bound {np.max(err / tol):.3g}"
    # ... and no coupling is missing: every pair of unknowns closer than r_e (brute force at r*, minus a
    # float32 margin) has its entry, so the neighbour list built at r^n with its skin covered r*.
    pairs = cKDTree(pos[idx]).query_pairs(re * (1.0 - 1.0e-5), output_type="ndarray")
    present = A.toarray()[pairs[:, 0], pairs[:, 1]] != 0.0
    assert np.all(present), f"{np.count_nonzero(~present)} of {len(pairs)} unknown pairs within r_e have A_ij = 0"

    n_star = solver.number_density.numpy().astype(np.float64)[idx]
    n0 = lat.n0_number_density
    scale = p.relaxation * p.density / DT**2
    b_ref = scale * (n_star - n0) / n0
    b_tol = 6.0 * U32 * scale * (n_star + n0) / n0
    assert np.all(np.abs(b - b_ref) <= b_tol), f"rhs: worst |error| / bound {np.max(np.abs(b - b_ref) / b_tol):.3g}"


@pytest.mark.parametrize("name", list(SCENES))
def test_matrix_symmetric_positive_definite(device, name):
    solver = assembled(name, device)
    A, _, _ = export_system(solver)
    # w_ij and w_ji come from r*_j - r*_i and r*_i - r*_j, which differ only in sign, through the same
    # float32 operations, so the two entries are expected bit for bit equal. The check allows 4 ulp so
    # that a backend evaluating the two sides with a different operation order or contraction would
    # still pass, while any asymmetry of the model (e.g. a per-particle n* in the coefficient, or a
    # truncated neighbour list) is orders of magnitude larger.
    # One float32 ulp of a value a is at most 2 u |a|.
    dense = A.toarray()
    scale = np.maximum(np.abs(dense), np.abs(dense.T))
    coupled = scale > 0.0
    ulps = np.abs(dense - dense.T)[coupled] / (2.0 * U32 * scale[coupled])
    assert np.all(ulps <= 4.0), f"|A_ij - A_ji| up to {ulps.max():.3g} ulp (bound 4)"

    diag = A.diagonal()
    assert np.all(diag > 0.0), f"non-positive diagonal: min {diag.min():.3g}"
    # Weak diagonal dominance, A_ii >= sum_j |A_ij|: free-surface neighbours add to A_ii only. A_ii is a
    # float32 sum of the same K terms: allow (K + 2) u relative.
    off_sum = np.asarray(abs(A).sum(axis=1)).ravel() - diag
    k = np.diff(A.indptr)
    assert np.all(diag >= off_sum * (1.0 - (k + 2) * U32)), "row not weakly diagonally dominant"
    # Definite, not only semi-definite: every connected set of unknowns reaches the free surface.
    eig = np.linalg.eigvalsh(dense)
    assert eig[0] > 0.0, f"smallest eigenvalue {eig[0]:.3g}: singular or indefinite"


def solve_and_compare(solver: MPSSolver):
    A, b, idx = export_system(solver)
    iterations, reported, converged = solver._solve_pressure()
    x_all = solver.pcg.x.numpy().astype(np.float64)  # before the P >= 0 clamp, which is not part of the solve
    return A, b, idx, x_all, iterations, reported, converged


@pytest.mark.parametrize("name", list(SCENES))
def test_pcg_agrees_with_direct_solve(device, name):
    solver = assembled(name, device)
    tol = solver.params.cg_tolerance
    A, b, idx, x_all, iterations, reported, converged = solve_and_compare(solver)
    x = x_all[idx]
    outside = np.delete(x_all, idx)
    assert np.all(outside == 0.0), "P != 0 on a dummy or free-surface particle (identity rows, b = 0)"

    assert converged and reported <= tol, f"CG: converged {converged}, residual {reported:.3g} vs tol {tol:g}"

    # True residual in float64 of the float32 iterate. The reported one is the recursively updated
    # float32 r = r - alpha q; the two drift apart by the rounding of one mat-vec per iteration. With
    # the probabilistic rounding model (sums of n terms err ~ sqrt(n) u; Higham & Mary 2019), K_max
    # terms per row and ||A|| ||x|| ~ || |A| |x| ||, the gap is within
    #     sqrt((iterations + 1) K_max) u (||b|| + || |A| |x| ||) / ||b||.
    b_norm = np.linalg.norm(b)
    true_rel = np.linalg.norm(b - A @ x) / b_norm
    k_max = int(np.diff(A.indptr).max())
    ratio = np.linalg.norm(abs(A) @ np.abs(x)) / b_norm
    gap = math.sqrt((iterations + 1) * k_max) * U32 * (1.0 + ratio)
    assert abs(true_rel - reported) <= gap, (
        f"true residual {true_rel:.3g} vs reported {reported:.3g}: gap {abs(true_rel - reported):.3g} > {gap:.3g}"
    )

    # Forward error: x - x* = A^-1 (A x - b) and ||b|| <= ||A|| ||x*||, so
    #     ||x - x*|| / ||x*|| <= cond(A) ||b - A x|| / ||b||   (2-norm, exact).
    # spsolve's own float64 error, ~cond * 1e-16, is covered by the 1e-12 slack.
    x_direct = spla.spsolve(A.tocsc(), b)
    eig = np.linalg.eigvalsh(A.toarray())
    cond = eig[-1] / eig[0]
    err = np.linalg.norm(x - x_direct) / np.linalg.norm(x_direct)
    bound = cond * true_rel * 1.001 + 1e-12
    assert err <= bound, f"||x - x*|| / ||x*|| = {err:.3g} > cond {cond:.3g} x residual {true_rel:.3g}"
    # Sanity bound, independent of the measured residual: cond (tol + gap) < 1e-3 for these small
    # tanks (cond ~ 10-100), so a converged pressure is right to 0.1% in norm.
    assert cond * (tol + gap) < 1e-3, f"cond {cond:.3g}: the tank is too ill-conditioned for this test"
    assert err <= 1e-3, f"||x - x*|| / ||x*|| = {err:.3g} > 1e-3"


@pytest.mark.parametrize("check_every", [1, 3, 8])
def test_pcg_host_reads(device, check_every):
    # The loop launches check_every iterations per read of the convergence flag, and iterations launched
    # after convergence are no-ops: the count and the solution do not depend on check_every, and the host
    # waits once per batch, ceil(iterations / check_every) times (+1 only if the warm start already met
    # the tolerance: 0 iterations, one batch of no-ops, one read).
    solver = assembled("still_water-2d", device, cg_check_every=check_every, cg_graph="batch")
    _, _, _, x_all, iterations, _, converged = solve_and_compare(solver)
    reads = solver.pcg.last.host_reads
    expected = math.ceil(iterations / check_every)
    assert converged
    assert reads in (expected, expected + 1), f"{reads} host reads for {iterations} iterations / {check_every}"

    reference = assembled("still_water-2d", device, cg_check_every=1)
    _, _, _, x_ref, iterations_ref, _, _ = solve_and_compare(reference)
    assert iterations == iterations_ref, f"iteration count {iterations} depends on check_every (1: {iterations_ref})"
    np.testing.assert_array_equal(x_all, x_ref, err_msg="solution depends on check_every")
    if check_every == 8:
        assert iterations > 2 * check_every, f"only {iterations} iterations: too easy to show batching"
        assert reads <= iterations // 4, f"{reads} host reads for {iterations} iterations: not batched"


def test_pcg_iteration_cap(device):
    # Three iterations cannot reach 1e-6 (the system needs ~18): the solve stops at the cap and says so.
    solver = assembled("still_water-2d", device, cg_max_iterations=3)
    iterations, residual, converged = solver._solve_pressure()
    assert iterations == 3, f"{iterations} iterations with cg_max_iterations = 3"
    assert not converged, "CG stopped by the cap reported converged"
    assert residual > solver.params.cg_tolerance, f"residual {residual:.3g} at the cap"
    assert solver.pcg.last.host_reads == 1, "3 iterations fit one batch of cg_check_every = 8"


def test_pcg_zero_rhs_gives_zero_pressure(device):
    # b = 0 has the solution P = 0 (A is definite, test above). A warm start from the last step's pressure
    # must be driven to 0, or the solve must say it failed; it must not return garbage as converged.
    solver = assembled("still_water-2d", device)
    unknown = (solver.kinds.numpy() != 2) & (solver.free_surface.numpy() == 0)
    solver.rhs.zero_()
    x0 = np.where(unknown, 1000.0, 0.0).astype(np.float32)  # [Pa]
    solver.pcg.x.assign(x0)
    p = solver.params
    result = solver.pcg.solve(
        solver.matrix_columns,
        solver.matrix_counts,
        solver.off_diagonal,
        solver.diagonal,
        solver.inv_diagonal,
        solver.rhs,
        tolerance=p.cg_tolerance,
        max_iterations=p.cg_max_iterations,
        check_every=p.cg_check_every,
    )
    x = solver.pcg.x.numpy()
    assert np.all(np.isfinite(x)), "non-finite pressure"
    if result.converged:
        # ||x|| <= ||A^-1|| ||A x|| and A x ~ r: a converged answer to b = 0 is 0 up to round-off of x0.
        assert np.abs(x).max() <= 1e-3 * x0.max(), f"converged, but max |P| = {np.abs(x).max():.3g} Pa"


@pytest.mark.parametrize("graph", ["none", "batch", "while"])
def test_pcg_graph_modes_agree(device, graph):
    # The three ways of driving the iterations launch the same kernels in the same order, so the iteration
    # count and the solution are bit-identical; "while" keeps the loop on the device: one host read per solve.
    solver = assembled("still_water-2d", device, cg_graph=graph)
    iterations, _, converged = solver._solve_pressure()
    x = solver.pcg.x.numpy().copy()
    reference = assembled("still_water-2d", device, cg_graph="none")
    iterations_ref, _, _ = reference._solve_pressure()
    assert converged
    assert iterations == iterations_ref
    np.testing.assert_array_equal(x, reference.pcg.x.numpy())
    if solver.pcg.graph == "while":
        assert solver.pcg.last.host_reads == 1
    elif graph == "while":
        # Warp 1.19 on CUDA: the dot products allocate inside the conditional body; the solver must have
        # fallen back to the batch graph (measured on an H100), never to no graph or to an error.
        assert solver.device.is_cuda and solver.pcg.graph == "batch"


@pytest.mark.parametrize("name", ["still_water-2d", "dam_break-2d"])
def test_float64_cg_reaches_a_tolerance_below_the_float32_floor(device, name):
    # cg_precision = "float64": vectors, dots and scalars in float64 over the float32 matrix entries. The system
    # solved is then the float32-rounded A exactly, so the true residual of the float64 iterate follows the
    # recursion to float64 rounding: the gap bound of the float32 test with u = 2^-53 instead of 2^-24. At a
    # tolerance of 1e-9, far below the float32 floor (~1e-5 .. 1e-6 for these tanks), the true residual must
    # be <= tol + that gap.
    tol = 1e-9
    solver = assembled(name, device, cg_precision="float64", cg_tolerance=tol)
    A, b, idx, x_all, iterations, reported, converged = solve_and_compare(solver)
    assert solver.pcg.x.dtype == wp.float64
    assert converged and reported <= tol
    x = x_all[idx]
    b_norm = np.linalg.norm(b)
    true_rel = np.linalg.norm(b - A @ x) / b_norm
    k_max = int(np.diff(A.indptr).max())
    ratio = np.linalg.norm(abs(A) @ np.abs(x)) / b_norm
    gap = math.sqrt((iterations + 1) * k_max) * 2.0**-53 * (1.0 + ratio)
    assert true_rel <= tol + gap, f"true residual {true_rel:.3g} > {tol:g} + {gap:.3g}"
    # the float32 solve of the same system stalls above it: the reason for the option
    f32 = assembled(name, device, cg_tolerance=tol, cg_max_iterations=4 * iterations)
    _, _, _, x32_all, _, _, _ = solve_and_compare(f32)
    true32 = np.linalg.norm(b - A @ x32_all[idx]) / b_norm
    print(f"{name}: float64 CG {iterations} iterations, true residual {true_rel:.2e}; float32 {true32:.2e}")
    assert true32 > 10 * tol


def surface_rows(solver: MPSSolver) -> tuple[np.ndarray, np.ndarray]:
    """(unknown, dirichlet) masks: solved rows, and the free-surface rows whose P is known."""
    solved = solver.kinds.numpy() != 2
    surface = solver.free_surface.numpy() != 0
    return solved & ~surface, solved & surface


@pytest.mark.parametrize("name", ["still_water-2d", "dam_break-2d"])
def test_surface_pressure_values_enter_the_right_hand_side(device, name):
    """Known P_j = s_j at free-surface rows (issue 9) move coef w_ij s_j (eq. 8) into b_i of each unknown row.

    Reference: the same sum on the host, with eq. 4's weight over a k-d tree of r*, in float64. The kernel adds
    it to the float32 b of the paper's assembly, so the two agree to float32 rounding of |b| + the added sum
    (a few units of 2^-24, times the ~20 terms summed). Surface rows become P = s (identity, b = s).
    """
    base = assembled(name, device)
    n = base.particle_count
    rng = np.random.default_rng(3)
    values = rng.uniform(-300.0, 800.0, n)  # [Pa]: a gas pressure plus a capillary jump, either sign
    solver = assembled(name, device, surface_values=values)
    unknown, dirichlet = surface_rows(solver)
    assert np.array_equal(solver.free_surface.numpy(), base.free_surface.numpy())
    assert dirichlet.sum() > 10

    c, lattice = solver.constants, solver.lattice
    re = c.radius_laplacian
    coef = 2.0 * solver.params.dim / (lattice.lambda_laplacian * lattice.n0_laplacian)
    x = solver.positions_star.numpy().astype(np.float64)
    tree = cKDTree(x)
    expected = np.zeros(n)
    magnitude = np.zeros(n)  # sum of |terms| at their largest weight re / r: the scale of their rounding
    values32 = values.astype(np.float32).astype(np.float64)
    for i in np.flatnonzero(unknown):
        for j in tree.query_ball_point(x[i], re * (1.0 + 1.0e-5)):  # pairs at r ~ re may round either way
            if dirichlet[j] and j != i:
                r = max(np.linalg.norm(x[j] - x[i]), 1.0e-6 * re)
                expected[i] += coef * max(re / r - 1.0, 0.0) * values32[j]
                magnitude[i] += coef * re / r * abs(values32[j])
    b0, b = base.rhs.numpy().astype(np.float64), solver.rhs.numpy().astype(np.float64)
    added = (b - b0)[unknown]
    # float32: r carries ~4 units of rounding (differences, squares, sqrt), so each weight re/r - 1 errs by
    # ~4u re/r; the sum of ~20 terms and the add to b0 bring a few more: 64 u covers it.
    scale = np.abs(b0[unknown]) + magnitude[unknown]
    error = np.abs(added - expected[unknown])
    assert np.all(error <= 64 * U32 * scale), np.max(error / scale) / U32
    assert np.count_nonzero(expected[unknown]) > 10  # the rows next to the surface did get a known term
    assert np.array_equal(b[dirichlet], values32[dirichlet])
    assert np.array_equal(solver.pcg.x.numpy()[dirichlet], values.astype(np.float32)[dirichlet])


def test_uniform_surface_pressure_shifts_the_solution(device):
    """A uniform gas pressure p_a on the whole free surface adds p_a to P everywhere and moves nothing.

    Exact: every row of eq. 8 sums to zero over all its neighbours (A_ii = coef sum_j w_ij, no compressibility),
    so P + p_a solves the system with P_j = p_a at the surface. Tolerance: both solves stop at the CG tolerance
    (1e-7 relative to |b|; with cond < 100 the forward error is 1e-5 of |P| ~ p_a = 1e4 Pa).
    After one whole step, the gradient of eq. 6 (P_j - P_min) cancels the shift: positions agree to float32
    rounding of the pressures' differences (relative ~1e-6 of the step's displacement, far below l0).
    """
    p_a = 1.0e4
    name = "still_water-2d"
    base = assembled(name, device, cg_tolerance=1.0e-7)
    solver = assembled(name, device, surface_values=np.full(base.particle_count, p_a), cg_tolerance=1.0e-7)
    for s in (base, solver):
        _, _, converged = s._solve_pressure()
        assert converged
    unknown, dirichlet = surface_rows(solver)
    x0 = base.pcg.x.numpy().astype(np.float64)
    x1 = solver.pcg.x.numpy().astype(np.float64)
    assert np.all(x1[dirichlet] == np.float32(p_a))
    # Forward error of each solve <= cond x relative residual, cond < 100 for this tank (asserted by
    # test_pcg_agrees_with_direct_solve): 1e-5 of |x|, where |x| ~ p_a + rho g h with the shift.
    scale = np.abs(x0[unknown]).max() + p_a
    assert np.max(np.abs(x1[unknown] - x0[unknown] - p_a)) <= 1.0e-5 * scale

    dim, spacing, scene_name, options = SCENES[name]
    runs = []
    for shift in (None, p_a):
        # the optional P >= 0 clamp is not shift-invariant: off in both
        params = MPSParams(dim=dim, particle_spacing=spacing, cg_tolerance=1.0e-7, clamp_negative_pressure=False)
        run = MPSSolver(build_scene(scene_name, params, **options), params, device=device)
        if shift is not None:
            run.add_surface_pressure_source(lambda r=run, v=shift: r.surface_pressure.fill_(v))
        for _ in range(3):
            run.step(DT)
        runs.append((run.positions.numpy(), run.pressure.numpy()))
    moved = np.abs(runs[1][0] - runs[0][0]).max()
    assert moved <= 1.0e-3 * spacing, f"a uniform surface pressure moved particles by {moved / spacing:.2g} l0"
    fluid = solver.kinds.numpy() == 0
    assert np.median(runs[1][1][fluid] - runs[0][1][fluid]) == pytest.approx(p_a, rel=1e-4)


def test_interior_clamp_keeps_negative_surface_values(device):
    # MPSParams.clamp_interior_negative_pressure (issue 9): P = max(P, 0) at rows that are not eq. 11's free-surface
    # rows; a surface row keeps its Dirichlet value, negative included. Exact (a max and a copy).
    from warp_mps import kernels as K

    values = np.array([-3.0, -2.0, 1.5, -0.5, 0.0, 4.0], dtype=np.float32)
    surface = np.array([0, 1, 0, 1, 0, 1], dtype=np.uint8)
    pressure = wp.array(values, dtype=float, device=device)
    wp.launch(
        K.clamp_interior_negative_pressure,
        dim=len(values),
        inputs=[pressure, wp.array(surface, dtype=wp.uint8, device=device)],
        device=device,
    )
    expected = np.where(surface == 1, values, np.maximum(values, 0.0))
    assert np.array_equal(pressure.numpy(), expected)
    # the solver launches it when asked, after the solve: the first step of a tank at rest, whose unclamped solve
    # puts tension into the interior (measured: 90 rows down to -1476 Pa), keeps its interior rows >= 0
    for interior_clamp in (False, True):
        p = MPSParams(
            particle_spacing=0.02, clamp_negative_pressure=False, clamp_interior_negative_pressure=interior_clamp
        )
        scene = build_scene("still_water", p, water_depth=0.2, tank_width=0.2, tank_height=0.25)
        s = MPSSolver(scene, p, device=device)
        s.step()
        interior = (s.kinds.numpy() == 0) & (s.free_surface.numpy() == 0)
        lowest = s.pressure.numpy()[interior].min()
        assert (lowest >= 0.0) if interior_clamp else (lowest < -100.0), (interior_clamp, lowest)
