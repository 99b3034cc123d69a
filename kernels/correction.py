"""Correction stage: the pressure gradient (eq. 6) updates velocity and position (paper 2.4, Fig. 4)."""

import warp as wp

from .constants import DUMMY, FLUID, MPSConstants
from .weight import gradient_pair, weight

wp.set_module_options({"enable_backward": False})


SURFACE_MATRIX_MIN_DETERMINANT = wp.constant(0.1)
"""Smallest det of the normalised moment matrix (1 on a full lattice, ~0.5 on a flat surface row, ~0.25 at a
corner) for which correct_particle's corrective matrix is applied; below it (a stray with a few neighbours in a line)
the inverse would amplify noise, and eq. 6 is kept."""


@wp.func
def correct_particle(
    c: MPSConstants,
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
    pressure: wp.array[float],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    i: int,
    take_minimum: bool,
    matrix: bool,
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """Eq. 6 for particle i: u = u* - dt/rho <grad P>, r = r* + dt u' (fluid; others keep r*, u*), with P_i
    replaced by the smallest P among i and its neighbours when take_minimum.

    With matrix, the sum goes through the corrective matrix M_i = d / n0 sum_j w r_ij r_ij^T / |r_ij|^2 (Randles &
    Libersky 1996; in MPS, Khayyer & Gotoh 2011): <grad P>_i = M_i^-1 (eq. 6's sum), exact for a linear P on any
    neighbourhood (issue 9, MPSParams.surface_gradient_matrix, at free-surface rows). Why: a surface particle's
    neighbours lie on the liquid side only, so eq. 6 (M_i = I on the full lattice) sees half of the normal gradient
    there; under a liquid roof over gas that holds the roof row by half of rho g. Where det M_i <
    SURFACE_MATRIX_MIN_DETERMINANT (a stray, a thin filament) eq. 6 is kept."""
    xi = positions_star[i]
    vi = velocities_star[i]
    if kinds[i] != FLUID:
        positions[i] = xi
        velocities[i] = vi
        return
    count = neighbor_counts[i]
    re = c.radius_gradient
    p_i = pressure[i]
    if take_minimum:
        for k in range(count):
            j = neighbors[k, i]
            if kinds[j] != DUMMY and wp.length(positions_star[j] - xi) < re:
                p_i = wp.min(p_i, pressure[j])
    grad = wp.vec3(0.0)
    moment = wp.mat33(0.0)
    for k in range(count):
        j = neighbors[k, i]
        if kinds[j] != DUMMY:
            r_ij = positions_star[j] - xi
            w = weight(wp.length(r_ij), re)
            if w > 0.0:
                grad += gradient_pair(p_i, pressure[j], r_ij, w)
                r2 = wp.dot(r_ij, r_ij)
                if matrix and r2 > 0.0:
                    moment += wp.outer(r_ij, r_ij) * (w / r2)
    scale = float(c.dim) / c.n0_gradient
    grad = grad * scale
    if matrix:
        moment = moment * scale
        if c.dim == 2:
            moment = moment + wp.mat33(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        if wp.determinant(moment) >= SURFACE_MATRIX_MIN_DETERMINANT:
            grad = wp.inverse(moment) * grad
    dt = time_step[0]  # [0] dt, [1] 1/dt^2
    du = grad * (-dt / c.density)
    velocities[i] = vi + du
    positions[i] = xi + du * dt


@wp.kernel
def apply_pressure_gradient(
    c: MPSConstants,
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
    pressure: wp.array[float],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """u' = -dt/rho <grad P> (eq. 6, r_e = radius_gradient), u = u* + u', r = r* + dt u' for fluid.

    Dummy particles carry no pressure (they are not solved) and are left out of the sum. With
    c.minimum_pressure_gradient, P_i is replaced by the smallest P among i and its neighbours (the
    MPS textbook's stabilised gradient); the paper's eq. 6 uses P_i itself.
    """
    i = wp.tid()
    correct_particle(
        c,
        positions_star,
        velocities_star,
        pressure,
        kinds,
        neighbors,
        neighbor_counts,
        time_step,
        i,
        c.minimum_pressure_gradient != 0,
        False,
        positions,
        velocities,
    )


@wp.kernel
def sum_fluid_weights(
    c: MPSConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    sums: wp.array[float],
):
    """sum_j w_ij over the fluid neighbours within eq. 5's r_e, for fluid i (filter_laplacian's normalisation)."""
    i = wp.tid()
    total = float(0.0)
    if kinds[i] == FLUID:
        xi = positions[i]
        for k in range(neighbor_counts[i]):
            j = neighbors[k, i]
            if kinds[j] == FLUID:
                total += weight(wp.length(positions[j] - xi), c.radius_number_density)
    sums[i] = total


@wp.kernel
def filter_laplacian(
    c: MPSConstants,
    positions: wp.array[wp.vec3],
    values: wp.array[wp.vec3],
    sums: wp.array[float],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    out: wp.array[wp.vec3],
):
    """(L v)_i = sum_j w_ij (1 / S_i + 1 / S_j) / 2 (v_j - v_i) over the fluid neighbours within eq. 5's r_e, for
    fluid i (0 elsewhere; S = sum_fluid_weights): the grid-scale velocity filter's change per unit strength
    (MPSParams.velocity_filter; apply_velocity_filter adds EPS L u at order 1, -EPS L (L u) at order 2). The pair
    coefficient is symmetric, so sum_i (L v)_i = 0 for any v and the fluid's momentum is kept exactly at either order,
    and a surface particle (S < n0) is damped as fully as an interior one (S = n0 there: the pair weight is w / n0).
    The column-alternating mode of still water leaves eq. 5's n unchanged to first order, so no pressure equation
    restores it (tools/projection_gain.py); order 1 damps it by ~EPS a step, a smooth flow of wavenumber k by
    ~EPS (k l0)^2. Fluid neighbours only: the walls add no drag. It writes `out` only, so positions and values can
    be the solver's own arrays (apply_velocity_filter changes them after every pass is done)."""
    i = wp.tid()
    total = wp.vec3(0.0)
    if kinds[i] == FLUID and sums[i] > 0.0:
        xi = positions[i]
        vi = values[i]
        for k in range(neighbor_counts[i]):
            j = neighbors[k, i]
            if kinds[j] == FLUID:
                w = weight(wp.length(positions[j] - xi), c.radius_number_density)
                if w > 0.0:
                    total += (0.5 * w * (1.0 / sums[i] + 1.0 / sums[j])) * (values[j] - vi)
    out[i] = total


@wp.kernel
def apply_velocity_filter(
    strength: float,
    change: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    time_step: wp.array[float],
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """u_i += strength change_i and r_i += dt strength change_i, for fluid i, in place (each i its own: no gather):
    order 1, change = L u, strength = EPS; order 2, change = L (L u), strength = -EPS (a smooth flow of wavenumber k
    then loses ~EPS (k l0)^4 a step instead of ~EPS (k l0)^2)."""
    i = wp.tid()
    if kinds[i] != FLUID:
        return
    du = change[i] * strength
    velocities[i] = velocities[i] + du
    positions[i] = positions[i] + du * time_step[0]
