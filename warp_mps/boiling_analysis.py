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
  2d/(lambda n0) (T_w - T_i) w_ij dt over fluid i and fixed-temperature wall or dummy j; twice that with
  thermal_wall "mirror", the scene's), summed every step; with the thermal band (warp_mps.thermal_band), plus the
  change the band made to the particles' temperatures (the heat that reached them through the band's points);
  convection = enthalpy rho C_p V (T_i - T_b) carried up through the plane y = Y (the top of the wall region, the
  waiting period's layer 2 sqrt(alpha t_w)) by the particles that cross it (down: negative).
  By eq. 8's antisymmetric pairs, conduction = latent + the rise of the liquid's sensible heat (closed to float32
  round-off: test_boiling).
- r-z mapping (issue 9 second slice, the paper's "transferred from x-y to r-z coordinates"): the 2D slice is read
  as the meridian plane of an axisymmetric bubble about the vertical axis x = x_c through the placed bubble, so a
  heat Q_k [J/m] deposited at x_k is the ring 2 pi r (Q_k / 2) at r = |x_k - x_c| (each side of the axis is half
  of the meridian plane): E [J] = sum_k pi |x_k - x_c| Q_k (`axisymmetric_heat`). conduction_rz, latent_rz and
  convection_rz are the three quantities so mapped, per bubble [J]; wall_profile the wall heat per metre of depth
  binned by x (l0 bins) [J/m].
- The cycle (`boiling_cycle`): waiting t_w (pure conduction, the scene's initial field, wall heat 2 k dT sqrt(t_w /
  (pi alpha)) per unit area over the site's area pi R_s^2), growth to departure t_d (the run's r-z wall heat); the
  mean heat flux of a site q_s = E_cycle / (pi R_s^2 (t_w + t_d)), and the total heat flux with N_a sites per unit
  area, q = N_a E_cycle / (t_w + t_d) (the paper's "number of bubbles detected in the experiment").
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .params import MPSParams

__all__ = [
    "DEPARTURE_HOLD",
    "apparent_contact_angle",
    "axisymmetric_heat",
    "base_width",
    "largest_bubble_foot",
    "boiling_cycle",
    "lemmert_chawla_site_density",
    "rohsenow_heat_flux",
    "waiting_heat",
    "BoilingCycle",
    "equivalent_radius",
    "far_wall_heat_ratio",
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


def departure(times, touching, *, hold: float = 0.0) -> int | None:
    """Index of the first sample of the final stretch off the wall (touching False to the end after having been
    True), None if the bubble still touches at the end or never did, or if that stretch lasts less than hold [s]
    (a bubble seen off the wall in the run's last samples only has not been seen to depart)."""
    t = np.asarray(touching, dtype=bool)
    if len(t) == 0 or t[-1] or not t.any():
        return None
    k = int(np.flatnonzero(t)[-1] + 1)
    times = np.asarray(times, dtype=np.float64)
    return k if times[-1] - times[k] >= hold else None


class WallHeatMeter:
    """Heat flow [W/m in 2D] from the fixed-temperature walls into the fluid by eq. 3's wall pair terms (kernels.thermal
    conduct_heat), evaluated on the host at the state the next step conducts at (r^n, T^n). A pair's difference is
    T_w - T_i with thermal_wall "fixed", (2 T_w - T_i) - T_i = 2 (T_w - T_i) with "mirror".

    Call `rate(solver)` just before `solver.step(dt)`; heat = rate dt."""

    def __init__(self, solver):
        from .params import lattice_constants
        from .thermal import THERMAL_CONDITIONS, thermal_diffusivity

        p: MPSParams = solver.params
        self.pair_factor = {"fixed": 1.0, "mirror": 2.0}[p.thermal_wall]
        lat = lattice_constants(p)
        self.radius = p.radius_laplacian * p.particle_spacing
        volume = p.particle_spacing**p.dim
        self.scale = (
            self.pair_factor * p.density * p.specific_heat * volume * thermal_diffusivity(p) * 2.0 * p.dim
        ) / (lat.lambda_laplacian * lat.n0_laplacian)
        cond = solver.thermal.conditions.numpy()
        self.walls = np.flatnonzero(cond == THERMAL_CONDITIONS["fixed"])
        self.wall_temperature = solver.thermal.temperature.numpy()[self.walls].astype(np.float64)
        self.dim = p.dim

    def rate(self, solver) -> float:
        return float(self.profile(solver)[1].sum())

    def profile(self, solver):
        """(x [m] of the fluid particles near the wall, the heat flow [W/m] each receives from the walls)."""
        from scipy.spatial import cKDTree

        x = solver.positions.numpy()[:, : self.dim].astype(np.float64)
        kinds = solver.kinds.numpy()
        fluid = np.flatnonzero(kinds == 0)
        xw = x[self.walls]
        near = fluid[x[fluid, 1] < xw[:, 1].max() + self.radius + 1e-12]
        if near.size == 0:
            return np.zeros(0), np.zeros(0)
        pairs = cKDTree(x[near]).sparse_distance_matrix(cKDTree(xw), self.radius, output_type="coo_matrix")
        r = pairs.data
        ok = r > 0.0
        i, j, r = pairs.row[ok], pairs.col[ok], r[ok]
        w = self.radius / r - 1.0
        t = solver.thermal.temperature.numpy().astype(np.float64)
        flow = np.bincount(i, weights=self.scale * (self.wall_temperature[j] - t[near[i]]) * w, minlength=near.size)
        return x[near, 0], flow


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
    """Rise of the liquid's sensible heat since t = 0 (= -PhaseChangeStage.energy_balance's 'sensible'; the removed
    particles' enthalpy above T_sat added back: EscapeRemoval.heat)."""
    conduction_rz: list = field(default_factory=list)
    """Cumulative wall heat of the axisymmetric bubble [J] (module docstring, r-z mapping)."""
    latent_rz: list = field(default_factory=list)
    """Cumulative latent heat (absorbed at the interface, condensation negative) of the axisymmetric bubble [J]."""
    convection_rz: list = field(default_factory=list)
    """Cumulative enthalpy carried up through the plane, axisymmetric [J]."""
    removed: list = field(default_factory=list)
    """Particles removed above the side walls so far (warp_mps.boiling.EscapeRemoval)."""
    wall_profile: list = field(default_factory=list)
    """Cumulative wall heat per l0 bin of x [J/m] (bin k covers [k l0, (k + 1) l0) of the tank)."""
    frames: list = field(default_factory=list)
    """(time, positions (M, 2), kinds, temperature) snapshots at the frame times."""

    def arrays(self) -> dict:
        return {k: np.asarray(v) for k, v in self.__dict__.items() if k != "frames"}


def run_boiling(
    solver,
    *,
    end_time: float,
    frame_dt: float | None = None,
    on_frame=None,
    land_on_frames: bool = False,
    stop=None,
) -> BoilingHistory:
    """Step a nucleate_boiling solver to end_time [s], measuring every step (module docstring); frames every
    frame_dt into history.frames (and on_frame(solver, k) if given). Whole steps at the solver's dt, or with
    land_on_frames the steps shortened evenly to land on each frame time (MPSSolver.advance_to's sequence). Fluid that
    rises above scene.info["removal_height"] is removed before each step (warp_mps.boiling.EscapeRemoval; the count is
    history.removed). A SimulationDiverged propagates after the history up to it is kept on the exception
    (`exc.history`). stop: a callable polled after each step; True ends the run there, keeping what was measured
    (e.g. a wall-time budget, so that a run under a time limit still returns its history)."""
    from .boiling import EscapeRemoval
    from .solver import SimulationDiverged

    p = solver.params
    scene = solver.scene
    l0 = p.particle_spacing
    cell = p.bubble_cell_ratio * l0
    heat_capacity = p.density * p.specific_heat * l0**p.dim
    t_b = scene.options.bulk_temperature
    plane = max(scene.info.get("boundary_layer", 0.0), 2.0 * l0)
    meter = WallHeatMeter(solver)
    removal = EscapeRemoval(solver)
    axis = float(scene.info.get("bubble_centre", (0.0, 0.0))[0])
    bins = max(int(round(scene.options.tank_width / l0)), 1)
    profile = np.zeros(bins)
    h = BoilingHistory()
    conduction = convection = 0.0
    conduction_rz = latent_rz = convection_rz = 0.0
    y_prev = solver.positions.numpy()[:, 1].copy()
    next_frame = 0.0
    k = 0

    def add_to_profile(x, heat):  # the wall heat binned by x, l0 bins
        np.add.at(profile, np.clip((x / l0).astype(np.int64), 0, bins - 1), heat)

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
            if land_on_frames and frame_dt:
                remaining = min(next_frame, end_time) - solver.time
                dt = remaining / math.ceil(remaining / dt - 1e-9)
            else:
                dt = min(dt, end_time - solver.time) if end_time - solver.time > 0.1 * dt else dt
            removal.apply()
            y_prev = solver.positions.numpy()[:, 1].copy()  # a removed particle is parked: no crossing
            xq, flow = meter.profile(solver)
            solver.step(dt)
            conduction += float(flow.sum()) * dt
            conduction_rz += float(axisymmetric_heat(xq, flow * dt, axis))
            add_to_profile(xq, flow * dt)
            kinds = solver.kinds.numpy()
            xy = solver.positions.numpy()
            if solver.thermal_band is not None:  # the wall's heat that reached the particles through the band
                q = solver.thermal_band.coupling_heat()
                conduction += float(q.sum())
                conduction_rz += float(axisymmetric_heat(xy[:, 0], q, axis))
                add_to_profile(xy[:, 0], q)
            y = xy[:, 1]
            t = solver.thermal.temperature.numpy().astype(np.float64)
            fluid = kinds == 0
            up = fluid & (y_prev < plane) & (y >= plane)
            down = fluid & (y_prev >= plane) & (y < plane)
            convection += heat_capacity * float(np.sum(t[up] - t_b) - np.sum(t[down] - t_b))
            convection_rz += heat_capacity * float(
                axisymmetric_heat(xy[up, 0], t[up] - t_b, axis) - axisymmetric_heat(xy[down, 0], t[down] - t_b, axis)
            )
            absorbed = solver.phase_change.absorbed.numpy().astype(np.float64)
            latent_rz += float(axisymmetric_heat(xy[:, 0], absorbed, axis))  # parked slots absorbed nothing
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
            h.sensible.append(-eb["sensible"] + removal.heat)
            h.conduction.append(conduction)
            h.convection.append(convection)
            h.conduction_rz.append(conduction_rz)
            h.latent_rz.append(latent_rz)
            h.convection_rz.append(convection_rz)
            h.removed.append(removal.count)
            h.wall_profile.append(profile.copy())
            if frame_dt and solver.time >= next_frame - 1e-12:
                frame()
            if stop is not None and stop():
                break
    except SimulationDiverged as exc:
        exc.history = h
        raise
    return h


# -- the cycle and Fig. 15 (issue 9, second slice) ------------------------------------------------------------------
def axisymmetric_heat(x, heat, axis: float):
    """E [J] of the axisymmetric field whose meridian plane is the 2D slice: sum_k pi |x_k - axis| Q_k, Q_k [J/m]
    (or [W/m]) at x_k [m] (module docstring). Exact for a uniform flux q0 over |x - axis| < R sampled at the lattice
    cells' centres: pi R^2 q0 (the midpoint rule of the integral of 2 pi r q0 dr, linear in r)."""
    x = np.asarray(x, dtype=np.float64)
    return float(np.sum(math.pi * np.abs(x - axis) * np.asarray(heat, dtype=np.float64)))


def waiting_heat(params: MPSParams, superheat_bulk: float, waiting: float) -> float:
    """Wall heat per unit area [J/m^2] over a waiting period t_w of pure conduction into liquid at rest from a
    wall raised by dT = T_w - T_b at t = 0: 2 k dT sqrt(t_w / (pi alpha)) (Carslaw & Jaeger 1959, 2.4, the
    scene's initial field)."""
    from .thermal import thermal_diffusivity

    return (
        2.0
        * params.thermal_conductivity
        * superheat_bulk
        * math.sqrt(waiting / (math.pi * thermal_diffusivity(params)))
    )


def far_wall_heat_ratio(wall_profile, times, params: MPSParams, info: dict, superheat_bulk: float, distance=2.0e-3):
    """The heated wall's cumulative heat [J/m^2] over its l0 bins farther than `distance` [m] from the bubble's axis
    (run_boiling's wall_profile rows, bin k covering [k l0, (k + 1) l0)), over the waiting period's half space's
    waiting_heat(t_w + t) - waiting_heat(t_w) for the same time t since the bubble was placed (docs/boiling.md, "The
    heated wall's conduction"); one ratio per row of wall_profile and entry of times, nan at t = 0. info: the
    scene's (waiting_time, bubble_centre); superheat_bulk = T_w - T_b [K]."""
    profile = np.atleast_2d(np.asarray(wall_profile, dtype=np.float64))
    t = np.atleast_1d(np.asarray(times, dtype=np.float64))
    l0 = params.particle_spacing
    x = (np.arange(profile.shape[1]) + 0.5) * l0
    far = np.abs(x - info["bubble_centre"][0]) > distance
    t_w = info["waiting_time"]
    reference = np.array(
        [waiting_heat(params, superheat_bulk, t_w + s) - waiting_heat(params, superheat_bulk, t_w) for s in t]
    )
    return np.divide(profile[:, far].mean(axis=1) / l0, reference, out=np.full(t.size, np.nan), where=reference > 0)


@dataclass
class BoilingCycle:
    """One bubble cycle of a site (boiling_cycle) [s, J, W/m^2]."""

    waiting_time: float
    growth_time: float
    """t_d: from placing the bubble to its departure (the run's end if it did not depart)."""
    departed: bool
    site_radius: float
    """R_s: the site's area pi R_s^2 (the tank's half width)."""
    waiting_heat: float
    """E_w: the wall heat of the waiting period over the site's area."""
    conduction: float
    """The run's r-z wall heat to t_d."""
    latent: float
    """The run's r-z latent heat to t_d (net)."""
    convection: float
    """The run's r-z enthalpy through the plane to t_d."""

    @property
    def period(self) -> float:
        return self.waiting_time + self.growth_time

    @property
    def energy(self) -> float:
        """E_cycle = E_w + the growth's wall heat [J]."""
        return self.waiting_heat + self.conduction

    @property
    def site_flux(self) -> float:
        """q_s = E_cycle / (pi R_s^2 (t_w + t_d)) [W/m^2]: a site alone on its area."""
        return self.energy / (math.pi * self.site_radius**2 * self.period)

    def total_flux(self, site_density: float) -> float:
        """q = N_a E_cycle / (t_w + t_d) [W/m^2] with N_a sites per m^2 (the paper's bubble count)."""
        return site_density * self.energy / self.period


DEPARTURE_HOLD = 2.0e-3
"""A departure counts when the bubble stays off the wall for at least this long [s] to the run's end (tools)."""


def boiling_cycle(
    history: dict,
    params: MPSParams,
    *,
    waiting_time: float,
    superheat_bulk: float,
    site_radius: float,
    end: int | None = None,
    departure_index: int | None = None,
) -> BoilingCycle:
    """The cycle of a run: history = BoilingHistory.arrays() (times, touching, conduction_rz, latent_rz,
    convection_rz), the scene's t_w [s] and T_w - T_b [K]; the growth ends at the departure sample (departure, off the
    wall for DEPARTURE_HOLD to the end) or at `end` (an index), else at the run's last sample. departure_index: the
    departure's sample found otherwise (e.g. warp_mps.bubble_tracks from the frames, which sees a bubble that leaves
    a larger remnant on the wall); it takes precedence over both."""
    t = np.asarray(history["times"])
    if departure_index is not None:
        k, departed = int(departure_index), True
    else:
        k = departure(t, history["touching"], hold=DEPARTURE_HOLD) if end is None else end
        departed = k is not None and end is None
    k = len(t) - 1 if k is None else int(k)
    e_w = waiting_heat(params, superheat_bulk, waiting_time) * math.pi * site_radius**2
    return BoilingCycle(
        waiting_time=waiting_time,
        growth_time=float(t[k]),
        departed=departed,
        site_radius=site_radius,
        waiting_heat=e_w,
        conduction=float(history["conduction_rz"][k]),
        latent=float(history["latent_rz"][k]),
        convection=float(history["convection_rz"][k]),
    )


def lemmert_chawla_site_density(wall_superheat):
    """N_a = (210 dT_w)^1.805 [sites/m^2], dT_w = T_w - T_sat [K]: Lemmert & Chawla 1977 (Heat Transfer in Boiling,
    Academic Press, 237-247), in the form of the RPI wall-boiling model (Kurul & Podowski 1990). 10 K: 1.0e6 /m^2."""
    return (210.0 * np.asarray(wall_superheat, dtype=np.float64)) ** 1.805


def rohsenow_heat_flux(params: MPSParams, wall_superheat, c_sf: float = 0.013, n: float = 1.0):
    """Nucleate pool boiling curve of Rohsenow 1952 (Trans. ASME 74, 969) [W/m^2]:
    q = mu_l h_fg sqrt(g (rho_l - rho_v) / sigma) (C_p dT_w / (C_sf h_fg Pr^n))^3, n = 1 for water; C_sf = 0.013
    (water on copper and platinum, Rohsenow's table). Saturated boiling; water at 1 atm: 10 K -> 141 kW/m^2."""
    from .boiling import vapour_density

    rho_v = vapour_density(params)
    mu = params.kinematic_viscosity * params.density
    pr = mu * params.specific_heat / params.thermal_conductivity
    cap = math.sqrt(params.gravity * (params.density - rho_v) / params.surface_tension)
    x = params.specific_heat * np.asarray(wall_superheat, dtype=np.float64) / (c_sf * params.latent_heat * pr**n)
    return mu * params.latent_heat * cap * x**3


def largest_bubble_foot(positions, kinds, params: MPSParams) -> tuple[float, float]:
    """(area [m^2], foot width [m]) of the largest bubble (2D): its void volume, and the x extent of its void cells
    below the first liquid row's centres (y < l0/2, touches_wall), 0 when it is off the wall; (nan, nan) without a
    bubble."""
    from .bubbles import INACTIVE, find_voids

    x = np.asarray(positions, dtype=np.float64)[np.asarray(kinds) != INACTIVE]
    voids = find_voids(x, params)
    if not voids.bubbles:
        return float("nan"), float("nan")
    big = max(voids.bubbles, key=lambda k: voids.volumes[k])
    cells = voids.cells[big]
    cell = params.bubble_cell_ratio * params.particle_spacing
    low = cells[(cells[:, 1] * cell) < 0.5 * params.particle_spacing]
    width = float((low[:, 0].max() - low[:, 0].min() + 1) * cell) if len(low) else 0.0
    return float(voids.volumes[big]), width


def base_width(positions, kinds, params: MPSParams) -> float:
    """Width [m] of the largest bubble's foot on the wall (largest_bubble_foot), 0 off the wall, nan without one."""
    return largest_bubble_foot(positions, kinds, params)[1]


def apparent_contact_angle(area, base):
    """Contact angle [deg], in the liquid, of the 2D circular cap of vapour with this area [m^2] on a foot of this
    width [m] on the wall: with phi the angle inside the vapour between the wall and the cap's tangent at the contact
    line, A / b^2 = (phi - sin phi cos phi) / sin^2 phi for the half base b (a half disc: phi = 90 deg, pi / 2), which
    grows monotonically in phi from 0 to infinity at 180 deg; the liquid's angle is 180 deg - phi. nan where the foot
    is 0 or not finite (the bubble is off the wall)."""
    from scipy.optimize import brentq

    area, base = float(area), float(base)
    if not (np.isfinite(area) and np.isfinite(base)) or base <= 0.0 or area <= 0.0:
        return float("nan")
    target = area / (0.5 * base) ** 2

    def ratio(phi):
        return (phi - math.sin(phi) * math.cos(phi)) / math.sin(phi) ** 2 - target

    lo, hi = 1.0e-6, math.pi - 1.0e-6
    if ratio(hi) < 0.0:  # beyond the nearly closed circle's ratio: the foot is a point
        return 0.0
    return 180.0 - math.degrees(brentq(ratio, lo, hi, xtol=1.0e-12))


# -- the pickles of tools/boiling_run.py ----------------------------------------------------------------------
def lattice_spacing(frame) -> float:
    """l0 [m] of a frame on the initial lattice: the median distance of each particle to its nearest neighbour."""
    from scipy.spatial import cKDTree

    x = np.asarray(frame[1], dtype=np.float64)[:, :2]
    return float(np.median(cKDTree(x).query(x, k=2)[0][:, 1]))


def run_params(run: dict) -> MPSParams:
    """The params of a run from its arguments (tools/boiling_run.py builds them with this, and its pickles keep the
    arguments; its defaults where an older pickle lacks one); an argument named as an MPSParams field is passed on
    too. l0: args spacing, else the pool depth over
    args resolution (the example's), else the first frame's lattice. A finished run (one with a history) whose
    arguments do not name thermal_wall was made before the scene's mirror wall (session 10): "fixed"."""
    run_args = run.get("args", {})
    spacing = run_args.get("spacing")
    if spacing is None and run_args.get("resolution"):
        spacing = run.get("info", {}).get("water_depth", 0.006) / run_args["resolution"]
    if spacing is None:
        spacing = lattice_spacing(run["frames"][0])
    fields = {f.name for f in dataclasses.fields(MPSParams)}
    extra = {k: v for k, v in run_args.items() if k in fields and k != "contact_angle"}
    if "history" in run and "thermal_wall" not in extra:
        extra["thermal_wall"] = "fixed"
    from .boiling import RELEASE_TIME_RATIO, VISCOSITY_FACTOR, scene_params

    return scene_params(
        spacing,
        viscosity_factor=run_args.get("viscosity_factor", VISCOSITY_FACTOR),
        release_time_ratio=run_args.get("release_time_ratio", RELEASE_TIME_RATIO),
        bubble_keep_fragment_vapour=not run_args.get("vent_fragments", False),
        contact_angle=run_args.get("contact_angle", 45.0),
        **extra,
    )
