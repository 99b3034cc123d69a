"""Energy equation (eq. 3) with the Laplacian model (eq. 8): explicit heat conduction between particles.

Paper eq. 3: DT/Dt = k / (rho C_p) lap T + S / (rho C_p). The Lagrangian derivative is the particle's own
rate (the particles carry T), so one explicit step is T_i += dt (alpha <lap T>_i + S / (rho C_p)), with
alpha = k / (rho C_p) and <lap T>_i the Laplacian model of eq. 8 (r_e = radius_laplacian, n0 and lambda
of the same radius, eq. 9).
"""

import warp as wp

from .constants import FLUID
from .mafl import fit_basis, fit_weight, mat10, solve_spd, vec10
from .weight import weight

wp.set_module_options({"enable_backward": False})

THERMAL_FREE = wp.constant(0)
"""Evolves by eq. 3 (fluid particles)."""
THERMAL_FIXED = wp.constant(1)
"""Wall or dummy particle at a fixed temperature: a Dirichlet value in the neighbours' sums."""
THERMAL_ADIABATIC = wp.constant(2)
"""Wall or dummy particle that exchanges no heat: left out of the neighbours' sums (zero flux, eq. 8 pairs)."""


@wp.struct
class ThermalConstants:
    """Constants of eq. 3 and its Laplacian (eq. 8), SI units, filled once by warp_mps.thermal."""

    radius: float  # r_e [m] of eq. 8
    laplacian_scale: float  # 2 d / (lambda n0) of eq. 8 [1/m^2]
    diffusivity: float  # alpha = k / (rho C_p) [m^2/s]
    dim: int  # d
    wall_model: int  # 0: a fixed wall enters with its T_w; 1: with the mirror 2 T_w - T_i
    source_rate: float  # S / (rho C_p) [K/s]


@wp.func
def compensated_add(value: float, carry: float, increment: float):
    """(value + increment, the new carry) by Kahan summation: the low-order part float32 loses in the sum is kept in
    the carry and taken off the next increment (eq. 3's increments are often below T's float32 spacing)."""
    y = increment - carry
    t = value + y
    return t, (t - value) - y


@wp.kernel
def conduct_heat(
    c: ThermalConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    conditions: wp.array[wp.int8],
    temperature: wp.array[float],
    compensation: wp.array[float],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    dt: float,
    temperature_out: wp.array[float],
    compensation_out: wp.array[float],
):
    """Eq. 3 explicit: T_i <- T_i + dt (alpha <lap T>_i + S / (rho C_p)), <lap T> of eq. 8, for fluid i.

    Walls (paper 2.5 for the layers): a THERMAL_FIXED neighbour enters with its stored temperature T_w (the
    Dirichlet value; c.wall_model 1: with 2 T_w - T_i, as the paper's no-slip wall mirrors velocity), a
    THERMAL_ADIABATIC one is left out (no pair term, so no flux through it). Pair terms
    (T_j - T_i) w_ij are antisymmetric, so fluid-fluid exchange conserves sum_i T_i exactly (up to round-off).
    Gather into temperature_out: every thread reads the old field only.

    The increment dt alpha <lap T> is often far below the float32 spacing of T (1e-6 K against 3e-5 K at
    300 K): a plain T + dT would round it off and stall the approach to a steady state. The sum is
    compensated (Kahan): `compensation` carries the low-order part lost by the previous update.
    """
    i = wp.tid()
    ti = temperature[i]
    if kinds[i] != FLUID:
        temperature_out[i] = ti
        compensation_out[i] = 0.0
        return
    xi = positions[i]
    s = float(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if conditions[j] != THERMAL_ADIABATIC:
            w = weight(wp.length(positions[j] - xi), c.radius)
            if w > 0.0:
                tj = temperature[j]
                if c.wall_model == 1 and conditions[j] == THERMAL_FIXED:
                    tj = 2.0 * tj - ti  # the paper's no-slip mirror (2.5) applied to T
                s += (tj - ti) * w
    t_new, carry = compensated_add(ti, compensation[i], dt * (c.diffusivity * c.laplacian_scale * s + c.source_rate))
    compensation_out[i] = carry
    temperature_out[i] = t_new


@wp.kernel
def conduct_heat_least_squares(
    c: ThermalConstants,
    positions: wp.array[wp.vec3],
    spacing: wp.array[float],
    kinds: wp.array[wp.int8],
    conditions: wp.array[wp.int8],
    temperature: wp.array[float],
    compensation: wp.array[float],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    fit_ratio: float,
    dt: float,
    temperature_out: wp.array[float],
    compensation_out: wp.array[float],
):
    """Eq. 3 explicit with a least-squares Laplacian, for points of varying spacing (local refinement).

    Eq. 8's normalisation (n0, lambda of one lattice) and its symmetric-neighbourhood cancellations do not hold
    where the spacing varies: sum_j w_ij r_ij != 0 leaves a spurious O(h'/h) grad T term. Here lap T_i is
    2 (c_xx + c_yy [+ c_zz]) of the weighted quadratic fit of T_j - T_i over the neighbours within
    fit_ratio h_i (h_i = spacing[i], weight (1 - (r/R)^2)^3, kernels.mafl), exact for quadratic fields on any
    point set the fit supports. Walls as in conduct_heat (fixed: stored T; adiabatic: left out). Where the fit
    is singular the point gets the source only that step (not expected inside a point cloud).
    """
    i = wp.tid()
    ti = temperature[i]
    if kinds[i] != FLUID:
        temperature_out[i] = ti
        compensation_out[i] = 0.0
        return
    xi = positions[i]
    h = spacing[i]
    inv = 1.0 / h
    radius = fit_ratio * h
    m = mat10()
    for k in range(neighbor_counts[i] + 1):
        j = i
        if k < neighbor_counts[i]:
            j = neighbors[k, i]
        if conditions[j] != THERMAL_ADIABATIC:
            d = (positions[j] - xi) * inv
            w = fit_weight(wp.length(d), radius * inv)
            if w > 0.0:
                p = fit_basis(d, c.dim)
                m += wp.outer(p, p) * w
    rhs = vec10()
    size = 6
    if c.dim == 2:
        rhs[3] = 2.0
        rhs[5] = 2.0
    else:
        size = 10
        rhs[4] = 2.0
        rhs[5] = 2.0
        rhs[6] = 2.0
    z, ok = solve_spd(m, rhs, size)
    lap = float(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if conditions[j] != THERMAL_ADIABATIC:
            d = (positions[j] - xi) * inv
            w = fit_weight(wp.length(d), radius * inv)
            if w > 0.0:
                lap += wp.dot(fit_basis(d, c.dim), z) * w * (temperature[j] - ti)
    lap = lap * inv * inv
    increment = dt * (c.diffusivity * lap + c.source_rate)
    if ok == 0:
        increment = dt * c.source_rate
    t_new, carry = compensated_add(ti, compensation[i], increment)
    compensation_out[i] = carry
    temperature_out[i] = t_new


@wp.kernel
def update_mirror_temperature(
    ghosts: wp.array[wp.int32],
    sources: wp.array[wp.int32],
    odd: wp.array[wp.int8],
    wall_temperature: wp.array[float],
    temperature: wp.array[float],
):
    """Ghost (mirror) wall particles: T_g = T_s (even: adiabatic, zero normal gradient at the mirror plane) or
    T_g = 2 T_w - T_s (odd: Dirichlet T_w on the mirror plane, the image method), s the mirrored fluid point."""
    k = wp.tid()
    t = temperature[sources[k]]
    if odd[k] != 0:
        t = 2.0 * wall_temperature[k] - t
    temperature[ghosts[k]] = t
