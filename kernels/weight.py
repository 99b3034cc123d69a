"""Pair formulas of the particle interaction models (paper 2.2-2.3), as @wp.func."""

import warp as wp

wp.set_module_options({"enable_backward": False})

# w(r) -> infinity as r -> 0 (eq. 4); two coincident particles must still give a finite value,
# so the distance is floored at this fraction of r_e (w <= 1e6).
MIN_DISTANCE_RATIO = wp.constant(1.0e-6)


@wp.func
def weight(r: float, re: float):
    """Eq. 4: w(r) = r_e / r - 1 for r < r_e, else 0."""
    if r >= re:
        return 0.0
    return re / wp.max(r, MIN_DISTANCE_RATIO * re) - 1.0


@wp.func
def gradient_pair(phi_i: float, phi_j: float, r_ij: wp.vec3, w: float):
    """One term of eq. 6: (phi_j - phi_i) / |r_ij|^2 * r_ij * w."""
    r2 = wp.dot(r_ij, r_ij)
    if r2 <= 0.0:
        return wp.vec3(0.0)
    return r_ij * ((phi_j - phi_i) * w / r2)


@wp.func
def divergence_pair(u_i: wp.vec3, u_j: wp.vec3, r_ij: wp.vec3, w: float):
    """One term of eq. 7: (u_j - u_i) . r_ij / |r_ij|^2 * w."""
    r2 = wp.dot(r_ij, r_ij)
    if r2 <= 0.0:
        return 0.0
    return wp.dot(u_j - u_i, r_ij) * w / r2
