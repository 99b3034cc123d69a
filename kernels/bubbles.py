"""Correction at gas surfaces (issue 9): the pressure gradient (eq. 6) of a free-surface particle that carries a
gas pressure (kernels.pressure.apply_surface_pressure)."""

import warp as wp

from .constants import DUMMY, FLUID, MPSConstants
from .weight import gradient_pair, weight

wp.set_module_options({"enable_backward": False})


@wp.kernel
def apply_pressure_gradient_gas(
    c: MPSConstants,
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
    pressure: wp.array[float],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """Eq. 6 as kernels.correction.apply_pressure_gradient, except that a free-surface particle keeps its own P_i
    (the paper's eq. 6) where the interior takes the neighbourhood minimum (c.minimum_pressure_gradient).

    Why: a surface particle has neighbours on the liquid side only. With P_i in eq. 6 the missing side counts as
    if it held P_i, i.e. the gas at its pressure pushing on the surface; the minimum would drop that push, and the
    liquid over a bubble's roof, pulled by gravity and repelled by the liquid above, rains into it. At the open
    surface (P_i = 0 <= every P_j, clamped) the two forms are the same sum.
    """
    i = wp.tid()
    xi = positions_star[i]
    vi = velocities_star[i]
    if kinds[i] != FLUID:
        positions[i] = xi
        velocities[i] = vi
        return
    count = neighbor_counts[i]
    re = c.radius_gradient
    p_i = pressure[i]
    if c.minimum_pressure_gradient != 0 and free_surface[i] == wp.uint8(0):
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
    dt = time_step[0]
    du = grad * (-dt / c.density)
    velocities[i] = vi + du
    positions[i] = xi + du * dt
