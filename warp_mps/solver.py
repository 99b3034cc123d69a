"""The semi-implicit MPS step (paper 2.4, Fig. 4) as a pipeline of named stages on one Warp device."""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from . import kernels as K
from .checks import capillary_time_step_limit, validate_run, viscous_time_step_limit
from .params import LatticeConstants, MPSParams, lattice_constants
from .pcg import JacobiPCG
from .pressure_options import make_quiet_constants, quiet_assembly
from .scenes import Scene

__all__ = ["MPSSolver", "StepStats", "SimulationDiverged"]

log = logging.getLogger(__name__)


class SimulationDiverged(RuntimeError):
    """The run produced NaN/inf, lost fluid from the domain, exceeded the speed bound or the CG cap."""

    def __init__(self, step: int, time: float, cause: str):
        super().__init__(f"simulation diverged at step {step}, t = {time:.6g} s: {cause}")
        self.step, self.time, self.cause = step, time, cause


@dataclass
class StepStats:
    """What one step did."""

    step: int
    time: float
    """Simulated time after the step [s]."""
    dt: float
    """[s]"""
    cg_iterations: int
    cg_relative_residual: float
    cg_converged: bool
    max_speed: float
    """Largest fluid speed after the step [m/s]."""


def local_origin(lower, upper) -> np.ndarray:
    """Origin [m] (float64) the device positions are taken from. 0 for a scene whose centre lies within 8 of
    its sizes from 0 (as all built-in scenes: the device arrays hold the scene's own coordinates); else the
    domain's lower corner rounded to whole metres, so a scene moved by whole metres sees the same float32
    offsets on the device and runs the same, bit for bit."""
    lower, upper = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
    if np.abs(0.5 * (lower + upper)).max() <= 8.0 * float(np.max(upper - lower)):
        return np.zeros(3)
    return np.round(lower) + 0.0  # + 0.0: no -0.0


class MPSSolver:
    """Advance a scene with the MPS method on `device` ('cpu', 'cuda:0', ... or None for Warp's default)."""

    def __init__(self, scene: Scene, params: MPSParams, *, device: str | None = None):
        if scene.dim != params.dim:
            raise ValueError(f"scene dim {scene.dim} != params.dim {params.dim}")
        self.scene = scene
        self.params = params
        self.device = wp.get_device(device)
        self.lattice: LatticeConstants = lattice_constants(params)
        validate_run(scene, params, self.lattice, with_viscosity="viscosity" in scene.physics)  # before any kernel
        self._validate_issue7(scene, params)
        self.constants = self._make_constants()
        self.time = 0.0
        self.step_index = 0
        self._last_max_speed = 0.0
        self.cg_unconverged_steps = 0

        d = self.device
        positions, velocities, kinds = scene.positions, scene.velocities, scene.kinds
        self._inflow = None
        if scene.inflow is not None:  # issue 7: the scene's particles plus free slots, allocated once
            from .inflow import extend_capacity

            positions, velocities, kinds, park_origin, park_pitch = extend_capacity(scene, params)
        n = len(kinds)
        self.particle_count = n
        # Device positions are relative to self.origin (float64, host): a scene far from 0 keeps float32's
        # resolution of its own size (a step's g dt^2 ~ 1e-5 m is below the float32 spacing at 1000 m).
        self.origin = local_origin(scene.domain_lower, scene.domain_upper)
        self.positions = wp.array(self._to_local(positions), dtype=wp.vec3, device=d)
        self.velocities = wp.array(velocities, dtype=wp.vec3, device=d)
        self.kinds = wp.array(kinds, dtype=wp.int8, device=d)
        self.ids = np.arange(n, dtype=np.int64)
        if scene.inflow is not None:
            from .inflow import InflowOutflowStage

            self._inflow = InflowOutflowStage(
                scene, particle_count=n, origin=park_origin, pitch=park_pitch, shift=self.origin, device=d
            )
        self.pressure = wp.zeros(n, dtype=float, device=d)
        self.number_density = wp.zeros(n, dtype=float, device=d)
        self.free_surface = wp.zeros(n, dtype=wp.uint8, device=d)
        self.positions_star = wp.zeros_like(self.positions)
        self.velocities_star = wp.zeros_like(self.velocities)
        if params.collision:
            self._collision_positions = wp.zeros_like(self.positions)
            self._collision_velocities = wp.zeros_like(self.velocities)

        # Neighbour list sized from the lattice count, with room for compression near walls and impacts.
        self.max_neighbors = int(math.ceil(self.lattice.neighbor_count_search * params.neighbor_capacity_factor))
        self.search_radius = params.search_radius_ratio * params.particle_spacing
        # slot-major [slot, particle] like the matrix: coalesced reads on a GPU (docs/benchmarks.md, layout study)
        self.neighbors = wp.zeros((self.max_neighbors, n), dtype=wp.int32, device=d)
        self.neighbor_counts = wp.zeros(n, dtype=wp.int32, device=d)
        self.grid = wp.HashGrid(*self._grid_dims(), device=d)

        # Pressure system (eq. 10): compact rows (unknown neighbours inside r_e), at most the list's slots.
        # slot-major [slot, row] (kernels.pressure): coalesced mat-vec reads on a GPU
        self.matrix_columns = wp.zeros((self.max_neighbors, n), dtype=wp.int32, device=d)
        self.matrix_counts = wp.zeros(n, dtype=wp.int32, device=d)
        self.off_diagonal = wp.zeros((self.max_neighbors, n), dtype=float, device=d)
        self.diagonal = wp.zeros(n, dtype=float, device=d)
        self.inv_diagonal = wp.zeros(n, dtype=float, device=d)
        self.rhs = wp.zeros(n, dtype=float, device=d)
        graph = params.cg_graph
        if graph == "auto":
            graph = "batch"  # "while" falls back to it on CUDA (warp_mps.pcg), and is no faster on the CPU
        cg_dtype = wp.float64 if params.cg_precision == "float64" else wp.float32
        self.multigrid = None  # issue 5: the multigrid preconditioner, only when params ask for it
        if params.pressure_preconditioner == "multigrid":
            self.multigrid = self.make_multigrid(params, dtype=cg_dtype)
        self.pcg = JacobiPCG(n, device=d, graph=graph, dtype=cg_dtype, preconditioner=self.multigrid)

        # [0] dt [s], [1] 1/dt^2: read by the kernels on the device, so the captured stage graphs replay each step's dt
        self._time_step = wp.zeros(2, dtype=float, device=d)
        self._time_step_host = wp.zeros(2, dtype=float, device="cpu", pinned=d.is_cuda)
        self._stage_graphs: dict[str, object] | None = {} if params.stage_graphs else None
        # Quiet-pressure options (issue 8): constants and arrays only for the options that are on.
        self._quiet_assembly = quiet_assembly(params)
        self._quiet = None
        if self._quiet_assembly or params.cmps_gradient or params.particle_shifting > 0.0:
            self._quiet = make_quiet_constants(params, self.lattice)
        if params.cmps_gradient:
            self._minimum_pressure = wp.zeros(n, dtype=float, device=d)
        if params.particle_shifting > 0.0:
            self._shift = wp.zeros_like(self.positions)
        if params.velocity_filter > 0.0:  # S, L u and (order 2) L (L u)
            self._filter_sums = wp.zeros(n, dtype=float, device=d)
            self._filter_laplacians = [wp.zeros_like(self.velocities) for _ in range(params.velocity_filter_order)]
        if params.pressure_source == "ecs":  # n^k, (Dn/Dt)^k of the error-compensating terms
            self._density_k = wp.zeros(n, dtype=float, device=d)
            self._rate_k = wp.zeros(n, dtype=float, device=d)

        # Health counters: [0] non-finite values, [1] fluid outside the domain; overflow: neighbour-list overflow.
        self._max_speed = wp.zeros(1, dtype=float, device=d)
        self._counters = wp.zeros(2, dtype=wp.int32, device=d)
        self._overflow = wp.zeros(1, dtype=wp.int32, device=d)
        if scene.wall_motion is not None:
            self._init_wall_motion()
        # Pressure reference for a fluid with no free surface (kernels/dirichlet.py): the highest wall particle
        # (fixed, at the lid of a closed box, so P >= 0 below it), else the highest fluid particle.
        solved = scene.kinds == 1 if np.any(scene.kinds == 1) else scene.kinds == 0  # 1 wall, 0 fluid
        candidates = np.flatnonzero(solved)
        self.pressure_reference = int(candidates[np.argmax(scene.positions[candidates, 1])])
        self._dirichlet_count = wp.zeros(1, dtype=wp.int32, device=d)
        # Non-zero Dirichlet values at free-surface rows (gas pressure, capillary jump; issue 9): allocated by the
        # first add_surface_pressure_source, so scenes without them launch nothing new.
        self.surface_pressure: wp.array | None = None
        self._surface_pressure_sources: list = []
        # Issue 7 stages, built only when the scene declares them: temperature (eq. 3) and MPS-MAFL.
        self.thermal = None
        if "temperature" in scene.physics:
            from .thermal import ThermalField

            self.thermal = ThermalField(
                scene.temperature,
                scene.kinds,
                params=params,
                lattice=self.lattice,
                conditions=scene.thermal_conditions,
                device=d,
            )
        self.thermal_band = None  # issue 9: points concentrated in the wall's boundary layer (MPS-MAFL)
        if scene.thermal_band is not None:
            from .thermal_band import ThermalBand

            self.thermal_band = ThermalBand(self, scene.thermal_band)
        self._wall_depth = None
        if params.no_slip_wall == "linear":
            depth = np.zeros(n, np.float32)
            depth[: scene.particle_count] = scene.wall_depth
            self._wall_depth = wp.array(depth, dtype=float, device=d)
        self.mafl = None
        if scene.relocation is not None:
            from .mafl import MAFLConvection, relocation_fraction

            self.mafl = MAFLConvection(n, params=params, device=d)
            self._relocation_fraction = relocation_fraction(scene.relocation, params)
            self._positions_previous = wp.zeros_like(self.positions)
        # Issue 9: surface tension sigma kappa at the free-surface rows (warp_mps.surface_tension), only when on.
        self.surface_tension = None
        self._potential_tension = None  # the same stage when it is the pair potential (Kondo et al. 2007)
        if params.surface_tension > 0.0 and params.surface_tension_model == "potential":
            from .potential_tension import PotentialTensionStage

            self.surface_tension = self._potential_tension = PotentialTensionStage(self)
        elif params.surface_tension > 0.0:
            from .surface_tension import SurfaceTensionStage

            self.surface_tension = SurfaceTensionStage(self)
            if params.potential_share > 0.0:  # the hybrid: the potential's pull at the particle scale too
                from .potential_tension import PotentialTensionStage

                self._potential_tension = PotentialTensionStage(self)
        self.phase_change = None  # issue 9: evaporation at the free surface (warp_mps.phase_change)
        if "phase_change" in scene.physics:
            from .phase_change import PhaseChangeStage

            self.phase_change = PhaseChangeStage(scene, params, thermal=self.thermal, shift=self.origin, device=d)
        self.bubbles = None  # issue 9: vapour bubbles, their pressure on the free-surface rows (warp_mps.bubbles)
        if "bubbles" in scene.physics:
            from .bubbles import VapourBubbles

            self.bubbles = VapourBubbles(self, scene.bubbles)
        self._lower = wp.vec3(*self._to_local(scene.domain_lower))
        self._upper = wp.vec3(*self._to_local(scene.domain_upper))
        log.info(
            "MPS solver: %d particles (%d fluid), %dD, device %s, n0 = %.4f, lambda = %.4f l0^2, %d neighbour slots",
            n,
            scene.fluid_count,
            params.dim,
            d,
            self.lattice.n0_number_density,
            self.lattice.lambda_laplacian / params.particle_spacing**2,
            self.max_neighbors,
        )

    # -- set-up ---------------------------------------------------------------------------------------
    @staticmethod
    def _validate_issue7(scene: Scene, params: MPSParams) -> None:
        """Temperature input and the explicit conduction limit, refused before any kernel (DESIGN.md, Errors)."""
        from .mafl import check_relocation
        from .params import ParameterError

        check_relocation(scene.relocation)
        if params.no_slip_wall == "linear":
            depth = None if scene.wall_depth is None else np.asarray(scene.wall_depth)
            if depth is None or depth.shape != (scene.particle_count,) or not np.all(np.isfinite(depth) & (depth >= 0)):
                raise ParameterError(
                    "no_slip_wall = 'linear': needs scene.wall_depth, (N,) finite depths >= 0 [m] (the channel scene "
                    "has them)"
                )
        if scene.relocation is not None:
            # The MAFL fit reaches 2 ds + R from a point at r_L (kernels.mafl); the list, built at r^n, holds
            # every pair within the search radius less the 2 C l0 two points may close in by in one step.
            reach = 2.0 * params.mafl_grid_spacing + params.mafl_interpolation_radius
            room = params.search_radius_ratio - 2.0 * params.courant
            if reach > room:
                raise ParameterError(
                    f"mafl_interpolation_radius = {params.mafl_interpolation_radius!r}: 2 mafl_grid_spacing + "
                    f"mafl_interpolation_radius = {reach:g} l0 must be <= {room:g} l0, the neighbour list's reach "
                    "(search radius less 2 courant; raise neighbor_skin)"
                )
        if "temperature" not in scene.physics:
            return
        from .thermal import check_temperature, thermal_time_step_limit

        if scene.inflow is not None:
            raise ParameterError(
                "scene.inflow with 'temperature': not supported yet (the created particles would need an inflow "
                "temperature and the field the capacity's slots)"
            )

        if scene.temperature is None:
            raise ParameterError("scene.temperature = None: a scene declaring 'temperature' needs (N,) values [K]")
        check_temperature(scene.temperature, scene.thermal_conditions, scene.kinds)
        limit = thermal_time_step_limit(params, lattice_constants(params))
        if params.fixed_time_step > limit:
            raise ParameterError(
                f"fixed_time_step = {params.fixed_time_step!r}: must be <= {limit:.4g} s, the explicit conduction "
                "limit min(0.2 l0^2, lambda / (4 d)) / alpha of eq. 3 (warp_mps.thermal)"
            )

    def _make_constants(self) -> K.MPSConstants:
        p, lat = self.params, self.lattice
        l0 = p.particle_spacing
        c = K.MPSConstants()
        c.dim = p.dim
        c.particle_spacing = l0
        c.radius_number_density = p.radius_number_density * l0
        c.radius_gradient = p.radius_gradient * l0
        c.radius_laplacian = p.radius_laplacian * l0
        c.n0_number_density = lat.n0_number_density
        c.n0_gradient = lat.n0_gradient
        c.n0_laplacian = lat.n0_laplacian
        c.lambda_laplacian = lat.lambda_laplacian
        c.density = p.density
        c.kinematic_viscosity = p.kinematic_viscosity
        c.gravity = wp.vec3(0.0, -p.gravity if "gravity" in self.scene.physics else 0.0, 0.0)
        c.surface_threshold = p.surface_threshold
        c.relaxation = p.relaxation
        c.compressibility = p.compressibility
        c.minimum_pressure_gradient = int(p.minimum_pressure_gradient)
        c.clamp_negative_pressure = int(p.clamp_negative_pressure)
        c.viscosity_enabled = int("viscosity" in self.scene.physics and p.kinematic_viscosity > 0.0)
        return c

    def _init_wall_motion(self) -> None:
        from .wavemaker import WAVEMAKER_TYPES

        m = self.scene.wall_motion
        c = K.WavemakerConstants()
        c.kind = WAVEMAKER_TYPES[m.kind]
        c.height, c.omega, c.wavenumber = m.height, m.omega, m.wavenumber
        c.depth, c.stroke, c.ramp_time = m.depth, m.stroke, m.ramp_time
        self._wavemaker = c
        idx = self.scene.moving_indices.astype(np.int32)
        self._moving = wp.array(idx, dtype=wp.int32, device=self.device)
        self._moving_rest = wp.array(self._to_local(self.scene.positions[idx]), dtype=wp.vec3, device=self.device)

    def _move_walls(self, t: float) -> None:
        """Boundary stage: prescribed wall positions and velocities at time t (kernels.wall_motion)."""
        wp.launch(
            K.apply_wall_motion,
            dim=len(self._moving),
            inputs=[self._wavemaker, self._moving, self._moving_rest, t],
            outputs=[self.positions, self.velocities],
            device=self.device,
        )

    def _grid_dims(self) -> tuple[int, int, int]:
        extent = self.scene.positions.max(axis=0) - self.scene.positions.min(axis=0)
        cells = np.ceil(extent / self.search_radius).astype(int) + 1
        cap = 256 if self.params.dim == 2 else 128
        dims = [int(min(max(c, 3), cap)) for c in cells]
        if self.params.dim == 2:
            dims[2] = 1  # z = 0: one layer of cells, none visited twice
        return tuple(dims)

    # -- the step -------------------------------------------------------------------------------------
    def next_time_step(self) -> float:
        """dt from the Courant condition on the last step's largest speed, capped by time_step_max and the
        explicit viscosity limit (warp_mps.checks.viscous_time_step_limit) [s].

        A fixed_time_step is used as given (MPSSolver refused one beyond the viscosity limit at set-up); a
        fixed step whose Courant number dt max|u| / l0 exceeds neighbor_skin / 2 would move particles past
        the neighbour list's skin, so the run stops there with SimulationDiverged instead of going on wrong.
        """
        p = self.params
        if p.fixed_time_step > 0.0:
            dt = p.fixed_time_step
            courant = dt * self._last_max_speed / p.particle_spacing
            if courant > 0.5 * p.neighbor_skin:
                raise SimulationDiverged(
                    self.step_index,
                    self.time,
                    f"fixed_time_step = {dt:g} s at fluid speed {self._last_max_speed:.4g} m/s is Courant number "
                    f"{courant:.3g} > neighbor_skin / 2 = {0.5 * p.neighbor_skin:g} (use a smaller fixed step, "
                    "or fixed_time_step = 0 for the adaptive Courant step)",
                )
            return dt
        dt = p.time_step_max
        if self._last_max_speed > 0.0:
            dt = min(dt, p.courant * p.particle_spacing / self._last_max_speed)
        if "gravity" in self.scene.physics and p.gravity > 0.0:
            # From rest the speed bound above is void: g dt^2 <= C l0 keeps the first steps' fall under C l0
            # (never binding at the defaults: 8.6 ms > time_step_max = 1 ms).
            dt = min(dt, math.sqrt(p.courant * p.particle_spacing / p.gravity))
        if "viscosity" in self.scene.physics:
            dt = min(dt, viscous_time_step_limit(p, self.lattice))
        if self.thermal is not None:
            dt = min(dt, self.thermal.time_step_limit)
        if self.thermal_band is not None:
            dt = min(dt, self.thermal_band.time_step_limit)
        if self.surface_tension is not None:
            dt = min(dt, capillary_time_step_limit(p))  # issue 9: capillary waves (Brackbill 1992)
        return dt

    def advance_to(self, target_time: float, on_step=None) -> StepStats | None:
        """Step until `target_time` [s], shortening the steps evenly so the last one lands on it exactly,
        never with a sliver of a step (a tiny dt would inflate the 1/dt^2 source of eq. 10 and the velocity
        correction). Calls on_step(stats) after each step; returns the last step's stats."""
        stats = None
        while target_time - self.time > 1e-12 * max(target_time, 1.0):
            remaining = target_time - self.time
            dt = self.next_time_step()
            stats = self.step(remaining / math.ceil(remaining / dt - 1e-9))
            if on_step:
                on_step(stats)
        if abs(target_time - self.time) <= 1e-9 * max(target_time, 1.0):
            self.time = target_time  # drop the round-off accumulated over the steps
        return stats

    def step(self, dt: float | None = None) -> StepStats:
        """Advance one step of the semi-implicit algorithm (Fig. 4); raise SimulationDiverged on failure."""
        dt = self.next_time_step() if dt is None else dt
        if self.scene.wall_motion is not None:
            self._move_walls(self.time + dt)  # walls at t^{n+1}: the pressure solve sees where they will be
        if self._inflow is not None:
            # outflow removal, inflow buffer to t^{n+1} (issue 7): launched directly, before the grid is built
            self._inflow.advance(self.kinds, self.positions, self.velocities, dt)
        if self.mafl is not None:
            wp.copy(self._positions_previous, self.positions)  # r^n, the Eulerian relocation target
        self._set_time_step(dt)
        self.grid.build(self.positions, self.search_radius)  # outside the graphs: it may reallocate
        self._run_stages("before the solve", self._stages_before_solve)
        if self.thermal is not None:
            self._conduct_heat(dt)  # eq. 3 at r^n (positions are r^n until the correction): T^{n+1}, issue 7
        iterations, residual, converged = self._solve_pressure()  # Jacobi PCG on the device
        self._run_stages("after the solve", self._stages_after_solve)
        if self.mafl is not None:
            self._relocate_and_convect()  # MPS-MAFL: relocation, MAFL convection of u (and T) (paper section 3)
            self._reduce_health()  # on the relocated state
        if self.thermal_band is not None:
            # the boundary layer on the band's finer points (issue 9), with the corrected u^{n+1} at r^{n+1}: u*
            # (before eq. 6) carries g dt and the viscous predictor that the pressure takes out again
            self.thermal_band.apply(self, dt)
        if self.phase_change is not None:
            self.phase_change.apply(self)  # interface at T_sat, latent heat, evaporation (issue 9)
        self.time += dt
        self.step_index += 1
        max_speed = self._check_health(converged)
        return StepStats(self.step_index, self.time, dt, iterations, residual, converged, max_speed)

    def _stages_before_solve(self) -> None:
        self._list_neighbors()
        self._apply_explicit_forces()  # viscosity + gravity -> u*, r* (eq. 2 without pressure)
        if self._potential_tension is not None:
            self._potential_tension.apply()  # pair-potential surface tension into u*, r* (issue 9)
        if self.params.collision:
            self._apply_collisions()  # short-range inelastic pairs (textbook; optional)
        self._compute_number_density()  # n* at r* (eq. 5)
        self._detect_free_surface()  # n* < beta n0 -> P = 0 (eq. 11)
        if self.surface_tension is not None:
            self.surface_tension.detect_interface()  # normals, outermost particles (optionally surface rows; issue 9)
        if self.surface_pressure is not None:
            self._fill_surface_pressure()  # P = s_i there instead (gas pressure, sigma kappa; issue 9)
        self._assemble_pressure()  # eq. 10 with the Laplacian model

    def _stages_after_solve(self) -> None:
        self._store_pressure()
        self._correct()  # pressure gradient (eq. 6) -> u, r at n+1
        if self.params.velocity_filter > 0.0:
            self._filter_grid_velocity()  # damps the column-alternating mode (optional, session 8)
        if self.params.particle_shifting > 0.0:
            self._shift_particles()  # Fickian shifting (Lind et al. 2012; optional, issue 8)
        if self.surface_tension is not None and self.params.interface_shifting > 0.0:
            self.surface_tension.shift()  # surface-aware shifting (Lind et al. 2012; issue 9, session 4)
        if self.mafl is None:  # with MAFL the health is reduced after the relocation (step), not twice
            self._reduce_health()

    def _run_stages(self, name: str, stages) -> None:
        """The fixed-shape stages as one captured graph, replayed every step (params.stage_graphs), or launched."""
        if self._stage_graphs is None:
            stages()
            return
        graph = self._stage_graphs.get(name)
        if graph is None:
            with wp.ScopedCapture(device=self.device, force_module_load=True) as capture:
                stages()
            graph = self._stage_graphs[name] = capture.graph
        wp.capture_launch(graph)

    def _set_time_step(self, dt: float) -> None:
        """dt [s] and 1/dt^2 into the device array every dt-dependent stage reads (set once per step)."""
        host = self._time_step_host.numpy()
        host[0], host[1] = dt, 1.0 / (dt * dt)  # float32 of the float64 values, as a float kernel argument was
        wp.copy(self._time_step, self._time_step_host)

    def _build_neighbors(self) -> None:
        self.grid.build(self.positions, self.search_radius)
        self._list_neighbors()

    def _list_neighbors(self) -> None:
        self._overflow.zero_()
        wp.launch(
            K.build_neighbor_list,
            dim=self.particle_count,
            inputs=[self.grid.id, self.positions, self.search_radius, self.max_neighbors],
            outputs=[self.neighbors, self.neighbor_counts, self._overflow],
            device=self.device,
        )

    def _conduct_heat(self, dt: float) -> None:
        self.thermal.conduct(self.positions, self.neighbors, self.neighbor_counts, dt)

    def _apply_explicit_forces(self) -> None:
        if self._wall_depth is not None:
            wp.launch(
                K.apply_viscosity_and_gravity_linear_wall,
                dim=self.particle_count,
                inputs=[
                    self.constants,
                    self.positions,
                    self.velocities,
                    self.kinds,
                    self._wall_depth,
                    self.neighbors,
                    self.neighbor_counts,
                    self._time_step,
                ],
                outputs=[self.positions_star, self.velocities_star],
                device=self.device,
            )
            return
        wp.launch(
            K.apply_viscosity_and_gravity,
            dim=self.particle_count,
            inputs=[
                self.constants,
                self.positions,
                self.velocities,
                self.kinds,
                self.neighbors,
                self.neighbor_counts,
                self._time_step,
            ],
            outputs=[self.positions_star, self.velocities_star],
            device=self.device,
        )

    def _apply_collisions(self) -> None:
        # Gather from a copy of u*, r* so every thread sees the velocities before the stage.
        wp.copy(self._collision_positions, self.positions_star)
        wp.copy(self._collision_velocities, self.velocities_star)
        l0 = self.params.particle_spacing
        wp.launch(
            K.apply_collisions,
            dim=self.particle_count,
            inputs=[
                self._collision_positions,
                self._collision_velocities,
                self.kinds,
                self.neighbors,
                self.neighbor_counts,
                self.params.collision_distance * l0,
                self.params.restitution,
                self._time_step,
            ],
            outputs=[self.positions_star, self.velocities_star],
            device=self.device,
        )

    def _compute_number_density(self) -> None:
        wp.launch(
            K.compute_number_density,
            dim=self.particle_count,
            inputs=[self.positions_star, self.neighbors, self.neighbor_counts, self.constants.radius_number_density],
            outputs=[self.number_density],
            device=self.device,
        )

    def _detect_free_surface(self) -> None:
        wp.launch(
            K.detect_free_surface,
            dim=self.particle_count,
            inputs=[self.constants, self.kinds, self.number_density],
            outputs=[self.free_surface],
            device=self.device,
        )
        self._dirichlet_count.zero_()
        wp.launch(
            K.count_dirichlet_rows,
            dim=self.particle_count,
            inputs=[self.kinds, self.free_surface],
            outputs=[self._dirichlet_count],
            device=self.device,
        )
        wp.launch(
            K.pin_pressure_reference,
            dim=1,
            inputs=[self._dirichlet_count, self.pressure_reference],
            outputs=[self.free_surface],
            device=self.device,
        )

    def _assemble_pressure(self) -> None:
        if self._quiet_assembly:
            self._assemble_pressure_quiet()
        else:
            self._assemble_pressure_paper()
        self._initial_pressure_guess()
        if self.surface_pressure is not None:
            wp.launch(
                K.apply_surface_pressure,
                dim=self.particle_count,
                inputs=[
                    self.constants,
                    self.positions_star,
                    self.kinds,
                    self.free_surface,
                    self.neighbors,
                    self.neighbor_counts,
                    self.surface_pressure,
                ],
                outputs=[self.rhs, self.pcg.x],
                device=self.device,
            )
        if self.multigrid is not None:
            self._setup_multigrid()

    def make_multigrid(self, params: MPSParams, *, dtype=wp.float32):
        """A multigrid preconditioner (warp_mps.multigrid) for this solver's system: its cell grid is fixed over
        the scene's initial bounding box of the solved kinds (fluid and walls; r* outside is clamped to it)."""
        from .multigrid import MultigridPreconditioner

        solved = self.scene.kinds != 2  # 2 = dummy: never an unknown of eq. 10
        local = self._to_local(self.scene.positions[solved])
        multigrid = MultigridPreconditioner(
            self.particle_count,
            params=params,
            lower=local.min(axis=0),
            upper=local.max(axis=0),
            device=self.device,
            dtype=dtype,
        )
        log.info("multigrid preconditioner: %s", multigrid.describe())
        return multigrid

    def _setup_multigrid(self) -> None:
        """Aggregates at r* and the Galerkin coarse operators of this step's matrix (issue 5)."""
        self.multigrid.setup(
            self.positions_star,
            self.kinds,
            self.free_surface,
            self.matrix_columns,
            self.matrix_counts,
            self.off_diagonal,
            self.diagonal,
            self.inv_diagonal,
        )

    def add_surface_pressure_source(self, fill, *, graph_safe: bool = True) -> wp.array:
        """Register `fill()`, which ADDS its part of the free-surface rows' Dirichlet values [Pa] to
        `self.surface_pressure` every step, after free-surface detection (flags and n* at r* are current) and
        before assembly; the array is zeroed before the sources run. A source that does host work (numpy)
        passes graph_safe=False: the stage graphs are then off for this solver. Returns the array.

        The known values enter eq. 10 through kernels.pressure.apply_surface_pressure, with eq. 8's
        coefficients; the higher-order Laplacian (issue 8) would need its own and is refused.
        """
        if self.params.higher_order_laplacian:
            from .params import ParameterError

            raise ParameterError(
                "higher_order_laplacian = True: surface pressure values (issue 9) need the paper's Laplacian (eq. 8)"
            )
        if self.surface_pressure is None:
            self.surface_pressure = wp.zeros(self.particle_count, dtype=float, device=self.device)
        self._surface_pressure_sources.append(fill)
        if not graph_safe:
            self._stage_graphs = None
        elif self._stage_graphs:
            self._stage_graphs = {}  # captured without this source: capture again at the next step
        return self.surface_pressure

    def _fill_surface_pressure(self) -> None:
        self.surface_pressure.zero_()
        for fill in self._surface_pressure_sources:
            fill()

    def _initial_pressure_guess(self) -> None:
        """The CG's start: the last step's pressure on the unknowns, 0 elsewhere."""
        wp.launch(
            K.initial_pressure_guess,
            dim=self.particle_count,
            inputs=[self.kinds, self.free_surface, self.pressure],
            outputs=[self.pcg.x],
            device=self.device,
        )

    def _assemble_pressure_paper(self) -> None:
        wp.launch(
            K.assemble_pressure_system,
            dim=self.particle_count,
            inputs=[
                self.constants,
                self.positions_star,
                self.kinds,
                self.free_surface,
                self.number_density,
                self.neighbors,
                self.neighbor_counts,
                self._time_step,
            ],
            outputs=[
                self.matrix_columns,
                self.matrix_counts,
                self.off_diagonal,
                self.diagonal,
                self.inv_diagonal,
                self.rhs,
            ],
            device=self.device,
        )

    def _assemble_pressure_quiet(self) -> None:
        """Eq. 10 with another source and/or the higher-order Laplacian (kernels.pressure_options)."""
        density_k, rate_k = self.number_density, self.number_density  # read by ECS only
        if self.params.pressure_source == "ecs":
            # positions and velocities still hold r^n, u^n here (the correction writes them)
            density_k, rate_k = self._density_k, self._rate_k
            wp.launch(
                K.compute_number_density_and_rate,
                dim=self.particle_count,
                inputs=[self.constants, self.positions, self.velocities, self.neighbors, self.neighbor_counts],
                outputs=[density_k, rate_k],
                device=self.device,
            )
        wp.launch(
            K.assemble_pressure_system_quiet,
            dim=self.particle_count,
            inputs=[
                self.constants,
                self._quiet,
                self.positions_star,
                self.velocities_star,
                self.kinds,
                self.free_surface,
                self.number_density,
                density_k,
                rate_k,
                self.neighbors,
                self.neighbor_counts,
                self._time_step,
            ],
            outputs=[
                self.matrix_columns,
                self.matrix_counts,
                self.off_diagonal,
                self.diagonal,
                self.inv_diagonal,
                self.rhs,
            ],
            device=self.device,
        )

    def _solve_pressure(self) -> tuple[int, float, bool]:
        p = self.params
        result = self.pcg.solve(
            self.matrix_columns,
            self.matrix_counts,
            self.off_diagonal,
            self.diagonal,
            self.inv_diagonal,
            self.rhs,
            tolerance=p.cg_tolerance,
            max_iterations=p.cg_max_iterations,
            check_every=p.cg_check_every,
        )
        return result

    def _store_pressure(self) -> None:
        """P from the CG solution (cast from float64 with cg_precision = "float64"), clamped at 0 if asked."""
        if self.pcg.dtype == wp.float32:
            wp.copy(self.pressure, self.pcg.x)
        else:
            wp.launch(K.cast_values, dim=self.particle_count, inputs=[self.pcg.x, self.pressure], device=self.device)
        if self.params.clamp_negative_pressure:
            wp.launch(K.clamp_negative_pressure, dim=self.particle_count, inputs=[self.pressure], device=self.device)
        elif self.params.clamp_interior_negative_pressure:  # issue 9, session 7
            wp.launch(
                K.clamp_interior_negative_pressure,
                dim=self.particle_count,
                inputs=[self.pressure, self.free_surface],
                device=self.device,
            )

    def _correct(self) -> None:
        if self.params.cmps_gradient:
            self._correct_cmps()
            return
        kernel, surface = K.apply_pressure_gradient, []
        if self.bubbles is not None or self.surface_tension is not None:
            # eq. 6 with P_i kept at surface particles: a gas pressure (bubbles) or sigma kappa (surface tension)
            # on the Dirichlet rows (issue 9, kernels.bubbles), optionally through the corrective matrix
            kernel, surface = K.apply_pressure_gradient_gas, [self.free_surface]
        wp.launch(
            kernel,
            dim=self.particle_count,
            inputs=[
                self.constants,
                self.positions_star,
                self.velocities_star,
                self.pressure,
                self.kinds,
                *surface,
                self.neighbors,
                self.neighbor_counts,
                self._time_step,
                *([int(self.params.surface_gradient_matrix)] if surface else []),
            ],
            outputs=[self.positions, self.velocities],
            device=self.device,
        )

    def _filter_grid_velocity(self) -> None:
        """u += EPS L u (order 1) or u -= EPS L (L u) (order 2), L = kernels.filter_laplacian (velocity_filter)."""
        wp.launch(
            K.sum_fluid_weights,
            dim=self.particle_count,
            inputs=[self.constants, self.positions, self.kinds, self.neighbors, self.neighbor_counts],
            outputs=[self._filter_sums],
            device=self.device,
        )
        values = self.velocities
        for out in self._filter_laplacians:  # L u, then L of that
            wp.launch(
                K.filter_laplacian,
                dim=self.particle_count,
                inputs=[
                    self.constants,
                    self.positions,
                    values,
                    self._filter_sums,
                    self.kinds,
                    self.neighbors,
                    self.neighbor_counts,
                ],
                outputs=[out],
                device=self.device,
            )
            values = out
        sign = 1.0 if self.params.velocity_filter_order == 1 else -1.0
        wp.launch(
            K.apply_velocity_filter,
            dim=self.particle_count,
            inputs=[sign * float(self.params.velocity_filter), values, self.kinds, self._time_step],
            outputs=[self.positions, self.velocities],
            device=self.device,
        )

    def _correct_cmps(self) -> None:
        """The correction with the momentum-conserving CMPS gradient (Khayyer & Gotoh 2008)."""
        wp.launch(
            K.compute_minimum_pressure,
            dim=self.particle_count,
            inputs=[
                self.constants,
                self.positions_star,
                self.pressure,
                self.kinds,
                self.neighbors,
                self.neighbor_counts,
            ],
            outputs=[self._minimum_pressure],
            device=self.device,
        )
        wp.launch(
            K.apply_pressure_gradient_cmps,
            dim=self.particle_count,
            inputs=[
                self.constants,
                self.positions_star,
                self.velocities_star,
                self.pressure,
                self._minimum_pressure,
                self.kinds,
                self.neighbors,
                self.neighbor_counts,
                self._time_step,
            ],
            outputs=[self.positions, self.velocities],
            device=self.device,
        )

    def _shift_particles(self) -> None:
        """Fickian particle shifting on the number density (Lind et al. 2012), gathered then applied."""
        wp.launch(
            K.compute_particle_shift,
            dim=self.particle_count,
            inputs=[
                self.constants,
                self._quiet,
                self.positions,
                self.kinds,
                self.free_surface,
                self.neighbors,
                self.neighbor_counts,
            ],
            outputs=[self._shift],
            device=self.device,
        )
        wp.launch(
            K.apply_particle_shift, dim=self.particle_count, inputs=[self._shift, self.positions], device=self.device
        )

    def _relocate_and_convect(self) -> None:
        """Relocate the fluid points after the Lagrangian step (Scene.relocation) and convect every carried field
        for that relocation with MAFL (warp_mps.mafl): velocity, and temperature where the scene has it."""
        theta = self._relocation_fraction
        wp.launch(
            K.compute_relocation,
            dim=self.particle_count,
            inputs=[self.kinds, self.positions, self._positions_previous, theta],
            outputs=[self.mafl.displacement],
            device=self.device,
        )
        self.mafl.convect(
            self.positions,
            self.kinds,
            self.neighbors,
            self.neighbor_counts,
            vector=self.velocities,
            scalar=self.thermal.temperature if self.thermal is not None else None,
        )
        wp.launch(
            K.relocate_points,
            dim=self.particle_count,
            inputs=[self.kinds, self._positions_previous, self.mafl.displacement, theta],
            outputs=[self.positions],
            device=self.device,
        )

    def _reduce_health(self) -> None:
        self._max_speed.zero_()
        self._counters.zero_()
        wp.launch(
            K.reduce_step_health,
            dim=self.particle_count,
            inputs=[self.positions, self.velocities, self.pressure, self.kinds, self._lower, self._upper],
            outputs=[self._max_speed, self._counters],
            device=self.device,
        )

    def _check_health(self, cg_converged: bool) -> float:
        """One host read per step (of _reduce_health's counters): the divergence guard (DESIGN.md, Errors) and
        the next step's speed."""
        max_speed = float(self._max_speed.numpy()[0])
        nonfinite, outside = (int(v) for v in self._counters.numpy())
        overflow = int(self._overflow.numpy()[0])
        fail = None
        if self._inflow is not None and int(self._inflow.overflow.numpy()[0]):
            fail = (
                f"the inflow found no free slot (capacity {self.scene.inflow.capacity} of InflowOutflow is too small)"
            )
        elif overflow:
            fail = (
                f"a particle has {overflow} neighbours, more than the {self.max_neighbors} slots "
                f"(raise neighbor_capacity_factor from {self.params.neighbor_capacity_factor:g})"
            )
        elif nonfinite:
            fail = f"{nonfinite} fluid particles with NaN or inf position, velocity or pressure"
        elif outside:
            x = self.positions.numpy() + self.origin
            fluid = self.kinds.numpy() == 0
            bad = np.flatnonzero(fluid & np.any((x < self.scene.domain_lower) | (x > self.scene.domain_upper), axis=1))
            fail = (
                f"{outside} fluid particles left the domain [{self.scene.domain_lower.tolist()}, "
                f"{self.scene.domain_upper.tolist()}] m, e.g. id {int(self.ids[bad[0]])} at {x[bad[0]].tolist()}"
            )
        elif max_speed > self.params.max_speed:
            fail = f"fluid speed {max_speed:.4g} m/s exceeds max_speed = {self.params.max_speed:g} m/s"
        elif not cg_converged and self.params.cg_fail_on_cap:
            p = self.params
            last = self.pcg.last
            fail = (
                f"pressure CG did not reach tolerance {p.cg_tolerance:g} (stopped by {last.stop_reason} after "
                f"{last.iterations} of at most {p.cg_max_iterations} iterations, relative residual "
                f"{last.relative_residual:.3g}; cg_fail_on_cap = True)"
            )
        if fail:
            raise SimulationDiverged(self.step_index, self.time, fail)
        if not cg_converged:
            # cg_fail_on_cap = False: counted in StepStats, and logged at the 1st, 10th, 100th, ... such step.
            self.cg_unconverged_steps += 1
            if math.log10(self.cg_unconverged_steps).is_integer():
                log.warning(
                    "pressure CG stopped by %s after %d iterations (cap %d), tolerance %g not reached, at step %d, "
                    "t = %.6g s: %d such steps so far",
                    self.pcg.last.stop_reason,
                    self.pcg.last.iterations,
                    self.params.cg_max_iterations,
                    self.params.cg_tolerance,
                    self.step_index,
                    self.time,
                    self.cg_unconverged_steps,
                )
        self._last_max_speed = max_speed
        return max_speed

    # -- state ----------------------------------------------------------------------------------------
    def _to_local(self, x) -> np.ndarray:
        return (np.asarray(x, dtype=np.float64) - self.origin).astype(np.float32)

    def global_positions(self) -> np.ndarray:
        """Host copy of the positions [m] in the scene's frame: float32 when the local origin is 0 (the device
        values as they are), float64 otherwise (the device's offsets from self.origin added in float64)."""
        x = self.positions.numpy()
        if not self.origin.any():
            return x.copy()
        return x.astype(np.float64) + self.origin

    def set_positions(self, x) -> None:
        """Positions [m] in the scene's frame into the device array (relative to self.origin)."""
        self.positions.assign(self._to_local(x))

    def snapshot(self) -> dict[str, np.ndarray]:
        """Host copies of the particle state (positions, velocities [m/s], pressure [Pa], ...).

        Copies on every device: on the CPU wp.array.numpy() is a view of the live array, which the next
        step would change under the caller.
        """
        snap = {
            "positions": self.global_positions(),
            "velocities": self.velocities.numpy().copy(),
            "pressure": self.pressure.numpy().copy(),
            "number_density": self.number_density.numpy().copy(),
            "free_surface": self.free_surface.numpy().copy(),
            "kinds": self.scene.kinds,
            "ids": self.ids,
        }
        if self.thermal is not None:
            snap["temperature"] = self.thermal.numpy()  # [K]; the H5Part frames carry it (DESIGN.md)
        if self._inflow is not None or self.phase_change is not None:
            # the active particles only (inflow slots, evaporated particles), their current kinds and stable ids
            kinds = self.kinds.numpy().copy()
            active = kinds != 3
            ids = self.ids if self._inflow is None else self._inflow.ids.numpy().astype(np.int64)
            snap = {k: v[active] if isinstance(v, np.ndarray) and len(v) == len(kinds) else v for k, v in snap.items()}
            snap["kinds"] = kinds[active]
            snap["ids"] = ids[active]
        return snap
