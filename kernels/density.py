"""Number density (eq. 5) and free-surface detection (eq. 11)."""

import warp as wp

from .constants import DUMMY, MPSConstants
from .weight import weight

wp.set_module_options({"enable_backward": False})


@wp.kernel
def compute_number_density(
    positions: wp.array[wp.vec3],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    re: float,
    number_density: wp.array[float],
):
    """Eq. 5: n_i = sum_j w(|r_j - r_i|) over neighbours of every kind (fluid, wall, dummy)."""
    i = wp.tid()
    xi = positions[i]
    n = float(0.0)
    for k in range(neighbor_counts[i]):
        n += weight(wp.length(positions[neighbors[k, i]] - xi), re)
    number_density[i] = n


@wp.kernel
def detect_free_surface(
    c: MPSConstants,
    kinds: wp.array[wp.int8],
    number_density: wp.array[float],
    free_surface: wp.array[wp.uint8],
):
    """Eq. 11: a fluid or wall particle with n* < beta n0 is on the free surface (Dirichlet P = 0)."""
    i = wp.tid()
    flag = wp.uint8(0)
    if kinds[i] != DUMMY and number_density[i] < c.surface_threshold * c.n0_number_density:
        flag = wp.uint8(1)
    free_surface[i] = flag
