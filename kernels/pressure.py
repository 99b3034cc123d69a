"""Pressure Poisson equation (eq. 10) assembled with the Laplacian model (eq. 8), and its mat-vec.

Rows are all particles; a row that is not an unknown (dummy, or free surface with P = 0, eq. 11)
is the identity with a zero right-hand side, so the system keeps a fixed shape every step.
For an unknown i, eq. 10 times -1 gives the symmetric positive (semi-)definite row
    A_ii = coef sum_j w_ij (+ compressibility rho / dt^2),  A_ij = -coef w_ij,  b_i = rho/dt^2 (n*_i - n0)/n0,
coef = 2d / (lambda n0), the sum over fluid and wall neighbours (dummies are not solved, paper 2.5);
a free-surface neighbour adds to A_ii only, its P_j = 0 being known.
"""

from typing import Any

import warp as wp

from .constants import DUMMY, MPSConstants
from .weight import weight

wp.set_module_options({"enable_backward": False})


@wp.func
def is_unknown(kind: wp.int8, free_surface: wp.uint8):
    return kind != DUMMY and free_surface == wp.uint8(0)


@wp.kernel
def assemble_pressure_system(
    c: MPSConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    number_density: wp.array[float],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    matrix_columns: wp.array2d[wp.int32],
    matrix_counts: wp.array[wp.int32],
    off_diagonal: wp.array2d[float],
    diagonal: wp.array[float],
    inv_diagonal: wp.array[float],
    rhs: wp.array[float],
):
    """Fill row i of eq. 10 (see the module docstring) and the Jacobi preconditioner 1 / A_ii.

    The off-diagonal entries are stored compactly (only unknown neighbours inside r_e): the mat-vec,
    which runs every CG iteration, reads ~2/3 of the neighbour-list slots in 2D and skips dummies. They are
    slot-major, [slot, row], so the threads of a GPU warp read neighbouring addresses: on an H100 the 2D
    mat-vec of 1M rows took 1.09 ms row-major (11 % of copy bandwidth) and 0.14 ms slot-major (88 %).
    """
    i = wp.tid()
    if not is_unknown(kinds[i], free_surface[i]):
        matrix_counts[i] = 0
        diagonal[i] = 1.0
        inv_diagonal[i] = 1.0
        rhs[i] = 0.0
        return
    inv_dt2 = time_step[1]  # [0] dt, [1] 1/dt^2 (float32 of the host's float64)
    xi = positions[i]
    coef = 2.0 * float(c.dim) / (c.lambda_laplacian * c.n0_laplacian)
    a_ii = float(0.0)
    stored = int(0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] != DUMMY:
            w = weight(wp.length(positions[j] - xi), c.radius_laplacian)
            if w > 0.0:
                a = coef * w
                a_ii += a
                if free_surface[j] == wp.uint8(0):
                    matrix_columns[stored, i] = j  # slot-major [slot, row]: coalesced on a GPU
                    off_diagonal[stored, i] = -a
                    stored += 1
    matrix_counts[i] = stored
    a_ii += c.compressibility * c.density * inv_dt2
    if a_ii <= 0.0:  # no solved neighbour at all: keep the row regular, P = 0
        a_ii = 1.0
        rhs[i] = 0.0
    else:
        n0 = c.n0_number_density
        rhs[i] = c.relaxation * c.density * inv_dt2 * (number_density[i] - n0) / n0
    diagonal[i] = a_ii
    inv_diagonal[i] = 1.0 / a_ii


@wp.kernel
def multiply_pressure_matrix(
    matrix_columns: wp.array2d[wp.int32],
    matrix_counts: wp.array[wp.int32],
    off_diagonal: wp.array2d[float],
    diagonal: wp.array[float],
    x: wp.array(dtype=Any),
    done: wp.array[wp.int32],
    y: wp.array(dtype=Any),
):
    """y = A x over the compact rows, in the precision of x and y (the float32 entries cast to it); a no-op
    once the CG has stopped (done[0] != 0)."""
    if done[0] != 0:
        return
    i = wp.tid()
    xi = x[i]
    s = type(xi)(diagonal[i]) * xi
    for k in range(matrix_counts[i]):
        s += type(xi)(off_diagonal[k, i]) * x[matrix_columns[k, i]]
    y[i] = s


@wp.kernel
def initial_pressure_guess(
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    previous: wp.array[float],
    x: wp.array(dtype=Any),
):
    """Warm start from the last step's pressure; P = 0 where the row is not an unknown."""
    i = wp.tid()
    value = float(0.0)
    if is_unknown(kinds[i], free_surface[i]):
        value = previous[i]
    x[i] = type(x[i])(value)


@wp.kernel
def apply_surface_pressure(
    c: MPSConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    surface_pressure: wp.array[float],
    rhs: wp.array[float],
    x: wp.array(dtype=Any),
):
    """Non-zero Dirichlet values P_j = s_j at the free-surface rows (eq. 11 generalised: a gas pressure or a
    capillary jump sigma kappa at the surface; issue 9), after the paper's assembly and the initial guess.

    A known P_j moves to the right-hand side of every unknown row that sees it: A_ij P_j = -coef w_ij s_j, so
    b_i += coef w_ij s_j (eq. 8's coefficients, as assembled). The Dirichlet row itself is P_j = s_j (identity
    row, b_j = s_j) and its start value is exact, so the CG's residual there is zero from the first iteration.
    """
    i = wp.tid()
    if kinds[i] == DUMMY:
        return
    if free_surface[i] != wp.uint8(0):
        rhs[i] = surface_pressure[i]
        x[i] = type(x[i])(surface_pressure[i])
        return
    xi = positions[i]
    coef = 2.0 * float(c.dim) / (c.lambda_laplacian * c.n0_laplacian)
    known = float(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] != DUMMY and free_surface[j] != wp.uint8(0):
            w = weight(wp.length(positions[j] - xi), c.radius_laplacian)
            if w > 0.0:
                known += coef * w * surface_pressure[j]
    rhs[i] = rhs[i] + known


@wp.kernel
def clamp_negative_pressure(pressure: wp.array[float]):
    """Optional (not the paper's): P = max(P, 0)."""
    i = wp.tid()
    pressure[i] = wp.max(pressure[i], 0.0)


@wp.kernel
def clamp_interior_negative_pressure(pressure: wp.array[float], free_surface: wp.array[wp.uint8]):
    """Optional (issue 9; not the paper's): P = max(P, 0) where i is not a free-surface row (eq. 11), so a surface
    row keeps its Dirichlet value, negative or not."""
    i = wp.tid()
    if free_surface[i] == wp.uint8(0):
        pressure[i] = wp.max(pressure[i], 0.0)
