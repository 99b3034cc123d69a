"""Quiet-pressure options (issue 8): published improvements of the MPS pressure, each opt-in.

Kernels only; warp_mps.pressure_options fills the constants and the solver launches them in place of (or
after) the paper's stages only when an option is on, so the default step never runs any of this.
Notation: r_ij = r_j - r_i, u_ij = u_j - u_i, r = |r_ij|; the matrix rows are those of kernels.pressure
(A = -lap, A P = b).

* Higher-order source, HS (Khayyer & Gotoh 2009, Appl. Ocean Res. 31):
      lap P_i = -rho / (n0 dt) (Dn/Dt)_i,   Dn_i/Dt = sum_j dw_ij/dt = -sum_j r_e / r^3 (r_ij . u_ij)
  (the time derivative of eq. 5 with w = r_e / r - 1; approaching particles give Dn/Dt > 0, a pressure peak).
* Error-compensating source, ECS (Khayyer & Gotoh 2011, J. Comput. Phys. 230):
      b_i = rho / (n0 dt) [ (Dn/Dt)* + |(n^k - n0)/n0| (Dn/Dt)^k + |dt (Dn/Dt)^k / n0| (n^k - n0) / dt ],
  HS at the predicted state (r*, u*) plus their error-compensating terms with dynamic coefficients, n^k and
  (Dn/Dt)^k at the start of the step (r^n, u^n; compute_number_density_and_rate).
* Mixed source (Tanaka & Masunaga 2010, J. Comput. Phys. 229):
      lap P_i = rho / dt <div u*>_i - gamma rho / dt^2 (n*_i - n0) / n0,
  <div u*> by eq. 7's model (r_e and n0 of the gradient), gamma = mixed_source_weight.
* Higher-order Laplacian, HL (Khayyer & Gotoh 2010, Appl. Ocean Res. 32): in 2D,
      <lap phi>_i = C sum_j (phi_j - phi_i) r_e / r^3      (d^2w/dr^2 + (d - 1)/r dw/dr with w = r_e / r - 1),
  the published 1/n0 replaced by C = 2d / sum_lattice r_e / |v|, fixed on the perfect lattice as eq. 9 fixes
  lambda, so that <lap |x|^2> = 2d exactly there (with 1/n0 it is 29 % low at r_e = 2.1 l0, 44 % at 4.0 l0).
* CMPS gradient (Khayyer & Gotoh 2008, Coastal Eng. J. 50):
      <grad P>_i = d/n0 sum_j [(P_i + P_j) - (P^_i + P^_j)] r_ij / r^2 w_ij,
  antisymmetric in (i, j), so pair forces cancel and fluid momentum is conserved; P^ = neighbourhood minimum
  (Koshizuka et al. 1998) where minimum_pressure_gradient is on, else 0.
* Particle shifting (Fickian, Lind et al. 2012, J. Comput. Phys. 231, on the MPS number density):
      dr_i = -D grad(C)_i,  C = n / n0,  grad(n)_i = sum_j grad_i w_ij = sum_j r_e r_ij / r^3,  D = A l0^2,
  capped at |dr| <= shift_max; free-surface particles are not shifted (their grad n is the surface normal).
"""

import warp as wp

from .constants import DUMMY, FLUID, MPSConstants
from .pressure import is_unknown
from .weight import MIN_DISTANCE_RATIO, divergence_pair, gradient_pair, weight

wp.set_module_options({"enable_backward": False})

SOURCE_DENSITY = wp.constant(0)
SOURCE_HS = wp.constant(1)
SOURCE_ECS = wp.constant(2)
SOURCE_MIXED = wp.constant(3)


@wp.struct
class QuietPressureConstants:
    """The options' constants (warp_mps.pressure_options.make_quiet_constants)."""

    source: int  # SOURCE_*: density (eq. 10), hs, ecs, mixed
    mixed_weight: float  # gamma of the mixed source
    higher_order_laplacian: int  # 1: HL weight r_e / r^3 in the Poisson matrix
    hl_coefficient: float  # C of the HL sum [-]
    shifting: float  # D / n0 of the shift [m^2]
    shift_max: float  # largest shift per step [m]


@wp.func
def higher_order_weight(r: float, re: float):
    """Khayyer & Gotoh 2010 (2D): r_e / r^3 for r < r_e, distance floored as in eq. 4's weight [1/m^2]."""
    if r >= re:
        return 0.0
    rr = wp.max(r, MIN_DISTANCE_RATIO * re)
    return re / (rr * rr * rr)


@wp.func
def number_density_rate_pair(r_ij: wp.vec3, u_ij: wp.vec3, re: float):
    """One term of Dn_i/Dt (Khayyer & Gotoh 2009): dw/dr dr/dt = -r_e / r^3 (r_ij . u_ij) [1/s]."""
    r = wp.length(r_ij)
    if r >= re:
        return 0.0
    rr = wp.max(r, MIN_DISTANCE_RATIO * re)
    return -re * wp.dot(r_ij, u_ij) / (rr * rr * rr)


@wp.kernel
def compute_number_density_and_rate(
    c: MPSConstants,
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    number_density: wp.array[float],
    rate: wp.array[float],
):
    """n^k (eq. 5) and (Dn/Dt)^k (Khayyer & Gotoh 2009) at the start of the step, for the ECS terms."""
    i = wp.tid()
    xi = positions[i]
    vi = velocities[i]
    n = float(0.0)
    d = float(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        r_ij = positions[j] - xi
        n += weight(wp.length(r_ij), c.radius_number_density)
        d += number_density_rate_pair(r_ij, velocities[j] - vi, c.radius_number_density)
    number_density[i] = n
    rate[i] = d


@wp.kernel
def assemble_pressure_system_quiet(
    c: MPSConstants,
    q: QuietPressureConstants,
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    number_density: wp.array[float],
    previous_density: wp.array[float],
    previous_rate: wp.array[float],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    matrix_columns: wp.array2d[wp.int32],
    matrix_counts: wp.array[wp.int32],
    off_diagonal: wp.array2d[float],
    diagonal: wp.array[float],
    inv_diagonal: wp.array[float],
    rhs: wp.array[float],
):
    """Row i of the Poisson equation with the chosen Laplacian (eq. 8 or HL) and source (eq. 10, HS, ECS or
    mixed; module docstring); rows that are not unknowns as in kernels.pressure.assemble_pressure_system.
    previous_density and previous_rate (n^k, (Dn/Dt)^k) are read by ECS only."""
    i = wp.tid()
    if not is_unknown(kinds[i], free_surface[i]):
        matrix_counts[i] = 0
        diagonal[i] = 1.0
        inv_diagonal[i] = 1.0
        rhs[i] = 0.0
        return
    xi = positions[i]
    vi = velocities[i]
    coef = 2.0 * float(c.dim) / (c.lambda_laplacian * c.n0_laplacian)
    if q.higher_order_laplacian != 0:
        coef = q.hl_coefficient
    dt = time_step[0]  # [0] dt, [1] 1/dt^2 (device array: the stage graphs replay each step's dt)
    inv_dt2 = 1.0 / (dt * dt)
    a_ii = float(0.0)
    stored = int(0)
    rate = float(0.0)  # Dn/Dt (HS, ECS)
    div = float(0.0)  # sum of eq. 7 terms (mixed)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        r_ij = positions[j] - xi
        r = wp.length(r_ij)
        u_ij = velocities[j] - vi
        # sources: every neighbour counted in n (eq. 5), dummies included
        rate += number_density_rate_pair(r_ij, u_ij, c.radius_number_density)
        wg = weight(r, c.radius_gradient)
        if wg > 0.0:
            div += divergence_pair(vi, velocities[j], r_ij, wg)
        if kinds[j] != DUMMY:
            w = float(0.0)
            if q.higher_order_laplacian != 0:
                w = higher_order_weight(r, c.radius_laplacian)
            else:
                w = weight(r, c.radius_laplacian)
            if w > 0.0:
                a = coef * w
                a_ii += a
                if free_surface[j] == wp.uint8(0):
                    matrix_columns[stored, i] = j  # slot-major, as kernels.pressure
                    off_diagonal[stored, i] = -a
                    stored += 1
    matrix_counts[i] = stored
    a_ii += c.compressibility * c.density * inv_dt2
    n0 = c.n0_number_density
    deviation = (number_density[i] - n0) / n0
    b = float(0.0)
    if q.source == SOURCE_HS:
        b = c.density / (n0 * dt) * rate
    elif q.source == SOURCE_ECS:
        dev_k = (previous_density[i] - n0) / n0
        rate_k = previous_rate[i]
        b = c.density / (n0 * dt) * (rate + wp.abs(dev_k) * rate_k + wp.abs(dt * rate_k / n0) * n0 * dev_k / dt)
    elif q.source == SOURCE_MIXED:
        div = div * (float(c.dim) / c.n0_gradient)
        b = -c.density / dt * div + q.mixed_weight * c.density * inv_dt2 * deviation
    else:
        b = c.relaxation * c.density * inv_dt2 * deviation
    if a_ii <= 0.0:  # no solved neighbour at all: keep the row regular, P = 0
        a_ii = 1.0
        b = 0.0
    rhs[i] = b
    diagonal[i] = a_ii
    inv_diagonal[i] = 1.0 / a_ii


@wp.kernel
def compute_minimum_pressure(
    c: MPSConstants,
    positions: wp.array[wp.vec3],
    pressure: wp.array[float],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    minimum_pressure: wp.array[float],
):
    """P^_i of CMPS: min of P over i and its solved neighbours within r_e of eq. 6 (Koshizuka et al. 1998);
    0 where c.minimum_pressure_gradient is off (CMPS then sums P_i + P_j)."""
    i = wp.tid()
    if c.minimum_pressure_gradient == 0 or kinds[i] == DUMMY:
        minimum_pressure[i] = 0.0
        return
    xi = positions[i]
    p_min = pressure[i]
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] != DUMMY and wp.length(positions[j] - xi) < c.radius_gradient:
            p_min = wp.min(p_min, pressure[j])
    minimum_pressure[i] = p_min


@wp.kernel
def apply_pressure_gradient_cmps(
    c: MPSConstants,
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
    pressure: wp.array[float],
    minimum_pressure: wp.array[float],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """u = u* - dt/rho <grad P>_i with the CMPS gradient (Khayyer & Gotoh 2008, module docstring), r = r* + dt u'."""
    i = wp.tid()
    xi = positions_star[i]
    vi = velocities_star[i]
    if kinds[i] != FLUID:
        positions[i] = xi
        velocities[i] = vi
        return
    s_i = pressure[i] - minimum_pressure[i]
    grad = wp.vec3(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] != DUMMY:
            r_ij = positions_star[j] - xi
            w = weight(wp.length(r_ij), c.radius_gradient)
            if w > 0.0:
                # gradient_pair(a, b) = (b - a) r_ij w / r^2: with a = -s_i, b = s_j it is (s_i + s_j) r_ij w / r^2
                grad += gradient_pair(-s_i, pressure[j] - minimum_pressure[j], r_ij, w)
    grad = grad * (float(c.dim) / c.n0_gradient)
    dt = time_step[0]
    du = grad * (-dt / c.density)
    velocities[i] = vi + du
    positions[i] = xi + du * dt


@wp.kernel
def compute_particle_shift(
    c: MPSConstants,
    q: QuietPressureConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    shift: wp.array[wp.vec3],
):
    """dr_i = -(D/n0) grad(n)_i, |dr_i| <= shift_max (Lind et al. 2012 on eq. 5's n; module docstring)."""
    i = wp.tid()
    dr = wp.vec3(0.0)
    if kinds[i] == FLUID and free_surface[i] == wp.uint8(0):
        xi = positions[i]
        re = c.radius_number_density
        g = wp.vec3(0.0)
        for k in range(neighbor_counts[i]):
            r_ij = positions[neighbors[k, i]] - xi
            r = wp.length(r_ij)
            if r < re:
                rr = wp.max(r, MIN_DISTANCE_RATIO * re)
                g += r_ij * (re / (rr * rr * rr))
        dr = g * (-q.shifting)
        length = wp.length(dr)
        if length > q.shift_max:
            dr = dr * (q.shift_max / length)
    shift[i] = dr


@wp.kernel
def apply_particle_shift(shift: wp.array[wp.vec3], positions: wp.array[wp.vec3]):
    """r_i += dr_i (a separate pass: compute_particle_shift gathers from the unshifted positions)."""
    i = wp.tid()
    positions[i] = positions[i] + shift[i]
