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

__all__ = ["NucleateBoilingOptions", "boiling_params", "nucleate_boiling"]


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


@dataclass(frozen=True, kw_only=True)
class NucleateBoilingOptions:
    """A 2D pool on a heated wall with one bubble at its centre [m, K, s, degrees]."""

    tank_width: float = 0.006
    """Inner width (5 departure radii of ~1.2 mm, Fritz)."""
    water_depth: float = 0.006
    """Pool depth."""
    bulk_temperature: float = 369.15
    """T_b: the liquid beyond the boundary layer (96 C)."""
    wall_temperature: float = 383.15
    """T_w: the bottom wall, held (110 C)."""
    waiting_time: float = 0.05
    """t_w: pure conduction from the wall before the bubble appears."""
    bubble_radius: float = 3.0e-4
    """R_0 of the bubble placed on the wall."""
    contact_angle: float = 45.0
    """theta, in the liquid: the bubble's centre lies R_0 cos(theta) above the wall."""

    def validate(self, params: MPSParams) -> None:
        l0 = params.particle_spacing
        if params.dim != 2:
            raise ParameterError(f"dim = {params.dim!r}: the nucleate_boiling scene is 2D")
        for name in ("tank_width", "water_depth"):
            _check_range(name, getattr(self, name), 0.0, 1.0, open_lo=True)
            if getattr(self, name) < 10 * l0:
                raise ParameterError(f"{name} = {getattr(self, name)!r}: must be >= 10 particle spacings")
        _check_range("bulk_temperature", self.bulk_temperature, 0.0, 1.0e4, open_lo=True)
        _check_range("wall_temperature", self.wall_temperature, 0.0, 1.0e4, open_lo=True)
        _check_range("waiting_time", self.waiting_time, 0.0, 1.0e3)
        _check_range("contact_angle", self.contact_angle, 0.0, 180.0, open_lo=True)
        _check_range("bubble_radius", self.bubble_radius, 0.0, 1.0, open_lo=True)
        if self.bubble_radius < 2.5 * l0:
            raise ParameterError(
                f"bubble_radius = {self.bubble_radius!r}: must be >= 2.5 particle spacings ({2.5 * l0:g} m), a void"
            )
        if self.bulk_temperature > self.wall_temperature:
            raise ParameterError(
                f"bulk_temperature = {self.bulk_temperature!r}: must be <= wall_temperature = {self.wall_temperature!r}"
            )


def nucleate_boiling(params: MPSParams, options: NucleateBoilingOptions):
    """Pool of depth h on a wall at T_w, boundary layer after t_w of conduction, a bubble of R_0 on the wall at the
    centre; physics gravity, viscosity, temperature, phase_change (bubbles' surfaces only), bubbles.

    scene.info: "boundary_layer" (2 sqrt(alpha t_w) [m]), "bubble_centre", "surface_level", plus the still tank's.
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
        tank_height=o.water_depth + 10 * params.particle_spacing,
    )
    alpha = thermal_diffusivity(params)
    y = tank.positions[:, 1].astype(np.float64)
    from scipy.special import erfc

    layer = 2.0 * math.sqrt(alpha * o.waiting_time) if o.waiting_time > 0 else 0.0
    fluid = tank.kinds == FLUID
    t = np.full(tank.particle_count, o.bulk_temperature, np.float64)
    if layer > 0:
        rise = (o.wall_temperature - o.bulk_temperature) * erfc(np.maximum(y[fluid], 0.0) / layer)
        t[fluid] = o.bulk_temperature + rise
    bottom = ~fluid & (y < 0.0)
    t[bottom] = o.wall_temperature
    conditions = np.where(fluid, THERMAL_CONDITIONS["free"], THERMAL_CONDITIONS["adiabatic"]).astype(np.int8)
    conditions[bottom] = THERMAL_CONDITIONS["fixed"]
    tank = dataclasses.replace(
        tank,
        physics=tank.physics | {"temperature", "phase_change"},
        temperature=t.astype(np.float32),
        thermal_conditions=conditions,
        phase_change=PhaseChange(open_surface=False),
    )
    centre = (0.5 * o.tank_width, o.bubble_radius * math.cos(math.radians(o.contact_angle)))
    level = float(tank.info["water_depth"])
    scene = with_bubbles(tank, params, [(centre, o.bubble_radius)], surface_level=level)
    scene.name = "nucleate_boiling"
    scene.options = o
    scene.info = {**scene.info, "boundary_layer": layer, "bubble_centre": centre}
    return scene
