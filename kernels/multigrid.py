"""Aggregation multigrid for the pressure Poisson equation (eq. 10): the kernels of one symmetric V-cycle,
used as the preconditioner M^-1 of the pressure CG (warp_mps.multigrid orchestrates; docs/multigrid.md).

Levels: 0 is the particle matrix of kernels.pressure (compact slot-major rows). Level 1 aggregates the
unknown rows by the cell of a regular grid (side h, e.g. 2 l0) that holds r*_i: piecewise-constant
prolongation P (P_iI = 1 if particle i lies in cell I), Galerkin coarse operator A_1 = P^T A P (Vanek,
Mandel & Brezina 1996; unsmoothed aggregation as in Notay 2010). Entries couple particles closer than r_e,
so A_1 is a fixed dense stencil of half-width s = ceil(r_e / h) cells. Level l + 1 merges 2 x 2 (x 2)
cells of level l; the Galerkin product of a half-width-s stencil has half-width (s + 1) // 2. The coarsest
level (a few dozen cells) is solved exactly by a dense Cholesky factorisation in float64.

Stencil layout: values[k, I] (slot-major like the fine matrix), slot k = ((dz + hz) wy + dy + hy) wx + dx + hx
for the offset (dx, dy, dz) of the neighbour cell, w = 2 h + 1 per axis (hz = 0 in 2D). Cells I are linear,
(cz ny + cy) nx + cx. Empty cells keep an all-zero row and inverse diagonal 0: their values stay 0.

Every kernel of the V-cycle (not the set-up) returns at once when the CG has stopped (status[0] != 0), like
kernels.pcg, so iterations launched past convergence are no-ops. Vectors are generic (float32 or float64,
params.cg_precision); the particle matrix stays float32 and is cast.
"""

from typing import Any

import warp as wp

from .constants import FLUID, WALL
from .pressure import is_unknown

wp.set_module_options({"enable_backward": False})


@wp.func
def cell_coords(index: int, dims: wp.vec3i):
    x = index % dims[0]
    t = index // dims[0]
    return wp.vec3i(x, t % dims[1], t // dims[1])


@wp.func
def cell_index(c: wp.vec3i, dims: wp.vec3i):
    return (c[2] * dims[1] + c[1]) * dims[0] + c[0]


@wp.func
def inside_grid(c: wp.vec3i, dims: wp.vec3i):
    return c[0] >= 0 and c[1] >= 0 and c[2] >= 0 and c[0] < dims[0] and c[1] < dims[1] and c[2] < dims[2]


@wp.func
def within_stencil(d: wp.vec3i, half: wp.vec3i):
    return wp.abs(d[0]) <= half[0] and wp.abs(d[1]) <= half[1] and wp.abs(d[2]) <= half[2]


@wp.func
def stencil_slot(d: wp.vec3i, half: wp.vec3i):
    wx = 2 * half[0] + 1
    wy = 2 * half[1] + 1
    return ((d[2] + half[2]) * wy + d[1] + half[1]) * wx + d[0] + half[0]


@wp.func
def stencil_offset(k: int, half: wp.vec3i):
    wx = 2 * half[0] + 1
    wy = 2 * half[1] + 1
    t = k // wx
    return wp.vec3i(k % wx - half[0], t % wy - half[1], t // wy - half[2])


# -- set-up, once per step after the assembly of eq. 10 ------------------------------------------------------


@wp.kernel
def assign_aggregates(
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    lower: wp.vec3,
    inv_cell: float,
    dims: wp.vec3i,
    aggregate: wp.array[wp.int32],
):
    """aggregate[i] = the level-1 cell holding r*_i for an unknown row of eq. 10, -1 for an identity row.

    Positions outside the grid are clamped to its border cells: clamping is monotone and 1-Lipschitz, so
    two particles closer than r_e stay within the stencil's half-width, and A_1 = P^T A P still holds.
    Only fluid and wall rows are aggregated: a parked slot (inflow, evaporation: kind INACTIVE) is an isolated
    identity row of the assembly and must not add its 1 to the diagonal of the cell it is clamped into."""
    i = wp.tid()
    kind = kinds[i]
    if not is_unknown(kind, free_surface[i]) or (kind != FLUID and kind != WALL):
        aggregate[i] = -1
        return
    q = (positions[i] - lower) * inv_cell
    cx = wp.clamp(int(wp.floor(q[0])), 0, dims[0] - 1)
    cy = wp.clamp(int(wp.floor(q[1])), 0, dims[1] - 1)
    cz = wp.clamp(int(wp.floor(q[2])), 0, dims[2] - 1)
    aggregate[i] = cell_index(wp.vec3i(cx, cy, cz), dims)


@wp.kernel
def assemble_coarse_operator(
    matrix_columns: wp.array2d[wp.int32],
    matrix_counts: wp.array[wp.int32],
    off_diagonal: wp.array2d[float],
    diagonal: wp.array[float],
    aggregate: wp.array[wp.int32],
    dims: wp.vec3i,
    half: wp.vec3i,
    values: wp.array2d(dtype=Any),
):
    """A_1 = P^T A P: (A_1)_IJ = sum over i in I, j in J of A_ij, scattered with atomics (values zeroed first).

    A pair whose cells are farther apart than the stencil (only possible through float32 rounding of a pair
    at r ~ r_e, where w ~ 0) is lumped onto the row's own diagonal: that removes the edge (I, J) of the
    graph Laplacian A_1 symmetrically and keeps the row sums, so A_1 stays symmetric positive definite."""
    i = wp.tid()
    cell = aggregate[i]
    if cell < 0:
        return
    ci = cell_coords(cell, dims)
    own = type(values[0, cell])(diagonal[i])
    for k in range(matrix_counts[i]):
        other = aggregate[matrix_columns[k, i]]
        if other >= 0:
            a = type(own)(off_diagonal[k, i])
            d = cell_coords(other, dims) - ci
            if within_stencil(d, half):
                wp.atomic_add(values, stencil_slot(d, half), cell, a)
            else:
                own += a
    wp.atomic_add(values, stencil_slot(wp.vec3i(0, 0, 0), half), cell, own)


@wp.kernel
def coarsen_operator(
    fine_values: wp.array2d(dtype=Any),
    fine_inv_diagonal: wp.array(dtype=Any),
    fine_dims: wp.vec3i,
    fine_half: wp.vec3i,
    coarse_dims: wp.vec3i,
    coarse_half: wp.vec3i,
    coarse_values: wp.array2d(dtype=Any),
):
    """Galerkin product over 2 x 2 (x 2) cell merges, A_c = P^T A_f P: coarse cell K gathers every entry
    (I, I + d) of its children I into its slot of offset parent(I + d) - K, which lies within the coarse
    half-width (s + 1) // 2 by construction (coarse_values zeroed first; one thread per row: deterministic).
    Empty children (inverse diagonal 0: an all-zero row) are skipped."""
    cell = wp.tid()
    ck = cell_coords(cell, coarse_dims)
    fine_slots = (2 * fine_half[0] + 1) * (2 * fine_half[1] + 1) * (2 * fine_half[2] + 1)
    zero = fine_inv_diagonal[0] * type(fine_inv_diagonal[0])(0.0)
    for child in range(8):
        ci = wp.vec3i(2 * ck[0] + (child & 1), 2 * ck[1] + ((child >> 1) & 1), 2 * ck[2] + ((child >> 2) & 1))
        if inside_grid(ci, fine_dims):
            fine_cell = cell_index(ci, fine_dims)
            if fine_inv_diagonal[fine_cell] != zero:
                for k in range(fine_slots):
                    a = fine_values[k, fine_cell]
                    if a != zero:
                        cj = ci + stencil_offset(k, fine_half)
                        parent = wp.vec3i(cj[0] // 2, cj[1] // 2, cj[2] // 2)
                        e = stencil_slot(parent - ck, coarse_half)
                        coarse_values[e, cell] = coarse_values[e, cell] + a


@wp.kernel
def invert_stencil_diagonal(values: wp.array2d(dtype=Any), center: int, inv_diagonal: wp.array(dtype=Any)):
    """The Jacobi smoother's 1 / A_II; 0 for an empty cell (its row is all zero: its values stay 0)."""
    cell = wp.tid()
    a = values[center, cell]
    zero = type(a)(0.0)
    inv = zero
    if a > zero:
        inv = type(a)(1.0) / a
    inv_diagonal[cell] = inv


@wp.kernel
def fill_dense(
    values: wp.array2d(dtype=Any), dims: wp.vec3i, half: wp.vec3i, slots: int, dense: wp.array2d[wp.float64]
):
    """Row I of the coarsest operator as a dense float64 matrix (zeroed first); an empty cell's row is the
    identity, so the dense matrix is non-singular and the cell's value solves to 0 (its right side is 0)."""
    cell = wp.tid()
    ci = cell_coords(cell, dims)
    for k in range(slots):
        cj = ci + stencil_offset(k, half)
        if inside_grid(cj, dims):
            dense[cell, cell_index(cj, dims)] = wp.float64(values[k, cell])
    if dense[cell, cell] <= wp.float64(0.0):
        dense[cell, cell] = wp.float64(1.0)


@wp.kernel
def factor_dense(dense: wp.array2d[wp.float64], size: int):
    """In-place Cholesky factorisation A = L L^T (lower triangle; Golub & Van Loan alg. 4.2.1), one thread:
    the coarsest level has a few dozen cells. A pivot lost to rounding (A_1 is only as definite as the
    float32 fine matrix) is floored at 1e-12 of its diagonal, which keeps the factor, and M, definite."""
    for j in range(size):
        d = dense[j, j]
        for k in range(j):
            d -= dense[j, k] * dense[j, k]
        floor = wp.float64(1.0e-12) * dense[j, j]
        if d < floor:
            d = floor
        ljj = wp.sqrt(d)
        dense[j, j] = ljj
        for i in range(j + 1, size):
            s = dense[i, j]
            for k in range(j):
                s -= dense[i, k] * dense[j, k]
            dense[i, j] = s / ljj


# -- the V-cycle, every CG iteration -----------------------------------------------------------------------


@wp.kernel
def solve_dense(
    status: wp.array[wp.int32],
    dense: wp.array2d[wp.float64],
    size: int,
    b: wp.array(dtype=Any),
    x: wp.array(dtype=Any),
):
    """x = (L L^T)^-1 b by forward and back substitution in float64, one thread."""
    if status[0] != 0:
        return
    for i in range(size):
        s = wp.float64(b[i])
        for k in range(i):
            s -= dense[i, k] * wp.float64(x[k])
        x[i] = type(x[i])(s / dense[i, i])
    for ii in range(size):
        i = size - 1 - ii
        s = wp.float64(x[i])
        for k in range(i + 1, size):
            s -= dense[k, i] * wp.float64(x[k])
        x[i] = type(x[i])(s / dense[i, i])


@wp.kernel
def smooth_rows_from_zero(
    status: wp.array[wp.int32],
    inv_diagonal: wp.array[float],
    weight: float,
    b: wp.array(dtype=Any),
    x: wp.array(dtype=Any),
):
    """First damped-Jacobi sweep from x = 0 on the particle matrix: x = omega D^-1 b.

    Separate from smooth_cells_from_zero (not one generic kernel): with cg_precision = "float64" the two would
    be two overloads of one kernel (float32 / float64 D^-1), and Warp 1.19's CPU graph capture replayed the
    second launch wrongly (NaN in the V-cycle; each kernel alone replays exactly)."""
    if status[0] != 0:
        return
    i = wp.tid()
    bi = b[i]
    x[i] = type(bi)(weight) * type(bi)(inv_diagonal[i]) * bi


@wp.kernel
def smooth_cells_from_zero(
    status: wp.array[wp.int32],
    inv_diagonal: wp.array(dtype=Any),
    weight: float,
    b: wp.array(dtype=Any),
    x: wp.array(dtype=Any),
):
    """First damped-Jacobi sweep from x = 0 on a cell level: x = omega D^-1 b."""
    if status[0] != 0:
        return
    i = wp.tid()
    bi = b[i]
    x[i] = type(bi)(weight) * inv_diagonal[i] * bi


@wp.func
def row_product(
    matrix_columns: wp.array2d[wp.int32],
    matrix_counts: wp.array[wp.int32],
    off_diagonal: wp.array2d[float],
    diagonal: wp.array[float],
    x: wp.array(dtype=Any),
    i: int,
):
    xi = x[i]
    s = type(xi)(diagonal[i]) * xi
    for k in range(matrix_counts[i]):
        s += type(xi)(off_diagonal[k, i]) * x[matrix_columns[k, i]]
    return s


@wp.kernel
def smooth_rows(
    status: wp.array[wp.int32],
    matrix_columns: wp.array2d[wp.int32],
    matrix_counts: wp.array[wp.int32],
    off_diagonal: wp.array2d[float],
    diagonal: wp.array[float],
    inv_diagonal: wp.array[float],
    weight: float,
    b: wp.array(dtype=Any),
    x_in: wp.array(dtype=Any),
    x_out: wp.array(dtype=Any),
):
    """One damped-Jacobi sweep on the particle matrix: x_out = x_in + omega D^-1 (b - A x_in)."""
    if status[0] != 0:
        return
    i = wp.tid()
    ax = row_product(matrix_columns, matrix_counts, off_diagonal, diagonal, x_in, i)
    bi = b[i]
    x_out[i] = x_in[i] + type(bi)(weight) * type(bi)(inv_diagonal[i]) * (bi - ax)


@wp.kernel
def restrict_row_residual(
    status: wp.array[wp.int32],
    matrix_columns: wp.array2d[wp.int32],
    matrix_counts: wp.array[wp.int32],
    off_diagonal: wp.array2d[float],
    diagonal: wp.array[float],
    aggregate: wp.array[wp.int32],
    b: wp.array(dtype=Any),
    x: wp.array(dtype=Any),
    b_coarse: wp.array(dtype=Any),
):
    """b_1 = P^T (b - A x): each unknown row adds its residual to its cell (atomics; b_coarse zeroed first)."""
    if status[0] != 0:
        return
    i = wp.tid()
    cell = aggregate[i]
    if cell < 0:
        return
    ax = row_product(matrix_columns, matrix_counts, off_diagonal, diagonal, x, i)
    wp.atomic_add(b_coarse, cell, b[i] - ax)


@wp.kernel
def prolong_to_rows(
    status: wp.array[wp.int32],
    aggregate: wp.array[wp.int32],
    over_correction: float,
    x_coarse: wp.array(dtype=Any),
    x: wp.array(dtype=Any),
):
    """x += alpha P x_1 (piecewise constant; alpha > 1 over-corrects the aggregation's too-smooth correction)."""
    if status[0] != 0:
        return
    i = wp.tid()
    cell = aggregate[i]
    if cell >= 0:
        x[i] = x[i] + type(x[i])(over_correction) * x_coarse[cell]


@wp.func
def stencil_product(
    values: wp.array2d(dtype=Any), dims: wp.vec3i, half: wp.vec3i, slots: int, x: wp.array(dtype=Any), cell: int
):
    ci = cell_coords(cell, dims)
    s = x[cell] * type(x[cell])(0.0)
    for k in range(slots):
        cj = ci + stencil_offset(k, half)
        if inside_grid(cj, dims):
            s += type(s)(values[k, cell]) * x[cell_index(cj, dims)]
    return s


@wp.kernel
def smooth_stencil(
    status: wp.array[wp.int32],
    values: wp.array2d(dtype=Any),
    inv_diagonal: wp.array(dtype=Any),
    dims: wp.vec3i,
    half: wp.vec3i,
    slots: int,
    weight: float,
    b: wp.array(dtype=Any),
    x_in: wp.array(dtype=Any),
    x_out: wp.array(dtype=Any),
):
    """One damped-Jacobi sweep on a cell level: x_out = x_in + omega D^-1 (b - A_l x_in)."""
    if status[0] != 0:
        return
    cell = wp.tid()
    inv = inv_diagonal[cell]
    if inv == type(inv)(0.0):  # an empty cell: no row (its value is never prolonged to a particle)
        x_out[cell] = x_in[cell]
        return
    ax = stencil_product(values, dims, half, slots, x_in, cell)
    bi = b[cell]
    x_out[cell] = x_in[cell] + type(bi)(weight) * type(bi)(inv) * (bi - ax)


@wp.kernel
def restrict_stencil_residual(
    status: wp.array[wp.int32],
    values: wp.array2d(dtype=Any),
    inv_diagonal: wp.array(dtype=Any),
    dims: wp.vec3i,
    half: wp.vec3i,
    slots: int,
    b: wp.array(dtype=Any),
    x: wp.array(dtype=Any),
    coarse_dims: wp.vec3i,
    b_coarse: wp.array(dtype=Any),
):
    """b_c = P^T (b - A_l x) over 2 x 2 (x 2) merges: each coarse cell gathers its children's residuals
    (an empty child, inverse diagonal 0, has b = 0 and an all-zero row: skipped)."""
    if status[0] != 0:
        return
    cell = wp.tid()
    ck = cell_coords(cell, coarse_dims)
    s = b_coarse[cell] * type(b_coarse[cell])(0.0)
    for child in range(8):
        ci = wp.vec3i(2 * ck[0] + (child & 1), 2 * ck[1] + ((child >> 1) & 1), 2 * ck[2] + ((child >> 2) & 1))
        if inside_grid(ci, dims):
            fine = cell_index(ci, dims)
            if inv_diagonal[fine] != type(inv_diagonal[fine])(0.0):
                s += b[fine] - stencil_product(values, dims, half, slots, x, fine)
    b_coarse[cell] = s


@wp.kernel
def prolong_to_cells(
    status: wp.array[wp.int32],
    dims: wp.vec3i,
    coarse_dims: wp.vec3i,
    over_correction: float,
    x_coarse: wp.array(dtype=Any),
    x: wp.array(dtype=Any),
):
    """x += alpha P x_c over 2 x 2 (x 2) merges (piecewise constant)."""
    if status[0] != 0:
        return
    cell = wp.tid()
    c = cell_coords(cell, dims)
    parent = cell_index(wp.vec3i(c[0] // 2, c[1] // 2, c[2] // 2), coarse_dims)
    x[cell] = x[cell] + type(x[cell])(over_correction) * x_coarse[parent]
