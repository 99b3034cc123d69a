"""Measurements of the nucleate boiling scene (issue 9, item 6; docs/boiling.md, "The nucleate boiling scene
(engineer C)"): the bubble's equivalent radius against time, its departure from the wall against Fritz's
correlation, and the heat transfer split into latent heat, conduction and convection.

- Equivalent radius: R_eq = sqrt(V_b / pi) in 2D ((3 V_b / (4 pi))^(1/3) in 3D), V_b the void volume of
  warp_mps.bubbles (on a lattice hole: the removed particles' N l0^d).
- Departure: the bubble touches the wall while its void reaches below the first liquid row (its lowest void cell
  lies under y = l0/2, the height of that row's centres; the wall surface is y = 0); the departure time is the
  last time it stops touching, after which it stays off the wall to the end of the run.
- Heat split (cumulative, per metre of depth in 2D) [J/m]:
  latent = h_fg x net evaporated mass (warp_mps.phase_change's accumulators: condensation counts negative);
  conduction = the heated wall's heat flow into the liquid, the wall pair terms of eq. 3 (eq. 8: rho C_p V alpha
  2d/(lambda n0) (T_w - T_i) w_ij dt over fluid i and fixed-temperature wall or dummy j), summed every step;
  convection = enthalpy rho C_p V (T_i - T_b) carried up through the plane y = Y (the top of the wall region, the
  waiting period's layer 2 sqrt(alpha t_w)) by the particles that cross it (down: negative).
  By eq. 8's antisymmetric pairs, conduction = latent + the rise of the liquid's sensible heat (closed to float32
  round-off: test_boiling).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .params import MPSParams

__all__ = [
    "equivalent_radius",
    "touches_wall",
    "departure",
    "WallHeatMeter",
    "BoilingHistory",
    "run_boiling",
]


def equivalent_radius(volume, dim: int = 2):
    """Radius [m] of the disc (2D) or sphere (3D) of volume V [m^d]."""
    v = np.asarray(volume, dtype=np.float64)
    return np.sqrt(v / math.pi) if dim == 2 else np.cbrt(3.0 * v / (4.0 * math.pi))


def touches_wall(lowest_cell_bottom: float, spacing: float) -> bool:
    """True while the bubble's void reaches below the first liquid row's centres (y < l0/2) [m]."""
    return lowest_cell_bottom < 0.5 * spacing


def departure(times, touching) -> int | None:
    """Index of the first sample of the final stretch off the wall (touching False to the end after having been
    True), None if the bubble still touches at the end or never did."""
    t = np.asarray(touching, dtype=bool)
    if len(t) == 0 or t[-1] or not t.any():
        return None
    return int(np.flatnonzero(t)[-1] + 1)


class WallHeatMeter:
    """Heat flow [W/m in 2D] from the fixed-temperature walls into the fluid by eq. 3's wall pair terms (kernels.thermal
    conduct_heat with thermal_wall "fixed"), evaluated on the host at the state the next step conducts at (r^n, T^n).

    Call `rate(solver)` just before `solver.step(dt)`; heat = rate dt."""

    def __init__(self, solver):
        from .params import lattice_constants
        from .thermal import THERMAL_CONDITIONS, thermal_diffusivity

        p: MPSParams = solver.params
        if p.thermal_wall != "fixed":
            raise ValueError("WallHeatMeter: thermal_wall = 'fixed' only")
        lat = lattice_constants(p)
        self.radius = p.radius_laplacian * p.particle_spacing
        volume = p.particle_spacing**p.dim
        self.scale = (p.density * p.specific_heat * volume * thermal_diffusivity(p) * 2.0 * p.dim) / (
            lat.lambda_laplacian * lat.n0_laplacian
        )
        cond = solver.thermal.conditions.numpy()
        self.walls = np.flatnonzero(cond == THERMAL_CONDITIONS["fixed"])
        self.wall_temperature = solver.thermal.temperature.numpy()[self.walls].astype(np.float64)
        self.dim = p.dim

    def rate(self, solver) -> float:
        from scipy.spatial import cKDTree

        x = solver.positions.numpy()[:, : self.dim].astype(np.float64)
        kinds = solver.kinds.numpy()
        fluid = np.flatnonzero(kinds == 0)
        xw = x[self.walls]
        near = fluid[x[fluid, 1] < xw[:, 1].max() + self.radius + 1e-12]
        if near.size == 0:
            return 0.0
        pairs = cKDTree(x[near]).sparse_distance_matrix(cKDTree(xw), self.radius, output_type="coo_matrix")
        r = pairs.data
        ok = r > 0.0
        i, j, r = pairs.row[ok], pairs.col[ok], r[ok]
        w = self.radius / r - 1.0
        t = solver.thermal.temperature.numpy().astype(np.float64)
        return float(self.scale * np.sum((self.wall_temperature[j] - t[near[i]]) * w))


@dataclass
class BoilingHistory:
    """Per-step histories of a nucleate boiling run (run_boiling) [s, m, J/m]."""

    times: list = field(default_factory=list)
    radius: list = field(default_factory=list)
    """Equivalent radius of the largest bubble (nan when none)."""
    centroid: list = field(default_factory=list)
    """(x, y) of the largest bubble's void."""
    lowest: list = field(default_factory=list)
    """Lower edge [m] of the largest bubble's lowest void cell."""
    touching: list = field(default_factory=list)
    count: list = field(default_factory=list)
    latent: list = field(default_factory=list)
    conduction: list = field(default_factory=list)
    convection: list = field(default_factory=list)
    sensible: list = field(default_factory=list)
    """Rise of the liquid's sensible heat since t = 0 (= -PhaseChangeStage.energy_balance's 'sensible')."""
    frames: list = field(default_factory=list)
    """(time, positions (M, 2), kinds, temperature) snapshots at the frame times."""

    def arrays(self) -> dict:
        return {k: np.asarray(v) for k, v in self.__dict__.items() if k != "frames"}


def run_boiling(solver, *, end_time: float, frame_dt: float | None = None, on_frame=None) -> BoilingHistory:
    """Step a nucleate_boiling solver to end_time [s], measuring every step (module docstring); frames every
    frame_dt into history.frames (and on_frame(solver, k) if given). A SimulationDiverged propagates after the
    history up to it is kept on the exception (`exc.history`)."""
    from .solver import SimulationDiverged

    p = solver.params
    scene = solver.scene
    l0 = p.particle_spacing
    cell = p.bubble_cell_ratio * l0
    heat_capacity = p.density * p.specific_heat * l0**p.dim
    t_b = scene.options.bulk_temperature
    plane = max(scene.info.get("boundary_layer", 0.0), 2.0 * l0)
    meter = WallHeatMeter(solver)
    h = BoilingHistory()
    conduction = convection = 0.0
    y_prev = solver.positions.numpy()[:, 1].copy()
    next_frame = 0.0
    k = 0

    def frame():
        nonlocal next_frame, k
        snap = solver.snapshot()
        h.frames.append(
            (solver.time, snap["positions"][:, :2].copy(), snap["kinds"].copy(), snap["temperature"].copy())
        )
        if on_frame is not None:
            on_frame(solver, k)
        k += 1
        next_frame += frame_dt

    if frame_dt:
        frame()
    try:
        while solver.time < end_time - 1e-12:
            dt = solver.next_time_step()
            dt = min(dt, end_time - solver.time) if end_time - solver.time > 0.1 * dt else dt
            rate = meter.rate(solver)
            solver.step(dt)
            conduction += rate * dt
            kinds = solver.kinds.numpy()
            y = solver.positions.numpy()[:, 1]
            t = solver.thermal.temperature.numpy().astype(np.float64)
            fluid = kinds == 0
            up = fluid & (y_prev < plane) & (y >= plane)
            down = fluid & (y_prev >= plane) & (y < plane)
            convection += heat_capacity * float(np.sum(t[up] - t_b) - np.sum(t[down] - t_b))
            y_prev = y.copy()
            eb = solver.phase_change.energy_balance(solver)
            bubbles = solver.bubbles.bubbles
            h.times.append(solver.time)
            h.count.append(len(bubbles))
            if bubbles:
                big = max(bubbles.values(), key=lambda b: b.volume)
                low = float(big.cells[:, 1].min()) * cell
                h.radius.append(float(equivalent_radius(big.volume, p.dim)))
                h.centroid.append(big.centroid[:2].copy())
                h.lowest.append(low)
                h.touching.append(touches_wall(low, l0))
            else:
                h.radius.append(float("nan"))
                h.centroid.append(np.full(2, np.nan))
                h.lowest.append(float("nan"))
                h.touching.append(False)
            h.latent.append(eb["latent"])
            h.sensible.append(-eb["sensible"])
            h.conduction.append(conduction)
            h.convection.append(convection)
            if frame_dt and solver.time >= next_frame - 1e-12:
                frame()
    except SimulationDiverged as exc:
        exc.history = h
        raise
    return h
