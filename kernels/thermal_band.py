"""The thermal band: MPS-MAFL computing points concentrated in the heated wall's boundary layer (issue 9, item 1;
paper section 4.3: "the computing points were locally concentrated in thin temperature boundary layers").

The band's points are fixed in space (the paper's "fully Eulerian description", section 3: relocated to their
previous positions every step), carry T only, and are spaced h_i from h_0 < l0 at the wall up to l0 (each row a line
at its own spacing, warp_mps.thermal_band). Per step (warp_mps.thermal_band.ThermalBand.apply):

1. `sample_particles`: each point takes from the particles within sample_radius the velocity u (Shepard mean over
   fluid and wall particles, the walls at rest: no slip), the particles' temperature (their quadratic fit) and
   whether it is active: in the liquid (the fluid particles' share of the fit weight the walls leave >=
   liquid_fraction; a point in a bubble's void is not), no free-surface particle within sample_radius, and conduction
   not outrun by convection at its spacing (cell Peclet number |u| h_i / alpha <= peclet_max). Where convection
   dominates the Lagrangian particles carry T exactly and the Eulerian band can only add its scheme's errors: without
   the bound the scene's latent heat rose 63 % (near the growing bubble u ~ 0.1 m/s, |u| h / alpha ~ 30, where the
   limiter's upwind steps add u h / 2 = 15 alpha, the likely cause).
2. `prepare_band`: the inactive points and the halo (the top rows, above the band's core) take the particles'
   temperature: the band follows the particles there, at its upper boundary and within sample_radius of an
   interface, where the particles' phase-change rule turns the heat conducted to the interface into vapour.
   Holding the void points at T_sat instead made the band an interface of its own whose heat no rule turned into
   vapour: at 110 C it drew 0.7 J/m out of the liquid in 10 ms (the latent heat fell from 1.19 to 0.71 J/m); with
   only the void points following (the fluid's mean), the liquid next to the bubble was held 1-4 K cooler and the
   latent heat fell to 0.14 J/m. Ghost points (the mirror across the heated wall, odd:
   2 T_w - T; across the adiabatic side walls, even) follow (kernels.thermal.update_mirror_temperature).
3. `advance_band`: eq. 3 with convection, DT/Dt = alpha lap T, at a fixed point: dT/dt = alpha lap T - u . grad T.
   The derivatives are those of the weighted quadratic least-squares fit of T_j - T_i over the points within
   fit_ratio h_i (kernels.thermal.conduct_heat_least_squares: exact for quadratic fields at any point set the fit
   supports). The convection term is MAFL's (section 3) with the local grid along u and a second-order scheme in
   time: T_i(t + dt) = T(x_i - u dt, t) + dt alpha lap T, the upwind foot of the flow-directional line read from the
   fit, T_i - dt u . g + dt^2 / 2 u^T H u (Lax-Wendroff: the dt^2 term is the Taylor term of the convection, not
   an added diffusion; a first-order upwind would add u h / 2, 7-30x alpha at 0.1 m/s). Where that would make a new
   extremum among the point's fit neighbours the step is the first-order upwind one (the foot one spacing upstream),
   kept within their range: a limiter, as MAFL's ULTIMATE on its local grid. Without it a grid-scale wiggle grew 2 %
   a step at a side wall in the scene's flow (to -3000 C by 12 ms in one GPU run).
4. `band_to_particles`: fluid particles in the band's core and away from any interface (only active core points
   within their fit, no halo point, and no free-surface flag of their own) take T from the band (its quadratic fit at
   the particle): the overlapping (Schwarz) coupling of two point sets (Shibata et al. 2012 couple two particle
   resolutions the same way). The change each makes is returned (the coupling heat: warp_mps.boiling_analysis counts
   it with the wall's conduction).
"""

import warp as wp

from .constants import DUMMY, FLUID, WALL
from .mafl import fit_basis, fit_weight, mat10, solve_spd, vec10
from .thermal import THERMAL_FIXED

wp.set_module_options({"enable_backward": False})

BAND_CORE = wp.constant(0)
"""Evolves by eq. 3 with convection (or holds T_sat in a void)."""
BAND_HALO = wp.constant(1)
"""Top rows: the particles' temperature, the band's upper boundary."""
BAND_GHOST = wp.constant(2)
"""Mirror of a core or halo point across the heated wall (odd) or a side wall (even)."""


@wp.struct
class BandConstants:
    """Constants of the band (SI units), filled once by warp_mps.thermal_band."""

    dim: int
    sample_radius: float  # radius [m] of the particle sampling (fit weight)
    full_support: float  # sum of the fit weights over a full particle lattice within sample_radius
    liquid_fraction: float  # a point is in the liquid where the fluid's share of the weight is at least this
    saturation_temperature: float  # T_sat [K]
    diffusivity: float  # alpha [m^2/s]
    fit_ratio: float  # band fit radius / h_i
    core_height: float  # particles below this height (local y) [m] may take the band's T
    wall_spacing: float  # h_0 [m]: the row spacing at the wall
    growth: float  # row spacing ratio r: h(y) ~ min(l0, h_0 + (r - 1) y)
    particle_spacing: float  # l0 [m]
    peclet_max: float  # a point is active only where its cell Peclet number |u| h_i / alpha is at most this


@wp.kernel
def sample_particles(
    c: BandConstants,
    grid: wp.uint64,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    conditions: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    velocities: wp.array[wp.vec3],
    temperature: wp.array[float],
    band_positions: wp.array[wp.vec3],
    spacing: wp.array[float],
    band_velocity: wp.array[wp.vec3],
    band_active: wp.array[wp.int8],
    band_sampled: wp.array[float],
):
    """Step 1 of the module docstring at band point i (particles through the solver's hash grid). The temperature is
    the quadratic least-squares fit of the fluid's and the fixed-temperature walls' T (the heated wall at T_w; the
    adiabatic side walls left out), else their Shepard mean: a Shepard mean alone is off by about T_yy R^2 / 12 in a
    curved profile, 0.4 K at the scene's band top."""
    i = wp.tid()
    x = band_positions[i]
    wf = float(0.0)
    ww = float(0.0)
    wt = float(0.0)
    u = wp.vec3(0.0)
    tf = float(0.0)
    surface = int(0)
    inv = 1.0 / c.particle_spacing
    m = mat10()
    fit = vec10()  # sum_j w_j p_j T_j
    lo = float(1.0e30)
    hi = float(-1.0e30)
    query = wp.hash_grid_query(grid, x, c.sample_radius)
    j = int(0)
    while wp.hash_grid_query_next(query, j):
        kind = kinds[j]
        if kind == FLUID or kind == WALL or kind == DUMMY:
            w = fit_weight(wp.length(positions[j] - x), c.sample_radius)
            if w > 0.0:
                u += velocities[j] * w
                if kind == FLUID:
                    wf += w
                    if free_surface[j] != wp.uint8(0):
                        surface = 1
                else:
                    ww += w
                if kind == FLUID or conditions[j] == THERMAL_FIXED:
                    tf += temperature[j] * w
                    wt += w
                    p = fit_basis((positions[j] - x) * inv, c.dim)
                    m += wp.outer(p, p) * w
                    fit += p * (w * temperature[j])
                    lo = wp.min(lo, temperature[j])
                    hi = wp.max(hi, temperature[j])
    band_velocity[i] = wp.vec3(0.0)
    if wf + ww > 0.0:
        band_velocity[i] = u / (wf + ww)
    room = wp.max(c.full_support - ww, 1.0e-6 * c.full_support)
    active = int(0)
    speed = wp.length(band_velocity[i])
    if wf >= c.liquid_fraction * room and surface == 0 and speed * spacing[i] <= c.peclet_max * c.diffusivity:
        active = 1
    band_active[i] = wp.int8(active)
    band_sampled[i] = c.saturation_temperature
    if wt <= 0.0:
        return
    band_sampled[i] = tf / wt
    coefficients, ok = solve_spd(m, fit, 6)  # the fit's value at the point is its constant term
    if ok == 0:
        return
    # a fit reaching past one-sided data extrapolates: kept within it
    band_sampled[i] = wp.clamp(coefficients[0], lo, hi)


@wp.kernel
def prepare_band(
    c: BandConstants,
    role: wp.array[wp.int8],
    band_active: wp.array[wp.int8],
    band_sampled: wp.array[float],
    temperature: wp.array[float],
):
    """Step 2 of the module docstring (the ghosts follow in kernels.thermal.update_mirror_temperature)."""
    i = wp.tid()
    if role[i] == BAND_HALO or (role[i] == BAND_CORE and band_active[i] == 0):
        temperature[i] = band_sampled[i]


@wp.kernel
def advance_band(
    c: BandConstants,
    band_positions: wp.array[wp.vec3],
    spacing: wp.array[float],
    role: wp.array[wp.int8],
    band_active: wp.array[wp.int8],
    band_velocity: wp.array[wp.vec3],
    temperature: wp.array[float],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    dt: float,
    temperature_out: wp.array[float],
):
    """Step 3 of the module docstring: one explicit step of dT/dt = alpha lap T - u . grad T at an active core point
    (Lax-Wendroff in the convection); every other point keeps its value. In fit coordinates d = (x_j - x_i) / h the
    fitted coefficients are c_x = h T_x, c_xx = h^2 T_xx / 2, c_xy = h^2 T_xy, so the update is the functional
    rhs . c with rhs_x = -dt u_x / h, rhs_xx = (2 dt alpha + dt^2 u_x^2) / h^2, rhs_xy = dt^2 u_x u_y / h^2 (2D)."""
    i = wp.tid()
    ti = temperature[i]
    temperature_out[i] = ti
    if role[i] != BAND_CORE or band_active[i] == 0:
        return
    xi = band_positions[i]
    h = spacing[i]
    inv = 1.0 / h
    radius = c.fit_ratio
    m = mat10()
    fit = vec10()  # sum_j w_j p_j (T_j - T_i): the fit's right-hand side
    lo = ti
    hi = ti
    count = neighbor_counts[i]
    for k in range(count + 1):
        j = i
        if k < count:
            j = neighbors[k, i]
        d = (band_positions[j] - xi) * inv
        w = fit_weight(wp.length(d), radius)
        if w > 0.0:
            p = fit_basis(d, c.dim)
            m += wp.outer(p, p) * w
            fit += p * (w * (temperature[j] - ti))
            lo = wp.min(lo, temperature[j])
            hi = wp.max(hi, temperature[j])
    # c of the fit of T_j - T_i: c_0 ~ 0, c_x = h T_x, c_xx = h^2 T_xx / 2, c_xy = h^2 T_xy, ...
    coefficients, ok = solve_spd(m, fit, 6)
    if ok == 0:
        return  # a singular fit (not expected inside the band's lattice): the point keeps its value this step
    u = band_velocity[i]
    a = dt * inv
    diffuse = 2.0 * dt * c.diffusivity * inv * inv
    rhs = vec10()
    rhs[1] = -a * u[0]
    rhs[2] = -a * u[1]
    rhs[3] = diffuse + a * a * u[0] * u[0]
    rhs[4] = a * a * u[0] * u[1]
    rhs[5] = diffuse + a * a * u[1] * u[1]
    t_new = ti + wp.dot(rhs, coefficients)
    if t_new < lo or t_new > hi:
        # a new extremum: the grid-scale wiggle Lax-Wendroff leaves undamped on these fits (it grew 2 % a step at a
        # side wall in the scene's flow); there the upwind step, kept within the neighbours' range (a limiter in the
        # spirit of MAFL's ULTIMATE, kernels.mafl). The foot one spacing h upstream, T_i - |u| dt (T_i - T(x_i - h
        # u/|u|)) / h, has the Hessian term |u| dt h / 2 along u instead of Lax-Wendroff's u^2 dt^2 / 2.
        speed = wp.length(u)
        up = float(0.0)
        if speed > 0.0:
            up = a / speed  # (|u| dt h / 2) / (u^2 dt^2 / 2) in fit units, times a^2 below
        rhs[3] = diffuse + a * up * u[0] * u[0]
        rhs[4] = a * up * u[0] * u[1]
        rhs[5] = diffuse + a * up * u[1] * u[1]
        t_new = wp.clamp(ti + wp.dot(rhs, coefficients), lo, hi)
    temperature_out[i] = t_new


@wp.func
def band_spacing_at(c: BandConstants, y: float):
    """The band's row spacing [m] about height y: h_0 + (r - 1) y (rows whose spacing grows by r per row), at most
    l0."""
    return wp.min(c.particle_spacing, c.wall_spacing + (c.growth - 1.0) * wp.max(y, 0.0))


@wp.kernel
def band_to_particles(
    c: BandConstants,
    band_grid: wp.uint64,
    band_positions: wp.array[wp.vec3],
    role: wp.array[wp.int8],
    band_active: wp.array[wp.int8],
    band_temperature: wp.array[float],
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    wall_y: float,
    temperature: wp.array[float],
    compensation: wp.array[float],
    coupled: wp.array[float],
):
    """Step 4 of the module docstring at particle i: T_i = the quadratic fit of the band's T at x_i over the band
    points within fit_ratio h(y_i) (no ghosts: the fit's own points lie in the liquid); coupled[i] = the change
    (0 where the particle keeps its own eq. 3 value: outside the core, on a free surface, next to a void, or where
    the fit is singular); the particle's Kahan remainder of eq. 3 is cleared with its value."""
    i = wp.tid()
    coupled[i] = 0.0
    if kinds[i] != FLUID or free_surface[i] != wp.uint8(0):
        return
    xi = positions[i]
    y = xi[1] - wall_y
    if y >= c.core_height:
        return
    h = band_spacing_at(c, y)
    inv = 1.0 / h
    radius = c.fit_ratio * h
    m = mat10()
    fit = vec10()  # sum_j w_j p_j T_j
    lo = float(1.0e30)
    hi = float(-1.0e30)
    query = wp.hash_grid_query(band_grid, xi, radius)
    j = int(0)
    while wp.hash_grid_query_next(query, j):
        if role[j] != BAND_GHOST:
            d = (band_positions[j] - xi) * inv
            w = fit_weight(wp.length(d), c.fit_ratio)
            if w > 0.0:
                if band_active[j] == 0 or role[j] == BAND_HALO:
                    # an interface near: the particles' own conduction and phase-change rule; the halo near: its
                    # values are the particles' own, and taking them back each step let a one-sided fit's error
                    # accumulate (4 K in 15 ms next to a side wall)
                    return
                p = fit_basis(d, c.dim)
                m += wp.outer(p, p) * w
                fit += p * (w * band_temperature[j])
                lo = wp.min(lo, band_temperature[j])
                hi = wp.max(hi, band_temperature[j])
    coefficients, ok = solve_spd(m, fit, 6)  # the fit's value at the particle is its constant term
    if ok == 0:
        return
    t = wp.clamp(coefficients[0], lo, hi)
    coupled[i] = t - temperature[i]
    temperature[i] = t
    compensation[i] = 0.0  # eq. 3's Kahan remainder belonged to the value replaced (kernels.thermal)
