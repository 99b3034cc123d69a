"""Correction at gas surfaces (issue 9): the pressure gradient (eq. 6) of a free-surface particle that carries a
gas pressure (kernels.pressure.apply_surface_pressure)."""

import warp as wp

from .constants import DUMMY, FLUID, MPSConstants
from .correction import correct_particle, move_by_gradient
from .weight import gradient_pair, weight

wp.set_module_options({"enable_backward": False})


SURFACE_MATRIX_MIN_DETERMINANT = wp.constant(0.1)
"""Smallest det of the normalised moment matrix (1 on a full lattice, ~0.5 on a flat surface row, ~0.25 at a
corner) for which a surface particle's gradient is corrected; below it (a stray with a few neighbours in a line) the
inverse would amplify noise, and eq. 6 is kept."""


@wp.func
def correct_surface_particle(
    c: MPSConstants,
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
    pressure: wp.array[float],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    i: int,
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """Eq. 6 with P_i for a free-surface fluid particle, through the corrective matrix
    M_i = d / n0 sum_j w r_ij r_ij^T / |r_ij|^2 (Randles & Libersky 1996; in MPS, Khayyer & Gotoh 2011):
    <grad P>_i = M_i^-1 d / n0 sum_j w (P_j - P_i) r_ij / |r_ij|^2, exact for a linear P on any neighbourhood.

    Why: a surface particle's neighbours lie on the liquid side only, so eq. 6's sum (M_i = I on the full lattice)
    sees about half of the pressure gradient normal to the surface (M_i's normal eigenvalue ~0.5). Under a liquid
    roof over gas that leaves the roof row held by half of rho g: it sags away from the liquid above, that liquid
    thins below the surface threshold and becomes surface itself, and the roof rains into the bubble (item 5).
    Under an open surface the same half is made up by compressing the rows below, which is why eq. 6 stands there.
    Dummy particles carry no pressure and are left out (as in eq. 6). Where det M_i < SURFACE_MATRIX_MIN_DETERMINANT
    (a stray, a thin filament) eq. 6 is kept."""
    xi = positions_star[i]
    vi = velocities_star[i]
    re = c.radius_gradient
    p_i = pressure[i]
    moment = wp.mat33(0.0)
    grad = wp.vec3(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] != DUMMY:
            r_ij = positions_star[j] - xi
            r2 = wp.dot(r_ij, r_ij)
            w = weight(wp.sqrt(r2), re)
            if w > 0.0 and r2 > 0.0:
                grad += gradient_pair(p_i, pressure[j], r_ij, w)
                moment += wp.outer(r_ij, r_ij) * (w / r2)
    scale = float(c.dim) / c.n0_gradient
    grad = grad * scale
    moment = moment * scale
    if c.dim == 2:
        moment = moment + wp.mat33(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    if wp.determinant(moment) >= SURFACE_MATRIX_MIN_DETERMINANT:
        grad = wp.inverse(moment) * grad
    move_by_gradient(c, xi, vi, grad, time_step, i, positions, velocities)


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
    (MPSParams.surface_gradient_matrix) the surface particles' sum goes through the corrective matrix instead
    (correct_surface_particle).
    """
    i = wp.tid()
    if surface_matrix != 0 and free_surface[i] != wp.uint8(0) and kinds[i] == FLUID:
        correct_surface_particle(
            c, positions_star, velocities_star, pressure, kinds, neighbors, neighbor_counts, time_step, i,
            positions, velocities,
        )  # fmt: skip
        return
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
