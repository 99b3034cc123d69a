"""Explicit stage: viscosity (Laplacian model, eq. 8) and gravity, the momentum equation (eq. 2) without
the pressure term; the first half of the semi-implicit algorithm (paper 2.4, Fig. 4)."""

import warp as wp

from .constants import FLUID, MPSConstants
from .weight import weight

wp.set_module_options({"enable_backward": False})


@wp.kernel
def apply_viscosity_and_gravity(
    c: MPSConstants,
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
):
    """u* = u + dt (nu <lap u> + g), r* = r + dt u* for fluid particles (eq. 2 explicit terms, eq. 8).

    Non-slip walls (paper 2.5): a wall or dummy neighbour j of fluid particle i takes the velocity
    2 u_j - u_i, the fluid velocity mirrored about the wall's (-u_i for a fixed wall).
    """
    i = wp.tid()
    xi = positions[i]
    vi = velocities[i]
    if kinds[i] != FLUID:
        positions_star[i] = xi
        velocities_star[i] = vi
        return
    acc = c.gravity
    if c.viscosity_enabled != 0:
        lap = wp.vec3(0.0)
        for k in range(neighbor_counts[i]):
            j = neighbors[k, i]
            w = weight(wp.length(positions[j] - xi), c.radius_laplacian)
            if w > 0.0:
                vj = velocities[j]
                if kinds[j] != FLUID:
                    vj = 2.0 * vj - vi
                lap += (vj - vi) * w
        coef = 2.0 * float(c.dim) / (c.lambda_laplacian * c.n0_laplacian)
        acc += lap * (c.kinematic_viscosity * coef)
    dt = time_step[0]  # [0] dt, [1] 1/dt^2: on the device, so a captured graph replays with each step's dt
    v_star = vi + acc * dt
    velocities_star[i] = v_star
    positions_star[i] = xi + v_star * dt


@wp.kernel
def apply_viscosity_and_gravity_linear_wall(
    c: MPSConstants,
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    wall_depth: wp.array[float],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
):
    """apply_viscosity_and_gravity with the no-slip wall of Morris, Fox & Zhu (1997): a wall or dummy neighbour j
    at depth d_j below the wall surface takes u_w - (d_j / d_i) (u_i - u_w), the fluid velocity extrapolated
    linearly through u_w at the surface (d_i: the fluid particle's distance to the surface, min_j |r_ij| - d_j).

    The paper's mirror 2 u_w - u_i is that extrapolation only for the wall particle facing i (d_j = d_i); deeper
    layers then see too small a shear, and a channel flow slips at the wall (measured: the first row 36 % fast
    in plane Poiseuille flow at H = 10 l0, docs/mafl.md). d_i is floored at l0 / 4.
    """
    i = wp.tid()
    xi = positions[i]
    vi = velocities[i]
    if kinds[i] != FLUID:
        positions_star[i] = xi
        velocities_star[i] = vi
        return
    acc = c.gravity
    if c.viscosity_enabled != 0:
        di = float(1.0e30)
        for k in range(neighbor_counts[i]):
            j = neighbors[k, i]
            if kinds[j] != FLUID and wall_depth[j] > 0.0:  # walls only (an inflow buffer has depth 0)
                di = wp.min(di, wp.length(positions[j] - xi) - wall_depth[j])
        di = wp.max(di, 0.25 * c.particle_spacing)
        lap = wp.vec3(0.0)
        for k in range(neighbor_counts[i]):
            j = neighbors[k, i]
            w = weight(wp.length(positions[j] - xi), c.radius_laplacian)
            if w > 0.0:
                vj = velocities[j]
                if kinds[j] != FLUID:
                    vj = vj - (vi - vj) * (wall_depth[j] / di)
                lap += (vj - vi) * w
        coef = 2.0 * float(c.dim) / (c.lambda_laplacian * c.n0_laplacian)
        acc += lap * (c.kinematic_viscosity * coef)
    dt = time_step[0]  # on the device, as in apply_viscosity_and_gravity (captured stage graphs)
    v_star = vi + acc * dt
    velocities_star[i] = v_star
    positions_star[i] = xi + v_star * dt
