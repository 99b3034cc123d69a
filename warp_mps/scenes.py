"""Scenes: initial particles (fluid, wall, dummy), the domain, and the physics each declares.

Walls are lattice layers outside the fluid region (paper 2.5): the layer touching the fluid is `wall`
(in the pressure solve), the outer ones `dummy` (counted in n only). There are ceil(max r_e / l0)
layers, so a fluid particle at the wall has a full neighbourhood. Fluid particles sit at the cell
centres (k + 1/2) l0 of the region, so the wall surface lies half a spacing beyond the last fluid
row, midway to the wall layer.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .params import MPSParams, ParameterError, _check_range

__all__ = ["Scene", "DamBreakOptions", "StillWaterOptions", "SCENES", "build_scene", "scene_option_names"]

FLUID, WALL, DUMMY = 0, 1, 2


@dataclass
class Scene:
    """Initial state and metadata of one run; positions are 3-vectors (z = 0 in 2D) [m]."""

    name: str
    dim: int
    positions: np.ndarray
    velocities: np.ndarray
    kinds: np.ndarray
    domain_lower: np.ndarray
    """Fluid leaving the box [domain_lower, domain_upper] stops the run [m]."""
    domain_upper: np.ndarray
    physics: frozenset[str]
    """What the scene needs: 'gravity', 'viscosity', 'moving_walls', 'temperature' (eq. 3, warp_mps.thermal),
    'inflow' (warp_mps.inflow), 'phase_change' (warp_mps.phase_change), 'bubbles' (warp_mps.bubbles)."""
    options: Any
    info: dict
    moving_indices: np.ndarray | None = None
    """Particles whose motion is prescribed (kind wall or dummy), e.g. a wavemaker; None: all walls fixed."""
    wall_motion: Any = None
    """The prescription (warp_mps.wavemaker.WavemakerMotion) for moving_indices."""
    # issue 7: energy equation and MPS-MAFL
    temperature: np.ndarray | None = None
    """(N,) initial temperature [K], required when physics holds 'temperature' (warp_mps.thermal)."""
    thermal_conditions: np.ndarray | None = None
    """(N,) int8 per particle: 0 fluid, 1 wall at fixed temperature, 2 adiabatic wall; None: walls fixed."""
    relocation: str | None = None
    """MPS-MAFL relocation policy after each Lagrangian step (warp_mps.mafl.RELOCATION_POLICIES): None (pure
    MPS, no MAFL stage), "lagrangian" (zero relocation), "eulerian" (back to the previous positions) or
    "ale" (back by params.relocation_fraction of the Lagrangian displacement)."""
    wall_depth: np.ndarray | None = None
    """(N,) depth of each wall and dummy particle below the wall surface [m] (0 for fluid), for
    params.no_slip_wall = "linear"; None: not known (that model is refused)."""
    inflow: Any = None
    """Inlet and outlet (warp_mps.inflow.InflowOutflow) of a scene whose physics holds 'inflow'; None: closed."""
    # issue 9 (engineer B): phase change and vapour bubbles
    phase_change: Any = None
    """Options of the phase-change stage (warp_mps.phase_change.PhaseChange) for physics 'phase_change'; None:
    the defaults."""
    bubbles: Any = None
    """Initial vapour bubbles (warp_mps.bubbles.BubbleSpec list) for physics 'bubbles'; None: none at the start."""
    # issue 9 (engineer C): where the contact angle acts
    contact_walls: np.ndarray | None = None
    """(N,) bool: the wall and dummy particles at which params.contact_angle is imposed (surface tension on); None:
    every wall (e.g. nucleate_boiling: the heated bottom only)."""
    thermal_band: Any = None
    """Computing points concentrated in the heated wall's boundary layer (warp_mps.thermal_band.ThermalBandLayout;
    needs 'temperature'); None: the particles' eq. 3 only."""

    @property
    def particle_count(self) -> int:
        return len(self.kinds)

    @property
    def fluid_count(self) -> int:
        return int((self.kinds == FLUID).sum())


def _check_extents(options, l0: float, dim: int) -> None:
    """Every extent of a scene's options [m] in (0, 100] and at least two particle spacings (depth: 3D only)."""
    for f in dataclasses.fields(options):
        value = getattr(options, f.name)
        _check_range(f.name, value, 0.0, 100.0, open_lo=True)
        if (f.name != "depth" or dim == 3) and value < 2 * l0:
            raise ParameterError(f"{f.name} = {value!r}: must be >= 2 particle spacings ({2 * l0:g} m)")


def _check_fits(options, inner: str, outer: str, hint: str = "") -> None:
    a, b = getattr(options, inner), getattr(options, outer)
    if a > b:
        raise ParameterError(f"{inner} = {a!r}: must be <= {outer} = {b!r}{hint}")


@dataclass(frozen=True, kw_only=True)
class DamBreakOptions:
    """Collapse of a water column (paper 4.1; Koshizuka & Oka 1996; Martin & Moyce 1952) [m]."""

    column_width: float = 0.146
    """a: column width, against the left wall."""
    column_height: float = 0.292
    """Column height (2a: Martin & Moyce's n^2 = 2)."""
    tank_width: float = 0.584
    """Inner tank width (4a)."""
    tank_height: float = 0.876
    """Height of the side walls (6a: the splash on the far wall rises above 5a)."""
    depth: float = 0.146
    """3D only: inner tank depth (z), filled by the column."""

    def validate(self, l0: float, dim: int) -> None:
        _check_extents(self, l0, dim)
        _check_fits(self, "column_width", "tank_width", " (tank too small)")
        _check_fits(self, "column_height", "tank_height")


@dataclass(frozen=True, kw_only=True)
class StillWaterOptions:
    """A tank of water at rest: hydrostatic pressure rho g (h - y) [m]."""

    water_depth: float = 0.2
    """h: depth of water."""
    tank_width: float = 0.2
    """Inner tank width."""
    tank_height: float = 0.25
    """Height of the side walls."""
    depth: float = 0.1
    """3D only: inner tank depth (z)."""

    def validate(self, l0: float, dim: int) -> None:
        _check_extents(self, l0, dim)
        _check_fits(self, "water_depth", "tank_height")


def _cell_centres(extent: np.ndarray, l0: float) -> np.ndarray:
    """Lattice points (k + 1/2) l0 filling [0, extent) per axis; extent has one entry per dimension."""
    counts = [max(1, int(round(e / l0))) for e in extent]
    axes = [(np.arange(c) + 0.5) * l0 for c in counts]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(extent))


def _tank_walls(inner: np.ndarray, l0: float, layers: int) -> tuple[np.ndarray, np.ndarray]:
    """Wall and dummy particles of an open-top box [0, inner] (all axes but y closed on both sides).

    Returns (positions (M, d), kinds (M,)). The layer index of a point outside the box is the
    Chebyshev distance in lattice cells, so corners belong to the nearer layer: layer 0 = wall.
    """
    dim = len(inner)
    counts = [int(round(e / l0)) for e in inner]
    ranges = []
    for axis, c in enumerate(counts):
        lo = -layers
        hi = c + layers if axis != 1 else c  # y: no lid, the walls stop at the tank height
        ranges.append(np.arange(lo, hi))
    idx = np.stack(np.meshgrid(*ranges, indexing="ij"), axis=-1).reshape(-1, dim)
    below = np.maximum(-idx, 0)  # cells before the box along each axis (index -1 -> 1)
    above = np.maximum(idx - (np.array(counts) - 1), 0)
    layer = np.maximum(below, above).max(axis=1)
    keep = layer > 0
    idx, layer = idx[keep], layer[keep]
    positions = (idx + 0.5) * l0
    kinds = np.where(layer == 1, WALL, DUMMY).astype(np.int8)
    return positions, kinds


def _assemble(
    name: str,
    params: MPSParams,
    fluid: np.ndarray,
    tank_inner: np.ndarray,
    options: Any,
    info: dict,
) -> Scene:
    dim = params.dim
    l0 = params.particle_spacing
    layers = int(math.ceil(max(params.radius_number_density, params.radius_gradient, params.radius_laplacian)))
    walls, wall_kinds = _tank_walls(tank_inner, l0, layers)
    pos_d = np.concatenate([fluid, walls])
    kinds = np.concatenate([np.full(len(fluid), FLUID, np.int8), wall_kinds])
    positions = np.zeros((len(pos_d), 3), np.float64)
    positions[:, :dim] = pos_d
    margin = (layers + 1) * l0
    lower = np.zeros(3)
    upper = np.zeros(3)
    lower[:dim] = -margin
    upper[:dim] = tank_inner + margin
    upper[1] = tank_inner[1] + 10.0 * tank_inner.max()  # open top: splashes may rise, but not forever
    if dim == 2:
        lower[2], upper[2] = -l0, l0
    return Scene(
        name=name,
        dim=dim,
        positions=positions.astype(np.float32),
        velocities=np.zeros((len(kinds), 3), np.float32),
        kinds=kinds,
        domain_lower=lower,
        domain_upper=upper,
        physics=frozenset({"gravity", "viscosity"}),
        options=options,
        info={"wall_layers": layers, **info},
    )


def dam_break(params: MPSParams, options: DamBreakOptions) -> Scene:
    """Water column a x 2a at the left wall of a tank 4a wide, dry bed (Koshizuka & Oka 1996)."""
    l0 = params.particle_spacing
    options.validate(l0, params.dim)
    if params.dim == 2:
        column = np.array([options.column_width, options.column_height])
        tank = np.array([options.tank_width, options.tank_height])
    else:
        column = np.array([options.column_width, options.column_height, options.depth])
        tank = np.array([options.tank_width, options.tank_height, options.depth])
    fluid = _cell_centres(column, l0)
    return _assemble(
        "dam_break",
        params,
        fluid,
        _snap(tank, l0),
        options,
        {"column_width": float(_snap(column, l0)[0]), "column_height": float(_snap(column, l0)[1])},
    )


def still_water(params: MPSParams, options: StillWaterOptions) -> Scene:
    """Water of depth h filling a tank, at rest."""
    l0 = params.particle_spacing
    options.validate(l0, params.dim)
    if params.dim == 2:
        water = np.array([options.tank_width, options.water_depth])
        tank = np.array([options.tank_width, options.tank_height])
    else:
        water = np.array([options.tank_width, options.water_depth, options.depth])
        tank = np.array([options.tank_width, options.tank_height, options.depth])
    fluid = _cell_centres(water, l0)
    return _assemble(
        "still_water", params, fluid, _snap(tank, l0), options, {"water_depth": float(_snap(water, l0)[1])}
    )


def _snap(extent: np.ndarray, l0: float) -> np.ndarray:
    """Extent rounded to whole lattice cells, as the particles fill it."""
    return np.maximum(np.round(np.asarray(extent) / l0), 1) * l0


@dataclass(frozen=True, kw_only=True)
class WaveBreakingOptions:
    """Wave tank (paper 4.2, Fig. 10): wavemaker at x = 0, flat bed, then a uniform slope [m, s]."""

    water_depth: float = 0.15
    """h: still-water depth over the flat bed."""
    slope: float = 0.2
    """tan(beta) of the beach (about 1/20 to 1/3)."""
    flat_length: float = 1.2
    """Length of the flat bed between the wavemaker and the toe of the slope."""
    freeboard: float = 0.12
    """Height of the wavemaker and of the beach crest above the still water."""
    wave_height: float = 0.04
    """H: requested wave height."""
    wave_period: float = 1.0
    """T: wave period."""
    wavemaker: str = "stokes2"
    """piston, flap (hinged at the bed) or stokes2 (wall follows 2nd-order Stokes kinematics; the paper's)."""
    ramp_periods: float = 2.0
    """The wavemaker motion is ramped up over this many periods."""

    def validate(self, l0: float, dim: int) -> None:
        from .wavemaker import WAVEMAKER_TYPES

        if dim != 2:
            raise ParameterError(f"dim = {dim!r}: the wave_breaking scene is 2D")
        if self.wavemaker not in WAVEMAKER_TYPES:
            raise ParameterError(f"wavemaker = {self.wavemaker!r}: allowed values are {', '.join(WAVEMAKER_TYPES)}")
        _check_range("slope", self.slope, 1.0 / 50.0, 1.0)
        _check_range("ramp_periods", self.ramp_periods, 0.0, 100.0)
        _check_range("wave_period", self.wave_period, 0.05, 100.0)
        for name in ("water_depth", "flat_length", "freeboard", "wave_height"):
            value = getattr(self, name)
            _check_range(name, value, 0.0, 100.0, open_lo=True)
            if name != "wave_height" and value < 2 * l0:
                raise ParameterError(f"{name} = {value!r}: must be >= 2 particle spacings ({2 * l0:g} m)")
        if self.wave_height > 0.78 * self.water_depth:
            raise ParameterError(
                f"wave_height = {self.wave_height!r}: must be <= 0.78 water_depth = {0.78 * self.water_depth:g} "
                "(waves higher than that break at once in constant depth)"
            )
        if self.freeboard < self.wave_height:
            raise ParameterError(f"freeboard = {self.freeboard!r}: must be >= wave_height = {self.wave_height!r}")


def _bed_signed_distance(x: np.ndarray, y: np.ndarray, toe: float, slope: float) -> np.ndarray:
    """Distance to the bed polyline (flat y = 0 up to x = toe, then y = (x - toe) slope), > 0 above it."""
    norm = math.hypot(1.0, slope)
    d_flat = np.where(x <= toe, np.abs(y), np.hypot(x - toe, y))
    t = np.maximum(((x - toe) + slope * y) / norm, 0.0)  # along the slope from the toe
    d_slope = np.hypot(x - (toe + t / norm), y - slope * t / norm)
    above = y > np.where(x < toe, 0.0, (x - toe) * slope)
    return np.where(above, 1.0, -1.0) * np.minimum(d_flat, d_slope)


def wave_breaking(params: MPSParams, options: WaveBreakingOptions) -> Scene:
    """Still water over a flat bed and a slope, waves made by a moving wall at x = 0 (paper 4.2)."""
    from .wavemaker import make_motion

    l0 = params.particle_spacing
    options.validate(l0, params.dim)
    o = options
    h = _snap(np.array([o.water_depth]), l0)[0]
    motion = make_motion(
        o.wavemaker, o.wave_height, o.wave_period, h, ramp_periods=o.ramp_periods, gravity=params.gravity
    )
    layers = int(math.ceil(max(params.radius_number_density, params.radius_gradient, params.radius_laplacian)))
    top = h + o.freeboard
    toe = o.flat_length
    crest = toe + top / o.slope
    # largest excursion of the wall (stokes2: the crest amplitude at the surface), plus room behind it
    excursion = max(abs(motion.displacement(y, t)[0]) for y in (0.0, h) for t in np.linspace(0, 3 * o.wave_period, 61))
    x_min = -(layers + math.ceil(excursion / l0) + 2) * l0
    # fixed bed: lattice cells below the bed surface, wall for the first cell depth, dummy to `layers`
    ix = np.arange(math.floor(x_min / l0), math.ceil((crest + layers * l0) / l0))
    # an end wall at the top of the beach, `freeboard` high: swash that runs over the crest (measured at h/l0 = 34,
    # H = 6 cm: a particle left the domain there at t = 5.6 s) falls back instead of leaving the tank
    iy = np.arange(-layers - 1, math.ceil((top + o.freeboard) / l0))
    gx, gy = np.meshgrid((ix + 0.5) * l0, (iy + 0.5) * l0, indexing="ij")
    gx, gy = gx.ravel(), gy.ravel()
    d = np.minimum(_bed_signed_distance(gx, gy, toe, o.slope), crest - gx)
    # The solved wall band is 1.5 l0 deep: on the flat bed that is the one row at -l0/2, but on the slope the
    # lattice steps, and a 1 l0 band leaves columns whose wall particle sits ~l0 below the surface: fluid
    # there is pushed by nothing (dummies carry no pressure) and, measured, leaks through the beach.
    wall = (d <= 0.0) & (d > -1.5 * l0)
    dummy = (d <= -1.5 * l0) & (d > -layers * l0)
    fluid = (d > 0.0) & (gy < h) & (gx > 0.0)
    # the wavemaker plate: `layers` columns behind x = 0, from the bed to the top, moving as one profile
    px, py = np.meshgrid(-(np.arange(layers) + 0.5) * l0, (np.arange(math.ceil(top / l0)) + 0.5) * l0, indexing="ij")
    plate = np.stack([px.ravel(), py.ravel()], axis=1)
    plate_kinds = np.where(np.isclose(plate[:, 0], -0.5 * l0), WALL, DUMMY).astype(np.int8)
    bed = np.stack([gx[wall | dummy], gy[wall | dummy]], axis=1)
    bed_kinds = np.where(wall[wall | dummy], WALL, DUMMY).astype(np.int8)
    fluid_xy = np.stack([gx[fluid], gy[fluid]], axis=1)
    pos2 = np.concatenate([fluid_xy, bed, plate])
    kinds = np.concatenate([np.full(len(fluid_xy), FLUID, np.int8), bed_kinds, plate_kinds])
    positions = np.zeros((len(pos2), 3), np.float32)
    positions[:, :2] = pos2
    moving = np.arange(len(fluid_xy) + len(bed), len(pos2), dtype=np.int32)
    margin = (layers + 2) * l0
    lower = np.array([x_min - margin, -margin, -l0])
    upper = np.array([crest + margin, top + 10.0 * top, l0])
    return Scene(
        name="wave_breaking",
        dim=2,
        positions=positions,
        velocities=np.zeros_like(positions),
        kinds=kinds,
        domain_lower=lower,
        domain_upper=upper,
        physics=frozenset({"gravity", "viscosity", "moving_walls"}),
        options=options,
        info={
            "wall_layers": layers,
            "water_depth": float(h),
            "toe": float(toe),
            "shoreline": float(toe + h / o.slope),
            "crest": float(crest),
            "wavelength": motion.wavelength,
            "stroke": motion.stroke,
        },
        moving_indices=moving,
        wall_motion=motion,
    )


from .boiling import NucleateBoilingOptions, nucleate_boiling  # noqa: E402  (issue 9; imports scenes lazily)
from .inflow import ChannelOptions, channel  # noqa: E402  (issue 7: inflow/outflow; imports scenes lazily)

SCENES = {
    "dam_break": (dam_break, DamBreakOptions),
    "still_water": (still_water, StillWaterOptions),
    "wave_breaking": (wave_breaking, WaveBreakingOptions),
    "channel": (channel, ChannelOptions),
    "nucleate_boiling": (nucleate_boiling, NucleateBoilingOptions),
}


def scene_option_names(name: str) -> list[str]:
    return [f.name for f in dataclasses.fields(SCENES[name][1])]


def build_scene(name: str, params: MPSParams, **options: Any) -> Scene:
    """Build scene `name` with the given options; unknown names or options raise ParameterError."""
    if name not in SCENES:
        raise ParameterError(f"scene = {name!r}: allowed values are {', '.join(sorted(SCENES))}")
    builder, option_type = SCENES[name]
    unknown = set(options) - set(scene_option_names(name))
    if unknown:
        raise ParameterError(
            f"unknown option(s) {', '.join(sorted(unknown))} for scene {name}: "
            f"allowed are {', '.join(scene_option_names(name))}"
        )
    return builder(params, option_type(**options))
