"""Surface tension by an inter-particle potential (Kondo, Koshizuka & Takimoto 2007, Trans. JSCES 2007.20070021;
issue 9): a pairwise central force between particles within r_e, added to u* in the explicit stage (eq. 2).

The potential of Kondo et al.,

    P(r) = (1/3) C (r - 3/2 r_0 + 1/2 r_e) (r - r_e)^2     (r < r_e; 0 beyond; r_0 = l0 in their model),

is the binding energy of a pair: largest at r = r_0, zero (with zero slope) at r_e. Its force on i along
e_ij = (r_j - r_i) / |r_j - r_i| is

    F_ij = -dP/dr e_ij = C (r - r_0) (r_e - r) e_ij,

attractive for r_0 < r < r_e, repulsive below r_0. A particle deep in a perfect lattice feels no net force (the pairs
cancel by symmetry); at a surface the missing neighbours leave a net inward pull, the surface tension. C follows from
sigma by the surface energy of a cut lattice (warp_mps.potential_tension.potential_coefficient); the fluid-wall
pairs take C_lw = C (1 + cos theta) / 2 (Young-Dupre: work of adhesion sigma (1 + cos theta) against cohesion
2 sigma). F_ij = -F_ji: momentum and angular momentum of the fluid are conserved pair by pair. r_0 = 2.2 l0 at
r_e = 4 l0 by default (MPSParams.potential_zero: the lattice has no unstable mode there; docs/boiling.md).
"""

import warp as wp

from .constants import DUMMY, FLUID, WALL

wp.set_module_options({"enable_backward": False})


@wp.func
def potential_force(r: float, zero: float, radius: float):
    """(r - r_0)(r_e - r) [m^2] for r < r_e, else 0: F_ij / C of Kondo et al. 2007 (attractive > 0)."""
    if r >= radius:
        return 0.0
    return (r - zero) * (radius - r)


@wp.kernel
def apply_potential_tension(
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    contact_walls: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    zero: float,
    radius: float,
    fluid_coefficient: float,
    wall_coefficient: float,
    other_wall_coefficient: float,
    time_step: wp.array[float],
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
):
    """u* += dt a_i, r* += dt^2 a_i, a_i = sum_j c_ij (r - r_0)(r_e - r) e_ij at r^n (Kondo et al. 2007; after
    kernels.explicit, so r* = r^n + dt u* still holds). c_ij [1/(m s^2)]: C / (rho l0^d) for a fluid neighbour,
    C_lw / (rho l0^d) for a wall or dummy neighbour where contact_walls = 1 (the set contact angle), the 90 deg value
    C / 2 at the other walls. zero: r_0 [m] of the force's zero, l0 in Kondo et al.'s model.
    Each thread writes only its own particle and reads r^n: no race."""
    i = wp.tid()
    if kinds[i] != FLUID:
        return
    xi = positions[i]
    acc = wp.vec3(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        kj = kinds[j]
        d = positions[j] - xi
        r = wp.length(d)
        if r <= 0.0 or r >= radius:
            continue
        c = float(0.0)
        if kj == FLUID:
            c = fluid_coefficient
        elif kj == WALL or kj == DUMMY:
            c = other_wall_coefficient
            if contact_walls[j] != wp.uint8(0):
                c = wall_coefficient
        acc += d * (c * potential_force(r, zero, radius) / r)
    dt = time_step[0]
    velocities_star[i] = velocities_star[i] + acc * dt
    positions_star[i] = positions_star[i] + acc * (dt * dt)
