"""Collision stage (optional, DESIGN step 3): short-range inelastic correction of approaching pairs.

Not in the paper; the MPS textbook code's model (Koshizuka, Shibata & Murotani). Two particles closer
than the collision distance that approach each other exchange the normal relative momentum as equal
masses with restitution e; a wall or dummy partner is immovable. Each thread writes only its own
particle from the other's velocity before the stage (gather), so the result is order-independent.
"""

import warp as wp

from .constants import FLUID

wp.set_module_options({"enable_backward": False})


@wp.kernel
def apply_collisions(
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    collision_distance: float,
    restitution: float,
    time_step: wp.array[float],
    positions_out: wp.array[wp.vec3],
    velocities_out: wp.array[wp.vec3],
):
    """For fluid i and each partner j within collision_distance moving towards it (u_ij . e_ij > 0),
    u_i -= f (u_ij . e_ij) e_ij with f = (1 + e) / 2 (fluid partner) or (1 + e) (wall); r_i += dt du_i."""
    i = wp.tid()
    xi = positions_star[i]
    vi = velocities_star[i]
    if kinds[i] != FLUID:
        positions_out[i] = xi
        velocities_out[i] = vi
        return
    dv = wp.vec3(0.0)
    d2_max = collision_distance * collision_distance
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        r_ij = positions_star[j] - xi
        d2 = wp.dot(r_ij, r_ij)
        if d2 < d2_max and d2 > 0.0:
            e_ij = r_ij / wp.sqrt(d2)
            approach = wp.dot(vi - velocities_star[j], e_ij)
            if approach > 0.0:
                share = 0.5 * (1.0 + restitution)
                if kinds[j] != FLUID:
                    share = 1.0 + restitution
                dv -= e_ij * (share * approach)
    velocities_out[i] = vi + dv
    positions_out[i] = xi + dv * time_step[0]  # [0] dt
