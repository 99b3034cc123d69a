"""The nucleate boiling scene (issue 9, item 6; paper section 4.3, Yoon, Koshizuka & Oka 2001; experiment of Han &
Griffith 1965): water at 1 atm over a heated wall, a thermal boundary layer from a waiting period of conduction, then
a vapour bubble on the wall.

First slice (engineer B): the scene builder. The waiting period is taken as exact conduction into a half space at
rest (the liquid does not move while the layer builds; Carslaw & Jaeger 1959, 2.4), T = T_b + (T_w - T_b) erfc(y /
(2 sqrt(alpha t_w))), rather than run; the bubble is cut at the wall with its centre R cos(theta) above it (a circle
meeting the wall at the contact angle theta, measured in the liquid). The contact angle's dynamics and surface tension
are engineer A's.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .params import MPSParams, ParameterError, _check_range

__all__ = [
    "NucleateBoilingOptions",
    "boiling_params",
    "scene_params",
    "nucleate_boiling",
    "initial_temperature",
    "vapour_temperature",
    "waiting_time",
    "vapour_density",
    "fritz_departure_diameter",
    "planar_departure_radius",
    "planar_equivalent_contact_angle",
    "EscapeRemoval",
]


def boiling_params(spacing: float = 1.0e-4, **changes) -> MPSParams:
    """Water at 1 atm, ~100 C (issue 9): rho 958 kg/m^3, nu = 2.82e-4 / 958 m^2/s, k 0.679 W/m/K, C_p 4216 J/kg/K;
    the step capped at 1e-4 s (surface waves sqrt(g h) ~ 0.25 m/s on the 6 mm pool at l0 = 0.1 mm: Courant 0.25)."""
    base = dict(
        particle_spacing=spacing,
        density=958.0,
        kinematic_viscosity=2.82e-4 / 958.0,
        thermal_conductivity=0.679,
        specific_heat=4216.0,
        time_step_max=1.0e-4,
    )
    return MPSParams(**{**base, **changes})


RELEASE_TIME_RATIO = 0.5
"""interface_release_time of the scene = RELEASE_TIME_RATIO l0^2 / alpha: conduction across the half spacing from an
interface particle's centre to the interface (MPSParams.interface_release_time)."""

VISCOSITY_FACTOR = 30.0
"""The scene's liquid viscosity / water's (2.94e-7 m^2/s at 100 C): engineer A's drop breaks up at water's own
(Oh = 0.0012 at R = 1 mm) and holds at Oh >= 0.012 (docs/boiling.md)."""


def scene_params(
    spacing: float = 1.0e-4,
    *,
    viscosity_factor: float = VISCOSITY_FACTOR,
    release_time_ratio: float = RELEASE_TIME_RATIO,
    **changes,
) -> MPSParams:
    """boiling_params with what the nucleate boiling scene runs with (engineer C, docs/boiling.md): surface tension
    0.0589 N/m, contact angle 45 deg, negative gauge pressures kept on the free-surface rows (a bubble's concave
    surface) and clamped to 0 inside the liquid (clamp_interior_negative_pressure: the tension of thin liquid shot
    particles apart and diverged the runs; docs/boiling.md, "The interior clamp as the scene's default"), the
    liquid viscosity raised viscosity_factor times, interface_release_time = release_time_ratio l0^2 / alpha (0: B's
    rule), the vapour of slivers cut off the bubble kept (bubble_keep_fragment_vapour), and the heated wall's
    particles entering eq. 3 as the mirror 2 T_w - T_i (thermal_wall "mirror": with their own T_w the wall conducts
    half the boundary layer's heat at l0 = 0.1 mm, the Dirichlet condition lying ~0.8 l0 below the wall surface;
    docs/boiling.md, "The heated wall's conduction")."""
    base = boiling_params(spacing)
    alpha = base.thermal_conductivity / (base.density * base.specific_heat)
    c = dict(
        surface_tension=0.0589,
        contact_angle=45.0,
        clamp_negative_pressure=False,
        clamp_interior_negative_pressure=True,
        kinematic_viscosity=viscosity_factor * base.kinematic_viscosity,
        interface_release_time=release_time_ratio * spacing**2 / alpha,
        bubble_keep_fragment_vapour=True,
        thermal_wall="mirror",
    )
    return boiling_params(spacing, **{**c, **changes})


@dataclass(frozen=True, kw_only=True)
class NucleateBoilingOptions:
    """A 2D pool on a heated wall with one bubble at its centre [m, K, s, degrees]."""

    tank_width: float = 0.006
    """Inner width (5 departure radii of ~1.2 mm, Fritz)."""
    water_depth: float = 0.006
    """Pool depth."""
    freeboard: float = 0.003
    """Height of the side walls above the pool: the growing bubble lifts the surface (a 1.2 mm bubble by 0.75 mm over
    6 mm) and it sloshes; at 10 l0 (engineer B's) a particle went over the wall at 114 C."""
    bulk_temperature: float = 369.15
    """T_b: the liquid beyond the boundary layer (96 C)."""
    wall_temperature: float = 383.15
    """T_w: the bottom wall, held (110 C)."""
    waiting_time: float | None = None
    """t_w: pure conduction from the wall before the bubble appears; None: the nucleation criterion of Han & Griffith
    1965 (`waiting_time`: the bubble's top reaches the vapour temperature), 0.71 s at 110 C."""
    bubble_radius: float = 3.0e-4
    """R_0 of the bubble placed on the wall."""
    contact_angle: float = 45.0
    """theta, in the liquid: the bubble's centre lies R_0 cos(theta) above the wall."""
    interface_blend: float = 3.0
    """Width / l0 over which the liquid next to the bubble goes from T_sat (the first ring, within l0 of the
    interface) to the conduction profile (`initial_temperature`); 0: the profile up to the interface."""
    balanced_start: bool = True
    """True: the placed bubble's vapour mass makes the breathing law hold p_h + sigma / R_0 at its initial volume
    (BubbleSpec.breathing_excess: the Laplace jump of the cut circle, so the liquid at its surface starts at the
    hydrostatic pressure); False: p_b = p_h at the first step and the void shrinks by sigma / (R_0 K) (20 % at
    R_0 = 0.3 mm, K = 1000 Pa) before it grows (issue 9 first slice; docs/boiling.md, "A robust start")."""
    band_refinement: float = 1.0
    """l0 / h_0 of the thermal band (warp_mps.thermal_band: computing points concentrated in the heated wall's
    boundary layer, h_0 at the wall growing by band_growth per row to l0, coupled to the particles); 1: no band, the
    particles' eq. 3 only."""
    band_height: float | None = None
    """Top of the band's core above the wall [m]; None: 2 boundary layers 2 sqrt(alpha t_w), at least 8 l0."""
    band_growth: float = 1.1
    """Row spacing ratio of the band (docs/mafl.md, section 5: 1.1)."""
    removal_margin: float = 2.0
    """Fluid higher than the side walls' top minus removal_margin l0 is removed (EscapeRemoval: a droplet flung from
    the open surface over the walls would otherwise leave the domain and end the run); 0: no removal."""

    def validate(self, params: MPSParams) -> None:
        l0 = params.particle_spacing
        if params.dim != 2:
            raise ParameterError(f"dim = {params.dim!r}: the nucleate_boiling scene is 2D")
        _check_range("freeboard", self.freeboard, 0.0, 1.0)
        for name in ("tank_width", "water_depth"):
            _check_range(name, getattr(self, name), 0.0, 1.0, open_lo=True)
            if getattr(self, name) < 10 * l0:
                raise ParameterError(f"{name} = {getattr(self, name)!r}: must be >= 10 particle spacings")
        _check_range("bulk_temperature", self.bulk_temperature, 0.0, 1.0e4, open_lo=True)
        _check_range("wall_temperature", self.wall_temperature, 0.0, 1.0e4, open_lo=True)
        if self.waiting_time is not None:
            _check_range("waiting_time", self.waiting_time, 0.0, 1.0e3)
        _check_range("interface_blend", self.interface_blend, 0.0, 100.0)
        _check_range("contact_angle", self.contact_angle, 0.0, 180.0, open_lo=True)
        _check_range("bubble_radius", self.bubble_radius, 0.0, 1.0, open_lo=True)
        if self.bubble_radius < 2.5 * l0:
            raise ParameterError(
                f"bubble_radius = {self.bubble_radius!r}: must be >= 2.5 particle spacings ({2.5 * l0:g} m), a void"
            )
        _check_range("removal_margin", self.removal_margin, 0.0, 0.5 * self.freeboard / l0)
        _check_range("band_refinement", self.band_refinement, 1.0, 16.0)
        _check_range("band_growth", self.band_growth, 1.0, 1.5, open_lo=True)
        if self.band_height is not None:
            _check_range("band_height", self.band_height, 2 * l0, self.water_depth - 4 * l0)
        if self.bulk_temperature > self.wall_temperature:
            raise ParameterError(
                f"bulk_temperature = {self.bulk_temperature!r}: must be <= wall_temperature = {self.wall_temperature!r}"
            )


def vapour_temperature(params: MPSParams, radius: float) -> float:
    """T_v [K]: saturation temperature of the vapour in a bubble of `radius` [m], above T_sat by its capillary
    pressure (Clausius-Clapeyron, dT = T_sat dp / (rho_v h_fg), rho_v = p_0 / (R_v T_sat); dp = (d - 1) sigma / R,
    the scene's own jump: sigma / R in 2D). 110 C wall, R = 0.3 mm, sigma = 0.0589 N/m: T_sat + 0.055 K."""
    t_sat = params.saturation_temperature
    rho_v = vapour_density(params)
    jump = (params.dim - 1) * params.surface_tension / radius
    return t_sat * (1.0 + jump / (rho_v * params.latent_heat))


def waiting_time(params: MPSParams, options: NucleateBoilingOptions) -> float:
    """t_w [s]: the conduction time after which the liquid at the top of the bubble to be placed reaches the
    vapour temperature T_v (the nucleation criterion of Han & Griffith 1965, Part I: a bubble grows once the liquid at
    its top is at T_v; they take the layer linear, delta = sqrt(pi alpha t), and the top at 3/2 r_c).

    Here with the scene's own profile T = T_b + (T_w - T_b) erfc(y / (2 sqrt(alpha t))) and the top of the placed
    bubble, y_top = R_0 (1 + cos theta): erfc(y_top / (2 sqrt(alpha t_w))) = (T_v - T_b) / (T_w - T_b).
    Water, R_0 = 0.3 mm, 45 deg, T_b = 96 C: 1.15 / 0.71 / 0.54 s at T_w = 106 / 110 / 114 C (Han & Griffith's
    linear-layer form with r_c = R_0 gives 1.11 / 0.77 / 0.64 s)."""
    from scipy.special import erfcinv

    from .thermal import thermal_diffusivity

    o = options
    t_v = vapour_temperature(params, o.bubble_radius)
    if o.wall_temperature <= t_v:
        raise ParameterError(
            f"wall_temperature = {o.wall_temperature!r}: must exceed the vapour temperature {t_v:.4f} K for a waiting "
            "time (Han & Griffith's criterion), or give waiting_time"
        )
    if o.bulk_temperature >= t_v:
        return 0.0  # the whole pool is at or above T_v: no waiting
    y_top = o.bubble_radius * (1.0 + math.cos(math.radians(o.contact_angle)))
    eta = float(erfcinv((t_v - o.bulk_temperature) / (o.wall_temperature - o.bulk_temperature)))
    return (y_top / (2.0 * eta)) ** 2 / thermal_diffusivity(params)


def initial_temperature(
    y, distance, params: MPSParams, options: NucleateBoilingOptions, *, waiting: float
) -> np.ndarray:
    """Liquid temperature [K] at height y [m] above the wall and `distance` [m] from the bubble's interface.

    Away from the bubble the conduction solution of the waiting period (a half space at rest whose surface was
    raised to T_w; Carslaw & Jaeger 1959, 2.4), T_c = T_b + (T_w - T_b) erfc(y / (2 sqrt(alpha t_w))). The interface
    is at T_sat (the phase-change rule holds its rows there), so the first ring (distance < l0) starts at T_sat and
    T = T_sat + (T_c - T_sat) s, s a smoothstep from distance l0 to l0 + interface_blend l0: a jump there would be
    taken up as latent heat at the first step (engineer B measured ~2 J/m dumped against the 0.3 mm bubble's
    0.37 J/m of latent heat: condensed shut).
    """
    from scipy.special import erfc

    from .thermal import thermal_diffusivity

    o = options
    y = np.maximum(np.asarray(y, dtype=np.float64), 0.0)
    if waiting > 0.0:
        layer = 2.0 * math.sqrt(thermal_diffusivity(params) * waiting)
        t = o.bulk_temperature + (o.wall_temperature - o.bulk_temperature) * erfc(y / layer)
    else:
        t = np.full(y.shape, o.bulk_temperature)
    l0 = params.particle_spacing
    d = np.asarray(distance, dtype=np.float64)
    if o.interface_blend > 0.0:
        s = np.clip((d - l0) / (o.interface_blend * l0), 0.0, 1.0)
        s = s * s * (3.0 - 2.0 * s)
    else:
        s = (d >= 0.0).astype(np.float64)
    return params.saturation_temperature + (t - params.saturation_temperature) * s


def vapour_density(params: MPSParams) -> float:
    """rho_v [kg/m^3] of the ideal vapour at p_0 and T_sat: p_0 / (R_v T_sat), 0.588 kg/m^3 for steam at 1 atm."""
    return params.ambient_pressure / (params.vapour_gas_constant * params.saturation_temperature)


def fritz_departure_diameter(params: MPSParams, contact_angle: float) -> float:
    """D_d = 0.0208 theta sqrt(sigma / (g (rho_l - rho_v))) [m], theta in degrees (Fritz 1935), rho_v of the ideal
    vapour at p_0 and T_sat. Water at 1 atm, 45 deg: D_d = 2.34 mm, a departure radius of 1.17 mm."""
    rho_v = vapour_density(params)
    return 0.0208 * contact_angle * math.sqrt(params.surface_tension / (params.gravity * (params.density - rho_v)))


def planar_departure_radius(params: MPSParams, contact_angle: float) -> float:
    """R_d [m] of a 2D (planar) bubble at which its buoyancy per unit depth, pi R^2 (rho_l - rho_v) g, equals the
    surface tension's pull at its two contact lines, 2 sigma sin(theta) (theta in degrees, in the liquid): Fritz's
    force balance taken in the plane, where buoyancy grows as R^2 (not R^3) against a contact force that does not
    grow with the base. Water at 1 atm, 45 deg: 1.68 mm (Fritz's 3D radius: 1.17 mm). The Laplace pressure on the
    base is left out (it presses the bubble onto the wall): an estimate of the order, not a correlation."""
    rho_v = vapour_density(params)
    pull = 2.0 * params.surface_tension * math.sin(math.radians(contact_angle))
    return math.sqrt(pull / (math.pi * (params.density - rho_v) * params.gravity))


def planar_equivalent_contact_angle(params: MPSParams, contact_angle: float) -> float:
    """theta_2D [deg] whose planar_departure_radius is Fritz's departure radius at contact_angle: the angle at which a
    2D slice holds its bubble to the radius at which the 3D bubble of the angle leaves (Fritz 1935). Water at 1 atm,
    45 deg: 20.1 deg. Why: in the plane the two contact lines pull 2 sigma sin(theta) whatever the bubble's size,
    so at the 3D angle a 2D bubble is held to 1.68 mm instead of 1.17 mm; the slice's angle is chosen to give the
    3D balance, not the 3D wetting. Raises ParameterError when no angle gives it (Fritz's radius beyond the
    2D balance at 90 deg)."""
    rho_v = vapour_density(params)
    radius = 0.5 * fritz_departure_diameter(params, contact_angle)
    s = math.pi * (params.density - rho_v) * params.gravity * radius**2 / (2.0 * params.surface_tension)
    if not 0.0 < s <= 1.0:
        raise ParameterError(
            f"contact_angle = {contact_angle!r}: Fritz's radius {radius:.4g} m has no planar equivalent "
            f"(sin theta_2D = {s:.4g})"
        )
    return math.degrees(math.asin(s))


def nucleate_boiling(params: MPSParams, options: NucleateBoilingOptions):
    """Pool of depth h on a wall at T_w, boundary layer after t_w of conduction, a bubble of R_0 on the wall at the
    centre; physics gravity, viscosity, temperature, phase_change (bubbles' surfaces only), bubbles. The contact
    angle (params.contact_angle, with surface tension on) acts at the heated bottom wall only (Scene.contact_walls):
    the side walls keep the measured normal.

    scene.info: "boundary_layer" (2 sqrt(alpha t_w) [m]), "waiting_time" [s], "bubble_centre", "surface_level",
    plus the still tank's.
    """
    from .bubbles import with_bubbles
    from .phase_change import PhaseChange
    from .scenes import FLUID, build_scene
    from .thermal import THERMAL_CONDITIONS, thermal_diffusivity

    o = options
    o.validate(params)
    tank = build_scene(
        "still_water",
        params,
        water_depth=o.water_depth,
        tank_width=o.tank_width,
        tank_height=o.water_depth + max(o.freeboard, 10 * params.particle_spacing),
    )
    waiting = waiting_time(params, o) if o.waiting_time is None else o.waiting_time
    alpha = thermal_diffusivity(params)
    layer = 2.0 * math.sqrt(alpha * waiting) if waiting > 0 else 0.0
    centre = (0.5 * o.tank_width, o.bubble_radius * math.cos(math.radians(o.contact_angle)))
    x = tank.positions[:, :2].astype(np.float64)
    fluid = tank.kinds == FLUID
    t = np.full(tank.particle_count, o.bulk_temperature, np.float64)
    distance = np.hypot(x[:, 0] - centre[0], x[:, 1] - centre[1]) - o.bubble_radius
    t[fluid] = initial_temperature(x[fluid, 1], distance[fluid], params, o, waiting=waiting)
    bottom = ~fluid & (x[:, 1] < 0.0)
    t[bottom] = o.wall_temperature
    conditions = np.where(fluid, THERMAL_CONDITIONS["free"], THERMAL_CONDITIONS["adiabatic"]).astype(np.int8)
    conditions[bottom] = THERMAL_CONDITIONS["fixed"]
    # the contact angle at the heated wall only: the wall and dummy particles below the pool, not the side walls
    inner = (x[:, 0] > 0.0) & (x[:, 0] < o.tank_width)
    tank = dataclasses.replace(
        tank,
        physics=tank.physics | {"temperature", "phase_change"},
        temperature=t.astype(np.float32),
        thermal_conditions=conditions,
        phase_change=PhaseChange(open_surface=False),
        contact_walls=bottom & inner,
    )
    level = float(tank.info["water_depth"])
    scene = with_bubbles(tank, params, [(centre, o.bubble_radius)], surface_level=level)
    if o.balanced_start and params.surface_tension > 0.0:
        jump = (params.dim - 1) * params.surface_tension / o.bubble_radius  # the cut circle's Laplace jump
        if jump >= params.bubble_stiffness:
            raise ParameterError(
                f"bubble_stiffness = {params.bubble_stiffness!r}: must exceed the start's Laplace jump {jump:.4g} Pa "
                "(balanced_start)"
            )
        scene.bubbles = [dataclasses.replace(b, breathing_excess=jump) for b in scene.bubbles]
    if o.band_refinement > 1.0:
        scene.thermal_band = _thermal_band(params, o, centre, waiting, layer)
    scene.name = "nucleate_boiling"
    scene.options = o
    removal = (
        o.water_depth + max(o.freeboard, 10 * params.particle_spacing) - o.removal_margin * params.particle_spacing
    )
    scene.info = {
        **scene.info,
        "boundary_layer": layer,
        "waiting_time": waiting,
        "bubble_centre": centre,
        "removal_height": removal if o.removal_margin > 0.0 else None,
    }
    return scene


def _thermal_band(params: MPSParams, options: NucleateBoilingOptions, centre, waiting: float, layer: float):
    """The band over the heated wall (warp_mps.thermal_band) with the scene's initial field at its own points: the
    conduction profile after `waiting` [s] (its layer 2 sqrt(alpha t_w) = `layer` [m] sets the band's default height),
    T_sat in the placed bubble and its first ring (initial_temperature)."""
    from .thermal_band import band_layout, with_band_temperature

    o = options
    l0 = params.particle_spacing
    height = o.band_height if o.band_height is not None else max(2.0 * layer, 8.0 * l0)
    height = min(height, o.water_depth - 4 * l0)
    layout = band_layout(
        params,
        x_range=(0.0, o.tank_width),
        wall_y=0.0,
        wall_temperature=o.wall_temperature,
        refinement=o.band_refinement,
        height=height,
        growth=o.band_growth,
    )
    x = layout.positions[:, :2]
    distance = np.hypot(x[:, 0] - centre[0], x[:, 1] - centre[1]) - o.bubble_radius
    t = initial_temperature(x[:, 1], distance, params, o, waiting=waiting)
    return with_band_temperature(layout, t)


class EscapeRemoval:
    """Removes the fluid that rose above scene.info["removal_height"] (kernels.boiling.remove_escaped_fluid): call
    `apply()` before each solver.step. The side walls end removal_margin l0 above it and the domain's bounds with
    them, so a particle is removed before it can pass over a wall (it moves < l0 per step: Courant <= 0.2).

    count: particles removed so far; heat: their enthalpy rho C_p l0^d sum (T_i - T_sat) [J/m], the sensible heat
    that the phase-change balance (which counts an INACTIVE slot at T_sat) loses with them."""

    def __init__(self, solver):
        import warp as wp

        self.solver = solver
        p = solver.params
        height = solver.scene.info.get("removal_height")
        self.enabled = height is not None and solver.phase_change is not None
        self.removal_y = float(height - solver.origin[1]) if height is not None else 0.0
        self.heat_capacity = p.density * p.specific_heat * p.particle_spacing**p.dim
        self._count = wp.zeros(1, dtype=wp.int32, device=solver.device)
        self._temperature = wp.zeros(1, dtype=float, device=solver.device)
        self.count = 0
        self.heat = 0.0

    def apply(self) -> int:
        """Remove this step's escaped fluid; returns how many."""
        import warp as wp

        from . import kernels as K

        if not self.enabled:
            return 0
        s = self.solver
        c = s.phase_change.constants
        self._count.zero_()
        self._temperature.zero_()
        wp.launch(
            K.remove_escaped_fluid,
            dim=s.particle_count,
            inputs=[self.removal_y, c.park_origin, c.park_pitch],
            outputs=[s.kinds, s.positions, s.velocities, s.thermal.temperature, self._count, self._temperature],
            device=s.device,
        )
        n = int(self._count.numpy()[0])
        if n:
            t_sum = float(self._temperature.numpy()[0])
            self.heat += self.heat_capacity * (t_sum - n * s.params.saturation_temperature)
            self.count += n
        return n
