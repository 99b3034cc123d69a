"""Phase change at the liquid's free surface (issue 9, item 4): evaporation and condensation driven by the heat
conducted to the interface, on the energy equation of issue 7 (warp_mps.thermal), and the 1D Stefan problem
that validates it.

Model (kernels.phase_change; docs/boiling.md, "Phase change"): fluid particles on the free surface (eq. 11)
are held at T_sat; the heat eq. 3 conducts into one per step is latent heat; a particle that has taken
rho_l h_fg l0^d evaporates and is removed (parked, kind INACTIVE). The evaporated mass, absorbed / h_fg, goes
to the bubble the particle borders (warp_mps.bubbles) or leaves with the atmosphere.

Only scenes that declare 'phase_change' (with 'temperature') get the stage; the default step allocates and
launches nothing of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from . import kernels as K
from .params import MPSParams, ParameterError, _check_range

__all__ = [
    "PhaseChange",
    "PhaseChangeStage",
    "StefanOptions",
    "stefan_column",
    "stefan_lambda",
    "stefan_temperature",
    "stefan_front",
    "StefanRun",
    "run_stefan",
    "stefan_params",
]

INACTIVE = 3


@dataclass
class PhaseChange:
    """Scene.phase_change: what the phase-change stage needs beyond MPSParams.

    mirrors: None, or (ghosts, sources) index arrays: ghost wall particle ghosts[k] carries the temperature of
    fluid particle sources[k] (a symmetry plane of the thermal field) and leaves the sums once that one has
    evaporated (kernels.phase_change.mirror_ghost_temperature); for the 1D Stefan column.
    """

    mirrors: tuple[np.ndarray, np.ndarray] | None = None
    open_surface: bool = True
    """True: the open free surface is an interface too (vapour above it, as in the Stefan column); False: only the
    surfaces of bubbles (warp_mps.bubbles), e.g. a pool under air."""


class PhaseChangeStage:
    """Device state of the interface rule (kernels.phase_change) for one solver.

    Attributes:
        latent: (N,) latent energy E_i [J] (per metre of depth in 2D) held by each slot; an evaporated slot keeps
            what it took beyond rho_l h_fg l0^d.
        absorbed: (N,) heat [J] each particle took at the interface in the last step (< 0: condensation).
        evaporated: (N,) int32, 1 where a particle evaporated in the last step.
        initial_heat: sum over the scene's fluid of rho_l C_p l0^d T_i at t = 0 [J]: the energy balance's reference.
    """

    def __init__(self, scene, params: MPSParams, *, thermal, shift: np.ndarray, device):
        if "temperature" not in scene.physics or thermal is None:
            raise ParameterError("physics 'phase_change': the scene must declare 'temperature' too (eq. 3)")
        if scene.inflow is not None:
            raise ParameterError("physics 'phase_change' with scene.inflow: not supported (both park slots)")
        self.params = params
        self.device = device
        n = scene.particle_count
        l0 = params.particle_spacing
        volume = l0**params.dim
        pitch = 2.0 * params.search_radius_ratio * l0
        c = K.PhaseChangeConstants()
        c.saturation_temperature = params.saturation_temperature
        c.heat_capacity = params.density * params.specific_heat * volume
        c.latent_capacity = params.density * params.latent_heat * volume
        c.park_origin = wp.vec3(*(np.array([scene.domain_upper[0] + 10.0 * pitch, 0.0, 0.0]) - shift))
        c.park_pitch = pitch
        spec = scene.phase_change
        c.masked = int(spec is not None and not spec.open_surface)
        c.release_time = params.interface_release_time  # issue 9 (engineer C); 0: all at once
        if c.masked and "bubbles" not in scene.physics:
            raise ParameterError("PhaseChange(open_surface=False) needs physics 'bubbles' (their surfaces)")
        self.constants = c
        self.interface = wp.zeros(n, dtype=wp.uint8, device=device)
        """1 where a free-surface row borders a bubble (written by warp_mps.bubbles each step, read with masked)."""
        self.latent = wp.zeros(n, dtype=float, device=device)
        self.absorbed = wp.zeros(n, dtype=float, device=device)
        self.evaporated = wp.zeros(n, dtype=wp.int32, device=device)
        fluid = scene.kinds == 0
        t0 = np.asarray(scene.temperature, np.float64)
        self.initial_heat = float(c.heat_capacity * t0[fluid].sum())
        self.initial_fluid = fluid.copy()
        self.evaporated_count = 0
        """Particles evaporated so far (host count, updated by apply)."""
        self._interface_mirror = None
        if params.interface_thermal_mirror:  # issue 9, session 10: the vapour side of eq. 3's sums as a mirror
            from .params import lattice_constants

            self._interface_mirror = (
                float(lattice_constants(params).n0_laplacian),
                wp.zeros(n, dtype=float, device=device),  # q_i, the heat each liquid particle gives its mirror
                wp.zeros(n, dtype=wp.int32, device=device),  # the interface particle that takes it
            )
        self._mirrors = None
        if spec is not None and spec.mirrors is not None:
            ghosts, sources = (np.asarray(a, np.int32) for a in spec.mirrors)
            self._mirrors = (wp.array(ghosts, device=device), wp.array(sources, device=device))

    def apply(self, solver) -> None:
        """The interface rule after the step (T^{n+1}, flags of this step's eq. 11; with interface_thermal_mirror the
        vapour side's mirror heat first), then the mirrors."""
        th = solver.thermal
        if self._interface_mirror is not None:
            n0, heat, nearest = self._interface_mirror
            wp.launch(
                K.interface_mirror_heat,
                dim=solver.particle_count,
                inputs=[
                    self.constants,
                    th.constants,
                    n0,
                    float(th.constants.diffusivity) * float(th.constants.laplacian_scale),  # alpha 2d / (lambda n0)
                    solver.free_surface,
                    self.interface,
                    solver._time_step,
                    solver.kinds,
                    th.conditions,
                    solver.positions,
                    solver.neighbors,
                    solver.neighbor_counts,
                ],
                outputs=[th.temperature, th._compensation, heat, nearest],
                device=self.device,
            )
            wp.launch(
                K.interface_mirror_deposit,
                dim=solver.particle_count,
                inputs=[self.constants, heat, nearest, solver.neighbors, solver.neighbor_counts],
                outputs=[th.temperature, th._compensation],
                device=self.device,
            )
        wp.launch(
            K.absorb_interface_heat,
            dim=solver.particle_count,
            inputs=[self.constants, solver.free_surface, self.interface, solver._time_step],
            outputs=[
                solver.kinds,
                th.temperature,
                th._compensation,
                self.latent,
                self.absorbed,
                solver.positions,
                solver.velocities,
                self.evaporated,
            ],
            device=self.device,
        )
        if self._mirrors is not None:
            ghosts, sources = self._mirrors
            wp.launch(
                K.mirror_ghost_temperature,
                dim=len(ghosts),
                inputs=[ghosts, sources, solver.kinds],
                outputs=[th.temperature, th.conditions],
                device=self.device,
            )
        self.evaporated_count += int(self.evaporated.numpy().sum())

    def energy_balance(self, solver) -> dict[str, float]:
        """Sensible heat the liquid gave up since t = 0 against the latent heat taken at the interface [J].

        sensible = rho_l C_p l0^d sum_i (T_i(0) - T_i) over the scene's fluid, an evaporated particle counted at
        T_sat (it left at T_sat); latent = evaporated count x rho_l h_fg l0^d + sum of the accumulators E_i.
        """
        c = self.constants
        kinds = solver.kinds.numpy()
        t = solver.thermal.temperature.numpy().astype(np.float64)
        t = np.where(kinds == INACTIVE, c.saturation_temperature, t)
        sensible = self.initial_heat - c.heat_capacity * float(t[self.initial_fluid].sum())
        latent = self.evaporated_count * c.latent_capacity + float(self.latent.numpy().astype(np.float64).sum())
        return {
            "sensible": sensible,
            "latent": latent,
            "relative_error": (latent - sensible) / sensible if sensible else 0.0,
            "evaporated": self.evaporated_count,
        }


# -- the 1D Stefan problem (issue 9, item 4) --------------------------------------------------------------
def stefan_lambda(stefan_number: float) -> float:
    """lambda of the one-phase Stefan problem of a vapour at T_sat receding into a superheated liquid:
    sqrt(pi) lambda exp(lambda^2) erfc(lambda) = St, St = C_p (T_inf - T_sat) / h_fg (0 < St < 1).

    Derivation (Carslaw & Jaeger 1959, section 11.2, the growth of a phase at its transition temperature into
    a phase beyond it): liquid in x > s(t), T(x, 0) = T_inf, T(s, t) = T_sat, rho h_fg ds/dt = k dT/dx at s.
    T = T_inf - (T_inf - T_sat) erfc(x / (2 sqrt(alpha t))) / erfc(lambda) solves the heat equation; s = 2 lambda
    sqrt(alpha t) keeps T = T_sat on the front, and the Stefan condition gives the equation above. At St >= 1
    the liquid's sensible heat would evaporate more than itself: no similarity solution (lambda -> inf).
    """
    from scipy.optimize import brentq
    from scipy.special import erfcx

    _check_range("stefan_number", stefan_number, 0.0, 1.0, open_lo=True)
    if stefan_number >= 1.0:
        raise ParameterError(f"stefan_number = {stefan_number!r}: must be < 1 (no similarity solution beyond)")
    # erfcx(l) = exp(l^2) erfc(l): no overflow at large lambda
    return float(brentq(lambda lam: math.sqrt(math.pi) * lam * erfcx(lam) - stefan_number, 1e-12, 1e6))


def stefan_front(t, lam: float, alpha: float):
    """s(t) = 2 lambda sqrt(alpha t) [m]: depth of liquid evaporated by time t [s]."""
    return 2.0 * lam * np.sqrt(alpha * np.asarray(t, dtype=np.float64))


def stefan_temperature(x, t: float, lam: float, alpha: float, t_inf: float, t_sat: float):
    """T(x, t) [K] of the Stefan problem, x [m] the depth below the initial surface (liquid where x > s(t))."""
    from scipy.special import erfc

    eta = np.asarray(x, dtype=np.float64) / (2.0 * math.sqrt(alpha * t))
    return np.where(eta >= lam, t_inf - (t_inf - t_sat) * erfc(eta) / erfc(lam), t_sat)


@dataclass(frozen=True, kw_only=True)
class StefanOptions:
    """A liquid column on an adiabatic bottom wall, evaporating at its free top into vapour at T_sat [m, K]."""

    height: float = 0.008
    """Column height (deep enough that the cooled layer never reaches the bottom: semi-infinite)."""
    columns: int = 4
    """Particle columns across; the side walls are symmetry planes of T (mirrors), so any count >= the wall
    layers gives the same 1D field."""
    superheat: float = 400.0
    """T_inf - T_sat of the liquid at t = 0 [K]; Stefan number St = C_p superheat / h_fg (< 1)."""

    def validate(self, params: MPSParams) -> None:
        l0 = params.particle_spacing
        if params.dim != 2:
            raise ParameterError(f"dim = {params.dim!r}: the Stefan column is 2D (a 1D problem across columns)")
        _check_range("height", self.height, 0.0, 100.0, open_lo=True)
        if self.height < 10 * l0:
            raise ParameterError(f"height = {self.height!r}: must be >= 10 particle spacings ({10 * l0:g} m)")
        layers = int(math.ceil(params.radius_laplacian))
        _check_range("columns", self.columns, layers, 10**4)
        _check_range("superheat", self.superheat, 0.0, 1.0e4, open_lo=True)
        st = params.specific_heat * self.superheat / params.latent_heat
        if st >= 1.0:
            raise ParameterError(
                f"superheat = {self.superheat!r}: Stefan number C_p superheat / h_fg = {st:.3g} must be < 1"
            )


def stefan_column(params: MPSParams, options: StefanOptions):
    """The 1D Stefan problem as a 2D scene: `columns` x rows of liquid at T_sat + superheat on an adiabatic bottom,
    free top (P = 0, T_sat), side walls whose temperatures mirror the liquid (symmetry planes); no gravity or
    viscosity (the liquid stays at rest: the problem is pure conduction with a receding front).

    scene.info: "surface" (the initial free surface y = rows l0, half a spacing above the top row, as walls
    sit half a spacing beyond the fluid), "columns", "stefan_number", "t_inf".
    """
    from .scenes import DUMMY, FLUID, WALL, Scene
    from .thermal import THERMAL_CONDITIONS

    options.validate(params)
    l0 = params.particle_spacing
    layers = int(math.ceil(max(params.radius_number_density, params.radius_gradient, params.radius_laplacian)))
    m = options.columns
    rows = int(round(options.height / l0))
    ix, iy = np.meshgrid(np.arange(m), np.arange(rows), indexing="ij")
    fluid = np.stack([(ix.ravel() + 0.5) * l0, (iy.ravel() + 0.5) * l0], axis=1)
    # side walls: `layers` columns each side, from the bottom wall's depth to `layers` rows above the surface;
    # a side particle beside liquid row j mirrors the liquid particle of that row in the column it faces
    sides, sources, side_kinds = [], [], []
    for side in (-1, 1):
        for k in range(layers):
            col = -1 - k if side < 0 else m + k
            mirrored = k if side < 0 else m - 1 - k
            for j in range(-layers, rows + layers):
                sides.append(((col + 0.5) * l0, (j + 0.5) * l0))
                sources.append(mirrored * rows + j if 0 <= j < rows else -1)
                side_kinds.append(WALL if max(k + 1, -j) == 1 else DUMMY)  # Chebyshev layer 1 = wall
    sides, sources = np.array(sides), np.array(sources)
    bx, by = np.meshgrid(np.arange(m), -(np.arange(layers) + 1), indexing="ij")
    bottom = np.stack([(bx.ravel() + 0.5) * l0, (by.ravel() + 0.5) * l0], axis=1)
    bottom_kinds = np.where(by.ravel() == -1, WALL, DUMMY)
    pos2 = np.concatenate([fluid, bottom, sides])
    kinds = np.concatenate([np.full(len(fluid), FLUID), bottom_kinds, side_kinds]).astype(np.int8)
    positions = np.zeros((len(pos2), 3), np.float32)
    positions[:, :2] = pos2
    t_sat = params.saturation_temperature
    t_inf = t_sat + options.superheat
    temperature = np.full(len(kinds), t_inf, np.float32)
    conditions = np.full(len(kinds), THERMAL_CONDITIONS["adiabatic"], np.int8)
    conditions[kinds == FLUID] = THERMAL_CONDITIONS["free"]
    first_side = len(fluid) + len(bottom)
    mirrored = sources >= 0
    ghosts = first_side + np.flatnonzero(mirrored)
    conditions[ghosts] = THERMAL_CONDITIONS["fixed"]  # carry the mirrored liquid's T (updated every step)
    margin = (layers + 2) * l0
    lower = np.array([-margin - layers * l0, -margin - layers * l0, -l0])
    upper = np.array([(m + layers) * l0 + margin, rows * l0 + margin + layers * l0, l0])
    return Scene(
        name="stefan_column",
        dim=2,
        positions=positions,
        velocities=np.zeros_like(positions),
        kinds=kinds,
        domain_lower=lower,
        domain_upper=upper,
        physics=frozenset({"temperature", "phase_change"}),
        options=options,
        info={
            "wall_layers": layers,
            "surface": float(rows * l0),
            "rows": rows,
            "columns": m,
            "stefan_number": params.specific_heat * options.superheat / params.latent_heat,
            "t_inf": t_inf,
        },
        temperature=temperature,
        thermal_conditions=conditions,
        phase_change=PhaseChange(mirrors=(ghosts, sources[mirrored])),
    )


@dataclass
class StefanRun:
    """Histories of a Stefan-column run (run_stefan) [s, m, K]."""

    times: np.ndarray
    front_energy: np.ndarray
    """Evaporated depth from the latent heat taken, (count rho h_fg l0^2 + sum E_i) / (rho h_fg W): the front with
    the partly evaporated top row counted by its fraction."""
    front_rows: np.ndarray
    """Evaporated depth in whole rows, count l0 / columns: the front quantised by l0."""
    energy_error: np.ndarray
    """(latent - sensible) / sensible of PhaseChangeStage.energy_balance."""
    exact_front: np.ndarray
    depth: np.ndarray
    """Final depth below the initial surface of every liquid particle [m]."""
    temperature: np.ndarray
    """Final temperature of those particles [K]."""
    exact_temperature: np.ndarray
    stefan_lambda: float
    diffusivity: float
    spacing: float


def stefan_params(spacing: float = 1.0e-4, **changes) -> MPSParams:
    """Water at 1 atm, 100 C (density, C_p, k; issue 9) for the Stefan column; no time step cap but conduction's."""
    base = dict(
        particle_spacing=spacing,
        density=958.0,
        specific_heat=4216.0,
        thermal_conductivity=0.679,
        time_step_max=1.0,
    )
    return MPSParams(**{**base, **changes})


def run_stefan(params: MPSParams, options: StefanOptions, *, end_time: float, samples: int = 50, device="cpu"):
    """Run the Stefan column to end_time [s], sampling the fronts `samples` times; returns a StefanRun."""
    from .solver import MPSSolver
    from .thermal import thermal_diffusivity

    scene = stefan_column(params, options)
    solver = MPSSolver(scene, params, device=device)
    l0 = params.particle_spacing
    m = scene.info["columns"]
    lam = stefan_lambda(scene.info["stefan_number"])
    alpha = thermal_diffusivity(params)
    capacity = solver.phase_change.constants.latent_capacity
    times, fe, fr, err = [], [], [], []
    for target in np.linspace(end_time / samples, end_time, samples):
        solver.advance_to(float(target))
        eb = solver.phase_change.energy_balance(solver)
        times.append(solver.time)
        fe.append(eb["latent"] / capacity * l0 / m)
        fr.append(eb["evaporated"] * l0 / m)
        err.append(eb["relative_error"])
    snap = solver.snapshot()
    fluid = snap["kinds"] == 0
    depth = scene.info["surface"] - snap["positions"][fluid, 1].astype(np.float64)
    t_end = solver.time
    exact_t = stefan_temperature(depth, t_end, lam, alpha, scene.info["t_inf"], params.saturation_temperature)
    times = np.array(times)
    return StefanRun(
        times=times,
        front_energy=np.array(fe),
        front_rows=np.array(fr),
        energy_error=np.array(err),
        exact_front=stefan_front(times, lam, alpha),
        depth=depth,
        temperature=snap["temperature"][fluid].astype(np.float64),
        exact_temperature=exact_t,
        stefan_lambda=lam,
        diffusivity=alpha,
        spacing=l0,
    )
