"""Phase change at the liquid's free surface (issue 9): interface particles held at T_sat absorb the heat
conducted into them as latent heat and evaporate once they hold rho_l h_fg V_i.

Model (docs/boiling.md, "Phase change"): a fluid particle on the free surface (eq. 11) borders vapour at
T_sat, so it is held at T_sat (the interface condition of the Stefan problem, Carslaw & Jaeger 1959, 11.2).
The energy equation (eq. 3, kernels.thermal) first moves it to T_i by conduction from its liquid neighbours
(the pair terms (T_j - T_i) w_ij of eq. 8, antisymmetric: what the liquid loses, the interface gains); the
excess rho_l C_p V_i (T_i - T_sat) is then heat that went into the phase change: it is added to the
particle's latent energy E_i and T_i is set back to T_sat. The same rule takes the sensible heat a particle
still holds when it first becomes interface. With E_i >= rho_l h_fg V_i (V_i = l0^d) the particle has
evaporated: it is removed (parked, kind INACTIVE like a free inflow slot, kernels.inflow); what E_i held
beyond rho_l h_fg V_i stays in its slot's E (counted by the energy balance). E_i < 0 (heat flowing out of
the interface, T_i < T_sat) is condensation: it takes vapour mass, the particle stays liquid.
"""

import warp as wp

from .constants import FLUID
from .inflow import INACTIVE, parked_position
from .thermal import THERMAL_FIXED, ThermalConstants, compensated_add
from .weight import weight

wp.set_module_options({"enable_backward": False})


@wp.struct
class PhaseChangeConstants:
    """Constants of the interface rule, SI units, filled once by warp_mps.phase_change."""

    saturation_temperature: float  # T_sat [K]
    heat_capacity: float  # rho_l C_p V_i [J/K] of one particle (V_i = l0^d; per metre of depth in 2D)
    latent_capacity: float  # rho_l h_fg V_i [J]: the latent heat that evaporates one particle
    park_origin: wp.vec3  # where slot 0 parks [m] (kernels.inflow.parked_position)
    park_pitch: float  # [m], more than the search radius
    masked: int  # 1: only rows with interface[i] != 0 are interfaces (bubbles' surfaces, not the open surface)
    release_time: float  # tau [s]: the excess over T_sat goes at the fraction min(1, dt / tau) per step; 0: all at once


@wp.func
def _is_interface(
    c: PhaseChangeConstants,
    j: int,
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    interface: wp.array[wp.uint8],
) -> bool:
    """Particle j is an interface row: fluid on the free surface (eq. 11 flag) and, with c.masked, on a bubble's
    surface (not the open one)."""
    if kinds[j] != FLUID or free_surface[j] == wp.uint8(0):
        return False
    return c.masked == 0 or interface[j] != wp.uint8(0)


@wp.kernel
def absorb_interface_heat(
    c: PhaseChangeConstants,
    free_surface: wp.array[wp.uint8],
    interface: wp.array[wp.uint8],
    time_step: wp.array[float],
    kinds: wp.array[wp.int8],
    temperature: wp.array[float],
    compensation: wp.array[float],
    latent: wp.array[float],
    absorbed: wp.array[float],
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
    evaporated: wp.array[wp.int32],
):
    """Interface rule of the module docstring for fluid particle i on the free surface (eq. 11 flag):
    E_i += rho_l C_p V_i (T_i - T_sat), T_i = T_sat; E_i >= rho_l h_fg V_i: evaporated (parked, kind INACTIVE).
    With c.release_time = tau > 0 only the fraction min(1, dt / tau) of the excess (time_step[0] = dt) goes per step.

    absorbed[i]: the heat [J] particle i took this step (< 0: condensation), 0 off the interface; the host
    turns it into vapour mass (absorbed / h_fg) of the bubble the particle borders. evaporated[i] = 1 where
    particle i left this step. The Kahan carry of eq. 3 (kernels.thermal) is zeroed with the reset.
    """
    i = wp.tid()
    evaporated[i] = 0
    absorbed[i] = 0.0
    if not _is_interface(c, i, kinds, free_surface, interface):
        return
    # release_time > 0 (issue 9, engineer C): the excess leaves at the rate of conduction across the half spacing
    # to the interface, rho C_p V (T_i - T_sat) / tau, instead of all at once
    f = float(1.0)
    if c.release_time > 0.0:
        f = wp.min(1.0, time_step[0] / c.release_time)
    excess = (temperature[i] - c.saturation_temperature) * f
    q = c.heat_capacity * excess
    e = latent[i] + q
    absorbed[i] = q
    if f >= 1.0:
        temperature[i] = c.saturation_temperature
    else:
        temperature[i] = temperature[i] - excess
    compensation[i] = 0.0
    if e >= c.latent_capacity:
        e = e - c.latent_capacity
        kinds[i] = wp.int8(INACTIVE)
        positions[i] = parked_position(i, c.park_origin, c.park_pitch)
        velocities[i] = wp.vec3(0.0)
        evaporated[i] = 1
    latent[i] = e


@wp.kernel
def mirror_ghost_temperature(
    ghosts: wp.array[wp.int32],
    sources: wp.array[wp.int32],
    kinds: wp.array[wp.int8],
    temperature: wp.array[float],
    conditions: wp.array[wp.int8],
):
    """Symmetry planes (a 1D test in a 2D column): ghost wall particle ghosts[k] takes T of the fluid particle
    sources[k] it mirrors (even image: zero normal flux, kernels.thermal.update_mirror_temperature), and
    leaves the Laplacian sums (adiabatic, code 2) once its source has evaporated, as the vapour it mirrors has
    no particle. The fluid near the plane then sees the neighbourhood of an unbounded lattice."""
    k = wp.tid()
    g = ghosts[k]
    s = sources[k]
    temperature[g] = temperature[s]
    if kinds[s] == INACTIVE:
        conditions[g] = wp.int8(2)


@wp.func
def _add_compensated(temperature: wp.array[float], compensation: wp.array[float], i: int, increment: float):
    """T_i += increment in place, with eq. 3's Kahan carry (kernels.thermal.compensated_add)."""
    t, carry = compensated_add(temperature[i], compensation[i], increment)
    compensation[i] = carry
    temperature[i] = t


@wp.kernel
def interface_mirror_heat(
    c: PhaseChangeConstants,
    thermal: ThermalConstants,
    n0: float,
    rate_scale: float,
    free_surface: wp.array[wp.uint8],
    interface: wp.array[wp.uint8],
    time_step: wp.array[float],
    kinds: wp.array[wp.int8],
    conditions: wp.array[wp.int8],
    positions: wp.array[wp.vec3],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    temperature: wp.array[float],
    compensation: wp.array[float],
    mirror_heat: wp.array[float],
    nearest: wp.array[wp.int32],
):
    """The vapour side of eq. 3's truncated sums near the interface (issue 9, session 10; opt-in
    interface_thermal_mirror): a liquid particle i within r_e of an interface particle misses the pairs the
    vapour has no particles for, the weight n0 - sum_j w_ij of its neighbourhood that eq. 3 does not see (fluid and
    fixed-temperature walls are seen; adiabatic ones and the vapour are not). They enter as the mirror 2 T_sat - T_i
    (the heated wall's image, kernels.thermal, applied about the interface at T_sat), so i loses
    q_i = rho C_p V dt alpha 2d / (lambda n0) (n0 - sum_j w_ij) 2 (T_i - T_sat) [J] (eq. 3's radius from `thermal`,
    rate_scale = its alpha 2d / (lambda n0), n0 of eq. 8's radius). T_i is updated in place (the term reads T_i only),
    Kahan-compensated with eq. 3's carry (the decrement is often below T's float32 spacing); mirror_heat[i] = q_i
    and nearest[i] = the nearest interface particle, which takes q_i (interface_mirror_deposit), so the heat
    reaches the interface rule and becomes latent there. Interface particles themselves are the Dirichlet rows:
    left alone."""
    i = wp.tid()
    mirror_heat[i] = 0.0
    nearest[i] = -1
    if kinds[i] != FLUID or _is_interface(c, i, kinds, free_surface, interface):
        return
    xi = positions[i]
    radius = thermal.radius
    seen = float(0.0)
    best = radius
    k_best = int(-1)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        r = wp.length(positions[j] - xi)
        w = weight(r, radius)
        if w <= 0.0:
            continue
        if kinds[j] == FLUID or conditions[j] == THERMAL_FIXED:
            seen += w
        if r < best and _is_interface(c, j, kinds, free_surface, interface):
            best = r
            k_best = j
    if k_best < 0:
        return
    deficit = wp.max(n0 - seen, 0.0)
    q = c.heat_capacity * time_step[0] * rate_scale * deficit * 2.0 * (temperature[i] - c.saturation_temperature)
    _add_compensated(temperature, compensation, i, -q / c.heat_capacity)
    mirror_heat[i] = q
    nearest[i] = k_best


@wp.kernel
def interface_mirror_deposit(
    c: PhaseChangeConstants,
    mirror_heat: wp.array[float],
    nearest: wp.array[wp.int32],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    temperature: wp.array[float],
    compensation: wp.array[float],
):
    """Interface particle k takes the mirror heat of the liquid particles whose nearest interface particle it is
    (interface_mirror_heat), as sensible heat the interface rule (absorb_interface_heat) then turns into latent
    heat: a gather over k's neighbours, so the sum is deterministic and the heat is conserved."""
    k = wp.tid()
    g = float(0.0)
    for m in range(neighbor_counts[k]):
        j = neighbors[m, k]
        if nearest[j] == k:
            g += mirror_heat[j]
    if g != 0.0:
        _add_compensated(temperature, compensation, k, g / c.heat_capacity)
