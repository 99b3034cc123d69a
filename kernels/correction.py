"""Correction stage: the pressure gradient (eq. 6) updates velocity and position (paper 2.4, Fig. 4)."""

import warp as wp

from .constants import DUMMY, FLUID, MPSConstants
from .weight import gradient_pair, weight

wp.set_module_options({"enable_backward": False})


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
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """Eq. 6 for particle i: u = u* - dt/rho <grad P>, r = r* + dt u' (fluid; others keep r*, u*), with P_i
    replaced by the smallest P among i and its neighbours when take_minimum."""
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
    for k in range(count):
        j = neighbors[k, i]
        if kinds[j] != DUMMY:
            r_ij = positions_star[j] - xi
            w = weight(wp.length(r_ij), re)
            if w > 0.0:
                grad += gradient_pair(p_i, pressure[j], r_ij, w)
    grad = grad * (float(c.dim) / c.n0_gradient)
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
    """sum_j w_ij over the fluid neighbours within eq. 5's r_e, for fluid i (filter_grid_velocity's normalisation)."""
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
def filter_grid_velocity(
    c: MPSConstants,
    strength: float,
    positions_in: wp.array[wp.vec3],
    velocities_in: wp.array[wp.vec3],
    sums: wp.array[float],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    positions_out: wp.array[wp.vec3],
    velocities_out: wp.array[wp.vec3],
):
    """u_i += strength sum_j w_ij (1 / S_i + 1 / S_j) / 2 (u_j - u_i) over the fluid neighbours within eq. 5's r_e
    (S = sum_fluid_weights), and r_i += dt (that change), for fluid i (MPSParams.velocity_filter). The pair
    coefficient is symmetric, so the fluid's momentum is kept exactly, and a surface particle (S < n0) is damped as
    fully as an interior one (S = n0 there: the pair weight is w / n0). The column-alternating mode of still water
    leaves eq. 5's n unchanged to first order, so no pressure equation restores it (tools/projection_gain.py); this
    damps it by ~strength a step, a smooth flow of wavenumber k by ~strength (k l0)^2. Fluid neighbours only: the
    walls add no drag. positions_in and velocities_in are copies of the step's (a gather, not an update in place)."""
    i = wp.tid()
    if kinds[i] != FLUID or sums[i] <= 0.0:
        return
    xi = positions_in[i]
    ui = velocities_in[i]
    total = wp.vec3(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] == FLUID:
            w = weight(wp.length(positions_in[j] - xi), c.radius_number_density)
            if w > 0.0:
                total += (0.5 * w * (1.0 / sums[i] + 1.0 / sums[j])) * (velocities_in[j] - ui)
    du = total * strength
    velocities_out[i] = ui + du
    positions_out[i] = xi + du * time_step[0]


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
    fluid i (0 elsewhere): filter_grid_velocity's change per unit strength, as a field, so that the order-2 filter
    (MPSParams.velocity_filter_order) can apply it twice. Its pair coefficients are symmetric, so sum_i (L v)_i = 0
    for any v: L L keeps the momentum too."""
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
    positions_in: wp.array[wp.vec3],
    velocities_in: wp.array[wp.vec3],
    change: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    time_step: wp.array[float],
    positions_out: wp.array[wp.vec3],
    velocities_out: wp.array[wp.vec3],
):
    """u_i = u_i + strength change_i, r_i += dt strength change_i, for fluid i (the order-2 filter: change = L L u,
    strength = -EPS; a smooth flow of wavenumber k loses ~EPS (k l0)^4 a step instead of the order 1's EPS (k l0)^2)."""
    i = wp.tid()
    if kinds[i] != FLUID:
        return
    du = change[i] * strength
    velocities_out[i] = velocities_in[i] + du
    positions_out[i] = positions_in[i] + du * time_step[0]
