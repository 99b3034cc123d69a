"""Inflow and outflow: particles created at an inlet and removed at an outlet on device arrays of fixed
capacity (kernels.inflow), and the channel scene that uses them (plane Poiseuille flow).

The solver allocates the scene's particles plus `capacity` free slots once (parked, kind INACTIVE = 3); each
step, before the neighbour list, fluid past the removal plane frees its slot and every inlet-buffer particle
that crossed the inflow plane fills one. Ids are per slot, set at creation, never reused: ids stay stable for a
particle's whole life. Snapshots and frames hold the active particles only (the frame length varies).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from . import kernels as K
from .params import MPSParams, ParameterError, _check_range

__all__ = ["ChannelOptions", "InflowOutflow", "InflowOutflowStage", "channel", "poiseuille_profile"]

INACTIVE = 3


@dataclass
class InflowOutflow:
    """Scene.inflow: where particles enter and leave (2D or 3D; the inflow plane is normal to x) [m, m/s]."""

    inlet_x: float
    """The inflow plane: a buffer particle crossing it leaves a new fluid particle."""
    buffer_length: float
    """Length of the inlet buffer upstream of the plane (a multiple of l0: the buffer wraps by it)."""
    removal_x: float
    """Fluid beyond it is removed."""
    buffer_indices: np.ndarray
    """Scene indices of the buffer particles (kinds wall/dummy)."""
    prescribed_velocity: np.ndarray
    """(M, 3) velocity of each buffer particle [m/s]."""
    capacity: int
    """Free slots allocated beyond the scene's particles."""
    wall_band: float
    """Buffer particles within this distance upstream of the plane are WALL (in the pressure solve) [m]."""


def poiseuille_profile(y: np.ndarray, height: float, mean_velocity: float) -> np.ndarray:
    """Plane Poiseuille u(y) = 6 U y (H - y) / H^2 between walls at y = 0 and y = H [m/s]."""
    return 6.0 * mean_velocity * y * (height - y) / height**2


@dataclass(frozen=True, kw_only=True)
class ChannelOptions:
    """A 2D channel between two walls, inflow at x = 0, outflow at x = length [m, m/s]."""

    height: float = 0.01
    """H: wall surface to wall surface."""
    length: float = 0.06
    """Inflow plane to outflow plane."""
    outlet_length: float = 0.005
    """Outflow zone beyond the outflow plane; fluid is removed at its end (an open end, P = 0 there)."""
    mean_velocity: float = 0.05
    """U: mean inflow velocity."""
    profile: str = "parabolic"
    """Inflow profile: "parabolic" (plane Poiseuille) or "uniform"."""

    def validate(self, l0: float, dim: int) -> None:
        if dim != 2:
            raise ParameterError(f"dim = {dim!r}: the channel scene is 2D")
        for name in ("height", "length", "outlet_length"):
            value = getattr(self, name)
            _check_range(name, value, 0.0, 100.0, open_lo=True)
            if value < 3 * l0:
                raise ParameterError(f"{name} = {value!r}: must be >= 3 particle spacings ({3 * l0:g} m)")
        _check_range("mean_velocity", self.mean_velocity, 0.0, 100.0, open_lo=True)
        if self.profile not in ("parabolic", "uniform"):
            raise ParameterError(f"profile = {self.profile!r}: allowed values are parabolic, uniform")


def channel(params: MPSParams, options: ChannelOptions):
    """Fluid between two walls (y = 0 and H), moving at the inflow profile, with an inlet buffer and an open
    outlet; physics: viscosity and inflow (no gravity)."""
    from .scenes import DUMMY, FLUID, WALL, Scene

    l0 = params.particle_spacing
    options.validate(l0, params.dim)
    o = options
    layers = int(math.ceil(max(params.radius_number_density, params.radius_gradient, params.radius_laplacian)))
    rows = max(1, int(round(o.height / l0)))
    height = rows * l0
    columns = int(round(o.length / l0))
    outlet = int(round(o.outlet_length / l0))
    buffer_columns = layers + 1
    y = (np.arange(rows) + 0.5) * l0
    u_rows = (
        poiseuille_profile(y, height, o.mean_velocity) if o.profile == "parabolic" else np.full(rows, o.mean_velocity)
    )

    def block(ix, iy):
        gx, gy = np.meshgrid((np.asarray(ix) + 0.5) * l0, np.asarray(iy), indexing="ij")
        return np.stack([gx.ravel(), gy.ravel()], axis=1)

    fluid = block(np.arange(columns + outlet), y)
    fluid_u = np.tile(u_rows, columns + outlet)
    buffer = block(np.arange(-buffer_columns, 0), y)
    buffer_u = np.tile(u_rows, buffer_columns)
    wall_x = np.arange(-buffer_columns - layers, columns + outlet + layers)
    wall_y = np.concatenate([-(np.arange(layers) + 0.5) * l0, height + (np.arange(layers) + 0.5) * l0])
    walls = block(wall_x, wall_y)
    wall_kinds = np.where(np.isclose(np.abs(walls[:, 1] - 0.5 * height), 0.5 * height + 0.5 * l0), WALL, DUMMY)
    band = 1.0 * l0
    buffer_kinds = np.where(buffer[:, 0] >= -band, WALL, DUMMY)
    pos2 = np.concatenate([fluid, buffer, walls])
    kinds = np.concatenate([np.full(len(fluid), FLUID), buffer_kinds, wall_kinds]).astype(np.int8)
    positions = np.zeros((len(pos2), 3), np.float32)
    positions[:, :2] = pos2
    velocities = np.zeros_like(positions)
    velocities[: len(fluid), 0] = fluid_u
    velocities[len(fluid) : len(fluid) + len(buffer), 0] = buffer_u
    buffer_indices = np.arange(len(fluid), len(fluid) + len(buffer), dtype=np.int32)
    prescribed = np.zeros((len(buffer), 3), np.float32)
    prescribed[:, 0] = buffer_u
    margin = (layers + 2) * l0
    lower = np.array([-(buffer_columns + layers) * l0 - margin, -margin, -l0])
    upper = np.array([(columns + outlet + layers) * l0 + margin, height + margin, l0])
    spec = InflowOutflow(
        inlet_x=0.0,
        buffer_length=buffer_columns * l0,
        removal_x=(columns + outlet) * l0,
        buffer_indices=buffer_indices,
        prescribed_velocity=prescribed,
        capacity=int(2 * rows * buffer_columns + 4 * rows),
        wall_band=band,
    )
    depth = np.zeros(len(kinds), np.float32)  # below the wall surface: walls at y < 0 or y > H, buffer 0
    wall_rows = slice(len(fluid) + len(buffer), None)
    depth[wall_rows] = np.maximum(-walls[:, 1], walls[:, 1] - height)
    return Scene(
        name="channel",
        dim=2,
        positions=positions,
        velocities=velocities,
        kinds=kinds,
        domain_lower=lower,
        domain_upper=upper,
        physics=frozenset({"viscosity", "inflow"}),
        options=options,
        info={
            "wall_layers": layers,
            "height": float(height),
            "rows": rows,
            "outlet_x": float(columns * l0),
            "inflow_flux": float(u_rows.sum() * l0),
        },
        inflow=spec,
        wall_depth=depth,
    )


def extend_capacity(scene, params: MPSParams) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """(positions, velocities, kinds, park origin, park pitch) of the scene's particles plus the free slots,
    parked along x beyond the domain, one search radius and more apart."""
    spec = scene.inflow
    n = scene.particle_count
    pitch = 2.0 * params.search_radius_ratio * params.particle_spacing
    origin = np.array([scene.domain_upper[0] + 10.0 * pitch, 0.0, 0.0])
    slots = np.arange(n, n + spec.capacity)
    parked = np.zeros((spec.capacity, 3), np.float32)
    parked[:, 0] = origin[0] + slots * pitch
    positions = np.concatenate([scene.positions.astype(np.float32), parked])
    velocities = np.concatenate([scene.velocities.astype(np.float32), np.zeros_like(parked)])
    kinds = np.concatenate([scene.kinds.astype(np.int8), np.full(spec.capacity, INACTIVE, np.int8)])
    return positions, velocities, kinds, origin, pitch


class InflowOutflowStage:
    """Device state of the inlet and outlet of a solver (free-slot stack, ids, the buffer)."""

    def __init__(self, scene, *, particle_count: int, origin: np.ndarray, pitch: float, shift: np.ndarray, device):
        """origin: where slot 0 would park [m]; shift: the solver's local origin (device x = scene x - shift)."""
        spec = scene.inflow
        self.spec = spec
        self.inlet_x = float(spec.inlet_x - shift[0])
        self.removal_x = float(spec.removal_x - shift[0])
        self.device = device
        n_scene = scene.particle_count
        # the stack can hold every slot (any particle may leave); it starts with the spare capacity, lowest on top
        free = np.zeros(particle_count, np.int32)
        spare = np.arange(n_scene, particle_count, dtype=np.int32)[::-1]
        free[: len(spare)] = spare
        self.free_slots = wp.array(free, dtype=wp.int32, device=device)
        self.free_count = wp.array([len(spare)], dtype=wp.int32, device=device)
        ids = np.full(particle_count, -1, np.int32)
        ids[:n_scene] = np.arange(n_scene)
        self.ids = wp.array(ids, dtype=wp.int32, device=device)
        self.next_id = wp.array([n_scene], dtype=wp.int32, device=device)
        self.overflow = wp.zeros(1, dtype=wp.int32, device=device)
        self.buffer = wp.array(spec.buffer_indices.astype(np.int32), dtype=wp.int32, device=device)
        self.prescribed = wp.array(spec.prescribed_velocity.astype(np.float32), dtype=wp.vec3, device=device)
        self.origin = wp.vec3(*(np.asarray(origin, np.float64) - shift))
        self.pitch = float(pitch)

    def advance(self, kinds, positions, velocities, dt: float) -> None:
        """Remove the fluid past the outlet, then move the buffer to t + dt, creating fluid where it crossed."""
        s = self.spec
        wp.launch(
            K.remove_outflow,
            dim=len(kinds),
            inputs=[self.removal_x, self.origin, self.pitch],
            outputs=[kinds, positions, velocities, self.free_slots, self.free_count],
            device=self.device,
        )
        wp.launch(
            K.advance_inflow,
            dim=len(self.buffer),
            inputs=[self.buffer, self.prescribed, self.inlet_x, s.buffer_length, s.wall_band, dt],
            outputs=[
                kinds,
                positions,
                velocities,
                self.ids,
                self.free_slots,
                self.free_count,
                self.next_id,
                self.overflow,
            ],
            device=self.device,
        )
