"""Correction at gas surfaces (issue 9): the pressure gradient (eq. 6) of a free-surface particle that carries a
gas pressure (kernels.pressure.apply_surface_pressure)."""

import warp as wp

from .constants import MPSConstants
from .correction import correct_particle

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
        c.minimum_pressure_gradient != 0 and free_surface[i] == wp.uint8(0),
        positions,
        velocities,
    )
