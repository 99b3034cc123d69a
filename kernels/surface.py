"""Fluid fraction on a regular grid, splatted from the particles, for the free-surface mesh (rendering only)."""

import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.func
def cubic_bspline(q: float) -> float:
    """Cubic B-spline of unit knot spacing (support |q| < 2): sum_j B(q - j) = 1 for every q."""
    a = wp.abs(q)
    if a < 1.0:
        return 2.0 / 3.0 - a * a + 0.5 * a * a * a
    if a < 2.0:
        t = 2.0 - a
        return t * t * t / 6.0
    return 0.0


@wp.kernel
def splat_fluid_fraction(
    grid: wp.uint64,
    positions: wp.array[wp.vec3],
    lower: wp.vec3,
    cell: float,
    spacing: float,
    fraction: wp.array3d[float],
):
    """phi(x) = sum_j B((x - x_j) / l0) per axis (tensor-product B-spline): 1 inside a lattice of spacing l0,
    0 far outside. Each grid node gathers from the particles within 2 l0 per axis (no atomics)."""
    i, j, k = wp.tid()
    x = lower + wp.vec3(float(i), float(j), float(k)) * cell
    inv = 1.0 / spacing
    value = float(0.0)
    query = wp.hash_grid_query(grid, x, 2.0 * wp.sqrt(3.0) * spacing)
    index = int(0)
    while wp.hash_grid_query_next(query, index):
        d = (positions[index] - x) * inv
        if wp.abs(d[0]) < 2.0 and wp.abs(d[1]) < 2.0 and wp.abs(d[2]) < 2.0:
            value += cubic_bspline(d[0]) * cubic_bspline(d[1]) * cubic_bspline(d[2])
    fraction[i, j, k] = value
