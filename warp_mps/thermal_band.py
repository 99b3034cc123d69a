"""The thermal band (issue 9, item 1): MPS-MAFL computing points concentrated in the heated wall's thermal boundary
layer, on which the energy equation (eq. 3) is solved finer than the particles' spacing l0, coupled to the particles
by overlap (kernels.thermal_band has the model and its sources).

Why: the paper computed the nucleate boiling cycle with MPS-MAFL because it lets "the computing points [be] locally
concentrated in thin temperature boundary layers" (section 4.3). The particles carry the flow at l0; the band's
points are fixed (the fully Eulerian description of MPS-MAFL, section 3), at spacing h_0 = l0 / refinement on the
wall growing by `growth` per row to l0, and carry T with MAFL's convection (the particles' corrected velocity). The
particles in the band's core take T from it. The band follows the particles instead (its points take their T) within
2.1 l0 of an interface, where the phase-change rule needs the particles' own conduction; where the flow outruns
conduction across the band's spacing (cell Peclet number above PECLET_MAX), where the Lagrangian particles carry T
exactly; and within side_margin l0 of a side wall.

Layout (`band_layout`): rows at heights y_k above the wall (y_0 = h_0 / 2, y_{k+1} = y_k + (h_k + h_{k+1}) / 2),
each a line of points at its own spacing (round(W / h_k) across the width W: an isotropically refined set, which the
least-squares Laplacian needs: docs/mafl.md, section 5); the core up to `height`, then `halo_rows` rows at the last
spacing that take the particles' temperature; ghosts mirror the points within the fit radius across the heated wall
(odd, 2 T_w - T: Dirichlet T_w on the wall surface, as the scene's thermal_wall "mirror") and across the side walls
(even: adiabatic, as the scene's side walls).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from . import kernels as K
from .params import MPSParams, ParameterError

__all__ = [
    "ThermalBandLayout",
    "band_layout",
    "ThermalBand",
    "FIT_RATIO",
    "LIQUID_FRACTION",
    "PoolConduction",
    "band_pool_conduction",
    "with_band_temperature",
]

FIT_RATIO = 2.1
"""Fit radius / h_i of the band's least-squares derivatives (that of kernels.conduct_heat_least_squares, whose
refinement case is docs/mafl.md, section 5)."""

LIQUID_FRACTION = 0.5
"""A band point lies in the liquid where the fluid particles hold at least this share of the fit weight the walls
leave: 1/2 on a plane free surface through the surface row's centres, the interface the phase-change rule holds at
T_sat."""

PECLET_MAX = 2.0
"""A band point is active only where |u| h_i / alpha <= PECLET_MAX (the cell Peclet number below which central
differences stay free of wiggles): the band refines the conduction layer at the wall, where the no-slip flow is slow,
and follows the particles where they carry the heat faster than it diffuses across h_i."""

SAMPLE_RATIO = 2.1
"""Radius / l0 of the particle sampling (velocity, liquid share, halo temperature)."""


@dataclass
class ThermalBandLayout:
    """Scene.thermal_band: the band's points and their initial temperatures (scene coordinates) [m, K]."""

    positions: np.ndarray
    """(M, 3) points: core, halo and ghosts."""
    spacing: np.ndarray
    """(M,) h_i [m]."""
    role: np.ndarray
    """(M,) int8: 0 core, 1 halo, 2 ghost (kernels.thermal_band)."""
    ghosts: np.ndarray
    """Indices of the ghost points; sources: the point each mirrors; odd: 1 across the heated wall."""
    sources: np.ndarray
    odd: np.ndarray
    wall_y: float
    """Height of the heated wall's surface [m]."""
    wall_temperature: float
    height: float
    """Top of the core [m] above the wall: particles below it may take the band's T."""
    wall_spacing: float
    growth: float
    temperature: np.ndarray | None = None
    """(M,) initial T [K]; the scene fills it (None: taken from the particles at the first step)."""

    @property
    def count(self) -> int:
        return len(self.role)

    def core(self) -> np.ndarray:
        return self.role == 0


def band_layout(
    params: MPSParams,
    *,
    x_range: tuple[float, float],
    wall_y: float,
    wall_temperature: float,
    refinement: float,
    height: float,
    growth: float = 1.1,
    halo_rows: int = 3,
    side_margin: float = 2.1,
) -> ThermalBandLayout:
    """The band over the heated wall y = wall_y between side walls at x_range (module docstring).

    refinement: l0 / h_0 (> 1); height: the core's top above the wall [m]; growth: the row spacing ratio r (1.1: the
    refinement case's, docs/mafl.md section 5); side_margin: the points within side_margin l0 of a side wall follow
    the particles, as the halo does."""
    l0 = params.particle_spacing
    if params.dim != 2:
        raise ParameterError(f"dim = {params.dim!r}: the thermal band is 2D")
    if not 1.0 < refinement <= 16.0:
        raise ParameterError(f"band refinement = {refinement!r}: allowed range is (1, 16] (l0 / h_0)")
    if not 1.0 < growth <= 1.5:
        raise ParameterError(f"band growth = {growth!r}: allowed range is (1, 1.5]")
    x0, x1 = (float(v) for v in x_range)
    width = x1 - x0
    if width <= 2 * (side_margin + 1) * l0 or height < 2 * l0:
        raise ParameterError(f"band width {width!r} m / height {height!r} m: must be >= 2 particle spacings")
    h0 = l0 / refinement
    rows = []  # (y, h, role)
    y, h = 0.5 * h0, h0
    while y < height:
        rows.append((y, h, 0))
        h_next = min(l0, h * growth)
        y += 0.5 * (h + h_next)
        h = h_next
    for _ in range(halo_rows):
        rows.append((y, h, 1))
        y += h
    pts, hs, roles = [], [], []
    for y, h, role in rows:
        n = max(int(round(width / h)), 1)
        xs = x0 + (np.arange(n) + 0.5) * width / n
        pts.append(np.column_stack([xs, np.full(n, y)]))
        hs.append(np.full(n, h))
        roles.append(np.full(n, role))
    p = np.concatenate(pts)
    hh = np.concatenate(hs)
    rr = np.concatenate(roles)
    # the ends at the side walls follow the particles (halo): the band is for the heated wall's layer, and next to a
    # side wall the scene's corner flow moved its T 3 K off its rows in 15 ms (the particles' as much: docs/boiling.md)
    margin = side_margin * l0
    rr[(p[:, 0] - x0 < margin) | (x1 - p[:, 0] < margin)] = 1
    reach = FIT_RATIO * hh
    ghost_pts, ghost_src, ghost_odd = [], [], []
    below = p[:, 1] < reach
    left = p[:, 0] - x0 < reach
    right = x1 - p[:, 0] < reach
    for mask, fx, fy, odd in (
        (below, None, True, 1),
        (left, x0, False, 0),
        (right, x1, False, 0),
        (below & left, x0, True, 1),
        (below & right, x1, True, 1),
    ):
        idx = np.flatnonzero(mask)
        q = p[idx].copy()
        if fx is not None:
            q[:, 0] = 2.0 * fx - q[:, 0]
        if fy:
            q[:, 1] = -q[:, 1]
        ghost_pts.append(q)
        ghost_src.append(idx)
        ghost_odd.append(np.full(len(idx), odd))
    g = np.concatenate(ghost_pts)
    src = np.concatenate(ghost_src)
    m = len(p)
    positions = np.zeros((m + len(g), 3))
    positions[:m, :2] = p
    positions[m:, :2] = g
    positions[:, 1] += wall_y
    return ThermalBandLayout(
        positions=positions,
        spacing=np.concatenate([hh, hh[src]]),
        role=np.concatenate([rr, np.full(len(g), 2)]).astype(np.int8),
        ghosts=np.arange(m, m + len(g), dtype=np.int64),
        sources=src.astype(np.int64),
        odd=np.concatenate(ghost_odd).astype(np.int8),
        wall_y=float(wall_y),
        wall_temperature=float(wall_temperature),
        height=float(height),
        wall_spacing=h0,
        growth=float(growth),
    )


def band_neighbors(positions: np.ndarray, spacing: np.ndarray, role: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Static neighbour lists ((max, M) int32, (M,) counts): for every non-ghost point the others within FIT_RATIO
    h_i (the points never move: built once)."""
    from scipy.spatial import cKDTree

    tree = cKDTree(positions[:, :2])
    lists = [
        [] if role[i] == 2 else [j for j in tree.query_ball_point(positions[i, :2], FIT_RATIO * spacing[i]) if j != i]
        for i in range(len(role))
    ]
    counts = np.array([len(a) for a in lists], dtype=np.int32)
    table = np.zeros((max(int(counts.max()), 1), len(role)), dtype=np.int32)
    for i, a in enumerate(lists):
        table[: len(a), i] = a
    return table, counts


class ThermalBand:
    """Device state of the band for one solver (MPSSolver builds it when scene.thermal_band is set).

    Attributes:
        temperature: (M,) the band's T [K]; coupled: (N,) the change band_to_particles made to each particle's T in
            the last step [K] (coupling_heat: the same as heat [J/m]).
        time_step_limit: 0.2 h_0^2 / alpha, the explicit conduction limit of the least-squares Laplacian.
    """

    def __init__(self, solver, layout: ThermalBandLayout):
        p: MPSParams = solver.params
        if solver.thermal is None:
            raise ParameterError("scene.thermal_band: the scene must declare 'temperature' (eq. 3)")
        from .mafl import full_support
        from .thermal import DIFFUSION_COURANT, thermal_diffusivity

        self.layout = layout
        self.device = d = solver.device
        shift = np.asarray(solver.origin, dtype=np.float64)
        local = (layout.positions - shift).astype(np.float32)
        self.wall_y = float(layout.wall_y - shift[1])
        c = K.BandConstants()
        c.dim = p.dim
        c.sample_radius = SAMPLE_RATIO * p.particle_spacing
        c.full_support = full_support(p.dim, SAMPLE_RATIO)
        c.liquid_fraction = LIQUID_FRACTION
        c.saturation_temperature = p.saturation_temperature
        c.diffusivity = thermal_diffusivity(p)
        c.fit_ratio = FIT_RATIO
        c.core_height = layout.height
        c.wall_spacing = layout.wall_spacing
        c.growth = layout.growth
        c.particle_spacing = p.particle_spacing
        c.peclet_max = PECLET_MAX
        self.constants = c
        self.time_step_limit = DIFFUSION_COURANT * layout.wall_spacing**2 / c.diffusivity
        self.heat_capacity = p.density * p.specific_heat * p.particle_spacing**p.dim
        table, counts = band_neighbors(local.astype(np.float64), layout.spacing, layout.role)
        m = layout.count
        self.positions = wp.array(local, dtype=wp.vec3, device=d)
        self.spacing = wp.array(layout.spacing.astype(np.float32), dtype=float, device=d)
        self.role = wp.array(layout.role, dtype=wp.int8, device=d)
        self.neighbors = wp.array(table, dtype=wp.int32, device=d)
        self.neighbor_counts = wp.array(counts, dtype=wp.int32, device=d)
        self.velocity = wp.zeros(m, dtype=wp.vec3, device=d)
        self.active = wp.zeros(m, dtype=wp.int8, device=d)
        self.sampled = wp.zeros(m, dtype=float, device=d)
        t0 = layout.temperature
        self._initialised = t0 is not None
        self.temperature = wp.array(
            np.full(m, p.saturation_temperature, np.float32) if t0 is None else np.asarray(t0, np.float32),
            dtype=float,
            device=d,
        )
        self._next = wp.zeros_like(self.temperature)
        self._ghosts = wp.array(layout.ghosts.astype(np.int32), dtype=wp.int32, device=d)
        self._sources = wp.array(layout.sources.astype(np.int32), dtype=wp.int32, device=d)
        self._odd = wp.array(layout.odd, dtype=wp.int8, device=d)
        self._wall = wp.array(np.full(len(layout.ghosts), layout.wall_temperature, np.float32), dtype=float, device=d)
        self.coupled = wp.zeros(solver.particle_count, dtype=float, device=d)
        lo = local.min(axis=0)
        hi = local.max(axis=0)
        cell = FIT_RATIO * p.particle_spacing
        dims = [max(int(np.ceil((hi[k] - lo[k]) / cell)) + 1, 1) for k in range(2)]
        self.grid = wp.HashGrid(dims[0], dims[1], 1, device=d)
        self.grid.build(self.positions, cell)

    def apply(self, solver, dt: float) -> None:
        """One step of the band after the particles' conduction (kernels.thermal_band, steps 1-4)."""
        c = self.constants
        wp.launch(
            K.sample_particles,
            dim=self.layout.count,
            inputs=[
                c,
                solver.grid.id,
                solver.positions,
                solver.kinds,
                solver.thermal.conditions,
                solver.free_surface,
                solver.velocities,
                solver.thermal.temperature,
                self.positions,
                self.spacing,
            ],
            outputs=[self.velocity, self.active, self.sampled],
            device=self.device,
        )
        if not self._initialised:  # no initial field given: the particles' (first-order, at l0)
            wp.copy(self.temperature, self.sampled)
            self._initialised = True
        wp.launch(
            K.prepare_band,
            dim=self.layout.count,
            inputs=[c, self.role, self.active, self.sampled],
            outputs=[self.temperature],
            device=self.device,
        )
        wp.launch(
            K.update_mirror_temperature,
            dim=len(self.layout.ghosts),
            inputs=[self._ghosts, self._sources, self._odd, self._wall],
            outputs=[self.temperature],
            device=self.device,
        )
        wp.launch(
            K.advance_band,
            dim=self.layout.count,
            inputs=[
                c,
                self.positions,
                self.spacing,
                self.role,
                self.active,
                self.velocity,
                self.temperature,
                self.neighbors,
                self.neighbor_counts,
                float(dt),
            ],
            outputs=[self._next],
            device=self.device,
        )
        self.temperature, self._next = self._next, self.temperature
        wp.launch(
            K.band_to_particles,
            dim=solver.particle_count,
            inputs=[
                c,
                self.grid.id,
                self.positions,
                self.role,
                self.active,
                self.temperature,
                solver.positions,
                solver.kinds,
                solver.free_surface,
                self.wall_y,
            ],
            outputs=[solver.thermal.temperature, solver.thermal.compensation, self.coupled],
            device=self.device,
        )

    def coupling_heat(self) -> np.ndarray:
        """(N,) heat [J/m in 2D] the band gave each particle in the last step (rho C_p l0^d times `coupled`)."""
        return self.heat_capacity * self.coupled.numpy().astype(np.float64)

    def numpy(self) -> dict[str, np.ndarray]:
        """Host copies: the band's points (scene coordinates) and T, role, active flag."""
        return {
            "positions": self.layout.positions.copy(),
            "temperature": self.temperature.numpy().copy(),
            "role": self.layout.role.copy(),
            "active": self.active.numpy().copy(),
        }


def with_band_temperature(layout: ThermalBandLayout, temperature) -> ThermalBandLayout:
    """A copy of `layout` with initial temperatures (M,) [K]."""
    t = np.asarray(temperature, dtype=np.float32)
    if t.shape != (layout.count,) or not np.all(np.isfinite(t) & (t > 0)):
        raise ParameterError(f"band temperature: shape {t.shape}, expected ({layout.count},) positive values [K]")
    return dataclasses.replace(layout, temperature=t)


@dataclass
class PoolConduction:
    """band_pool_conduction's result: the heated wall's heat into a still pool against the half space's."""

    refinement: float
    heat_ratio: float
    """Heat the liquid gained over the run / the exact half space's (Carslaw & Jaeger 1959, 2.4)."""
    sampled_ratio: float
    """Heat the liquid gained / what the particles would have gained at the exact T at their own positions (sum
    rho C_p l0^2 (T_exact(y_i, t) - T_exact(y_i, 0))): the heat_ratio less the particle sum's quadrature error, about
    l0^2 / (12 delta^2) in a layer of delta = 2 sqrt(alpha t) (2.5 % at delta = 1.8 l0)."""
    max_error: float
    """max |T_i - T_exact(y_i)| / (T_w - T_b) over the fluid particles."""
    band_max_error: float
    """The same over the band's core points (nan without a band)."""
    steps: int
    solver: object = dataclasses.field(default=None, repr=False)
    """The run's MPSSolver at its end (its particles' and band's fields, for plots)."""


def band_pool_conduction(
    refinement: float,
    *,
    waiting: float = 0.0,
    end_time: float = 0.05,
    spacing: float = 1.0e-4,
    width: float = 3.0e-3,
    margin: float = 5.0e-4,
    band_height: float = 8.0e-4,
    time_step: float = 1.0e-4,
    viscosity: float = 8.83e-6,
    device="cpu",
) -> PoolConduction:
    """A still pool of water (2 mm deep, `width` wide, side walls adiabatic) on a wall raised to T_w = T_b + 14 K,
    measured on the particles and band points more than `margin` from the side walls (the band's ends follow the
    particles there: band_layout's side_margin),
    with the layer of a `waiting` period of conduction (erfc; 0: a step at t = 0), run end_time by the full solver
    (gravity, viscosity, pressure: the liquid stays at rest; viscosity [m^2/s] the nucleate boiling scene's 30x
    water's, at water's own the still tank's grid-scale motion stirs the layer by a few % of dT); refinement 1: the
    particles alone (thermal_wall "mirror", the nucleate boiling scene's), > 1: with the band. The half space's heat
    per unit area to time t is 2 k dT sqrt(t / (pi alpha))."""
    from scipy.special import erfc

    from .boiling import boiling_params
    from .scenes import FLUID, build_scene
    from .solver import MPSSolver
    from .thermal import thermal_diffusivity

    t_b, t_w = 369.15, 383.15
    p = boiling_params(spacing, thermal_wall="mirror", time_step_max=time_step, kinematic_viscosity=viscosity)
    alpha = thermal_diffusivity(p)

    def exact(y, t):
        if t <= 0.0:
            return np.full(np.shape(y), t_b)
        return t_b + (t_w - t_b) * erfc(np.maximum(y, 0.0) / (2.0 * np.sqrt(alpha * t)))

    tank = build_scene("still_water", p, water_depth=2.0e-3, tank_width=width, tank_height=3.0e-3)
    x = tank.positions
    fluid = tank.kinds == FLUID
    bottom = ~fluid & (x[:, 1] < 0.0)
    t = np.full(tank.particle_count, t_b)
    t[fluid] = exact(x[fluid, 1], waiting)
    t[bottom] = t_w
    conditions = np.where(fluid, 0, 2).astype(np.int8)  # side walls adiabatic
    conditions[bottom] = 1
    scene = dataclasses.replace(
        tank,
        physics=tank.physics | {"temperature"},
        temperature=t.astype(np.float32),
        thermal_conditions=conditions,
    )
    if refinement > 1.0:
        layout = band_layout(
            p, x_range=(0.0, width), wall_y=0.0, wall_temperature=t_w, refinement=refinement, height=band_height
        )
        scene = dataclasses.replace(
            scene, thermal_band=with_band_temperature(layout, exact(layout.positions[:, 1], waiting))
        )
    s = MPSSolver(scene, p, device=device)
    heat_capacity = p.density * p.specific_heat * spacing**2
    inner = fluid & (x[:, 0] > margin) & (x[:, 0] < width - margin)  # whole columns: the lattice's, at rest
    start = heat_capacity * float(np.sum(s.thermal.numpy()[inner].astype(np.float64) - t_b))
    while s.time < end_time - 1e-12:
        s.step(min(time_step, end_time - s.time))
    temperature = s.thermal.numpy().astype(np.float64)
    f = inner & (s.kinds.numpy() == FLUID)
    gained = heat_capacity * float(np.sum(temperature[f] - t_b)) - start
    strip = spacing * len(np.unique(np.floor(x[inner, 0] / spacing)))  # the width of the measured columns

    def half_space(time):
        return 2.0 * p.thermal_conductivity * (t_w - t_b) * math.sqrt(time / (math.pi * alpha)) * strip

    ratio = gained / (half_space(waiting + s.time) - half_space(waiting))
    y = s.global_positions()[:, 1]
    sampled = heat_capacity * float(np.sum(exact(y[f], waiting + s.time) - exact(y[f], waiting)))
    error = np.abs(temperature[f] - exact(y[f], waiting + s.time)).max() / (t_w - t_b)
    band_error = float("nan")
    if s.thermal_band is not None:
        b = s.thermal_band.numpy()
        bx = b["positions"][:, 0]
        core = (b["role"] == 0) & (bx > margin) & (bx < width - margin)
        band_exact = exact(b["positions"][core, 1], waiting + s.time)
        band_error = np.abs(b["temperature"][core] - band_exact).max() / (t_w - t_b)
    return PoolConduction(
        refinement, float(ratio), gained / sampled, float(error), float(band_error), s.step_index, solver=s
    )
