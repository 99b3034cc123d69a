"""The particle interaction models as stand-alone kernels (eqs. 6-8; eq. 5 is kernels.density), for checks and analysis.

The solver stages inline the same pair formulas (kernels.weight); these evaluate one operator on a
field so tests can compare it with exact derivatives on a lattice.
"""

import warp as wp

from .weight import divergence_pair, gradient_pair, weight

wp.set_module_options({"enable_backward": False})


@wp.kernel
def evaluate_gradient(
    positions: wp.array[wp.vec3],
    phi: wp.array[float],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    re: float,
    dim: int,
    n0: float,
    out: wp.array[wp.vec3],
):
    """Eq. 6: <grad phi>_i = d/n0 sum_j (phi_j - phi_i) / |r_ij|^2 r_ij w(|r_ij|)."""
    i = wp.tid()
    xi = positions[i]
    g = wp.vec3(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        r_ij = positions[j] - xi
        w = weight(wp.length(r_ij), re)
        if w > 0.0:
            g += gradient_pair(phi[i], phi[j], r_ij, w)
    out[i] = g * (float(dim) / n0)


@wp.kernel
def evaluate_divergence(
    positions: wp.array[wp.vec3],
    u: wp.array[wp.vec3],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    re: float,
    dim: int,
    n0: float,
    out: wp.array[float],
):
    """Eq. 7: <div u>_i = d/n0 sum_j (u_j - u_i) . r_ij / |r_ij|^2 w(|r_ij|)."""
    i = wp.tid()
    xi = positions[i]
    s = float(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        r_ij = positions[j] - xi
        w = weight(wp.length(r_ij), re)
        if w > 0.0:
            s += divergence_pair(u[i], u[j], r_ij, w)
    out[i] = s * (float(dim) / n0)


@wp.kernel
def evaluate_laplacian(
    positions: wp.array[wp.vec3],
    phi: wp.array[float],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    re: float,
    dim: int,
    n0: float,
    lam: float,
    out: wp.array[float],
):
    """Eq. 8: <lap phi>_i = 2d / (lambda n0) sum_j (phi_j - phi_i) w(|r_ij|)."""
    i = wp.tid()
    xi = positions[i]
    s = float(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        s += (phi[j] - phi[i]) * weight(wp.length(positions[j] - xi), re)
    out[i] = s * (2.0 * float(dim) / (lam * n0))
