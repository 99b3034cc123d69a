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
    surface_matrix: int,
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """Eq. 6 as kernels.correction.apply_pressure_gradient, except that a free-surface particle keeps its own P_i
    (the paper's eq. 6) where the interior takes the neighbourhood minimum (c.minimum_pressure_gradient).

    Why: a surface particle has neighbours on the liquid side only. With P_i in eq. 6 the missing side counts as
    if it held P_i, i.e. the gas at its pressure pushing on the surface; the minimum would drop that push, and the
    liquid over a bubble's roof, pulled by gravity and repelled by the liquid above, rains into it. At the open
    surface (P_i = 0 <= every P_j, clamped) the two forms are the same sum. With surface_matrix != 0
    (MPSParams.surface_gradient_matrix) the surface particles' sum goes through the corrective matrix
    (kernels.correction.correct_particle).
    """
    i = wp.tid()
    surface = free_surface[i] != wp.uint8(0)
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
        c.minimum_pressure_gradient != 0 and not surface,
        surface_matrix != 0 and surface,
        positions,
        velocities,
    )


@wp.kernel
def rasterise_void_distance(
    points: wp.array2d[wp.float64],
    dim: int,
    cell: wp.float64,
    far: wp.float64,
    reach: int,
    origin: wp.vec3i,
    shape: wp.vec3i,
    distance: wp.array[wp.float64],
):
    """Step 1 of warp_mps.bubbles' model, one particle per thread: the distance [m] from the centre of every cell of
    the (2 reach + 1)^d cells around the particle's own to the particle, kept where < far as the minimum over
    particles (atomic; min is exact, so the result does not depend on the order). Float64 and the host reference's
    operations (warp_mps.bubbles.rasterise_voids), so the void mask is the same. `distance` is the flat C-order grid
    of `shape` (1 in z for 2D) starting at global cell `origin`, filled with far beforehand."""
    i = wp.tid()
    x = points[i, 0]
    y = points[i, 1]
    z = wp.float64(0.0)
    if dim == 3:
        z = points[i, 2]
    bx = int(wp.floor(x / cell))
    by = int(wp.floor(y / cell))
    bz = int(0)
    kz = int(0)
    if dim == 3:
        bz = int(wp.floor(z / cell))
        kz = reach
    half = wp.float64(0.5)
    for a in range(-reach, reach + 1):
        cx = bx + a
        dx = (wp.float64(cx) + half) * cell - x
        for b in range(-reach, reach + 1):
            cy = by + b
            dy = (wp.float64(cy) + half) * cell - y
            for c in range(-kz, kz + 1):
                cz = bz + c
                d2 = dx * dx + dy * dy
                if dim == 3:
                    dz = (wp.float64(cz) + half) * cell - z
                    d2 = d2 + dz * dz
                d = wp.sqrt(d2)
                if d < far:
                    flat = ((cx - origin[0]) * shape[1] + (cy - origin[1])) * shape[2] + (cz - origin[2])
                    wp.atomic_min(distance, flat, d)
