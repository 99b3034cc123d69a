"""Conduction cases with exact solutions for the energy equation (eq. 3, Laplacian model eq. 8).

Both run the temperature field alone on a fixed lattice of computing points (the fluid at rest), so they
measure the conduction model and its wall conditions, not the flow:

* half_space: 1D transient conduction into a half-space y > 0 whose wall (y < 0, fixed-temperature wall
  and dummy layers) is switched from T_0 to T_w at t = 0. Exact: T = T_w + (T_0 - T_w) erf(y / (2 sqrt(alpha t))),
  y from the wall surface, half a spacing below the first fluid row (warp_mps.scenes). Side walls are
  adiabatic particles; the error is measured over a central band of columns, far enough from the sides
  that their (first-order, omission) Neumann condition does not reach it.
* steady_plate: 2D steady conduction in a square L x L; every wall and dummy particle holds the exact
  harmonic field T = T_0 + dT sin(pi x / L) sinh(pi y / L) / sinh(pi) at its own position (Dirichlet data).

Used by tests/test_thermal.py and tools/conduction_convergence.py (docs/mafl.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from . import kernels as K
from .params import MPSParams, lattice_constants, lattice_sums
from .thermal import THERMAL_CONDITIONS, ThermalField, thermal_diffusivity

__all__ = ["ConductionResult", "static_neighbors", "run_half_space", "run_steady_plate", "observed_orders"]


@dataclass
class ConductionResult:
    resolution: int
    """Points per reference length (diffusion length sqrt(alpha t) or the plate side)."""
    particle_spacing: float
    """l0 [m]"""
    l2_error: float
    """sqrt(mean (T - T_exact)^2) over the measured points / the temperature scale dT [-]"""
    max_error: float
    """max |T - T_exact| / dT [-]"""
    steps: int
    y: np.ndarray
    """Measured points' y [m] (half-space) or flattened positions (plate)"""
    temperature: np.ndarray
    """[K]"""
    exact: np.ndarray
    """[K]"""


def static_neighbors(
    points: np.ndarray, radius: float, dim: int, device, *, max_neighbors: int | None = None
) -> tuple[wp.array, wp.array, wp.array]:
    """(positions, neighbours, counts) of fixed points (N, 3) [m] within `radius` [m] (kernels.build_neighbor_list).

    max_neighbors: slots per point; None: the count on a lattice of the points' smallest x spacing, plus 8."""
    positions = wp.array(points.astype(np.float32), dtype=wp.vec3, device=device)
    extent = points.max(axis=0) - points.min(axis=0)
    dims = [int(min(max(math.ceil(e / radius) + 1, 3), 256)) for e in extent]
    if dim == 2:
        dims[2] = 1
    if max_neighbors is None:
        ratio = radius / float(np.min(np.diff(np.unique(points[:, 0]))))
        max_neighbors = lattice_sums(dim, ratio)[0] + 8
    slots = max_neighbors
    grid = wp.HashGrid(*dims, device=device)
    grid.build(positions, radius)
    neighbors = wp.zeros((slots, len(points)), dtype=wp.int32, device=device)  # slot-major, as the solver's
    counts = wp.zeros(len(points), dtype=wp.int32, device=device)
    overflow = wp.zeros(1, dtype=wp.int32, device=device)
    wp.launch(
        K.build_neighbor_list,
        dim=len(points),
        inputs=[grid.id, positions, radius, slots],
        outputs=[neighbors, counts, overflow],
        device=device,
    )
    wp.synchronize_device(device)
    if int(overflow.numpy()[0]):
        raise RuntimeError("neighbour list overflow on a lattice")
    return positions, neighbors, counts


def _block(ix: np.ndarray, iy: np.ndarray, l0: float) -> np.ndarray:
    gx, gy = np.meshgrid((ix + 0.5) * l0, (iy + 0.5) * l0, indexing="ij")
    out = np.zeros((gx.size, 3))
    out[:, 0], out[:, 1] = gx.ravel(), gy.ravel()
    return out


def run_half_space(
    resolution: int,
    *,
    device=None,
    params: MPSParams | None = None,
    diffusion_length: float = 0.01,
    wall_temperature: float = 373.15,
    initial_temperature: float = 293.15,
    time_step_ratio: float = 0.2,
) -> ConductionResult:
    """Half-space conduction at l0 = diffusion_length / resolution until sqrt(alpha t) = diffusion_length [m].

    dt = time_step_ratio l0^2 / alpha (explicit limit: warp_mps.thermal.thermal_time_step_limit), so the time
    error O(dt) falls with l0^2 like the Laplacian's on a lattice. Domain 6 L deep (erf(3) = 1 - 2e-5) and
    14 L wide; the error is measured over the central 2 L of columns.
    """
    base = params or MPSParams()
    l0 = diffusion_length / resolution
    p = base.replace(dim=2, particle_spacing=l0)
    lat = lattice_constants(p)
    layers = int(math.ceil(p.radius_laplacian))
    nx, ny = 14 * resolution, 6 * resolution
    fluid = _block(np.arange(nx), np.arange(ny), l0)
    bottom = _block(np.arange(-layers, nx + layers), np.arange(-layers, 0), l0)
    sides = np.concatenate(
        [_block(np.arange(-layers, 0), np.arange(ny), l0), _block(np.arange(nx, nx + layers), np.arange(ny), l0)]
    )
    points = np.concatenate([fluid, bottom, sides])
    kinds = np.concatenate([np.zeros(len(fluid)), np.ones(len(bottom)), np.ones(len(sides))]).astype(np.int8)
    conditions = np.concatenate(
        [
            np.full(len(fluid), THERMAL_CONDITIONS["free"]),
            np.full(len(bottom), THERMAL_CONDITIONS["fixed"]),
            np.full(len(sides), THERMAL_CONDITIONS["adiabatic"]),
        ]
    ).astype(np.int8)
    t0 = np.where(kinds == 0, initial_temperature, wall_temperature).astype(np.float32)
    field = ThermalField(t0, kinds, params=p, lattice=lat, conditions=conditions, device=device)
    positions, neighbors, counts = static_neighbors(points, p.radius_laplacian * l0, 2, device)
    alpha = thermal_diffusivity(p)
    end_time = diffusion_length**2 / alpha
    steps = int(math.ceil(end_time / (time_step_ratio * l0 * l0 / alpha)))
    dt = end_time / steps
    for _ in range(steps):
        field.conduct(positions, neighbors, counts, dt)
    t = field.numpy()
    band = (kinds == 0) & (np.abs(points[:, 0] - 0.5 * nx * l0) < diffusion_length)
    y = points[band, 1]
    profile = np_erf(y / (2.0 * math.sqrt(alpha * end_time)))
    exact = wall_temperature + (initial_temperature - wall_temperature) * profile
    err = (t[band] - exact) / abs(initial_temperature - wall_temperature)
    return ConductionResult(
        resolution, l0, float(np.sqrt(np.mean(err**2))), float(np.max(np.abs(err))), steps, y, t[band], exact
    )


def plate_exact(x: np.ndarray, y: np.ndarray, side: float, base: float, amplitude: float) -> np.ndarray:
    """T_0 + dT sin(pi x / L) sinh(pi y / L) / sinh(pi): harmonic, so lap T = 0 everywhere [K]."""
    return base + amplitude * np.sin(math.pi * x / side) * np.sinh(math.pi * y / side) / math.sinh(math.pi)


def run_steady_plate(
    resolution: int,
    *,
    device=None,
    params: MPSParams | None = None,
    side: float = 0.02,
    base_temperature: float = 300.0,
    amplitude: float = 50.0,
    settle_time_ratio: float = 0.7,
    time_step_ratio: float = 0.2,
) -> ConductionResult:
    """Steady plate at l0 = side / resolution: march eq. 3 from T_0 for settle_time_ratio L^2 / alpha.

    The slowest transient mode decays as exp(-2 pi^2 alpha t / L^2): at 0.7 L^2 / alpha it is down to 1e-6,
    below the discretisation error of every resolution used.
    """
    base = params or MPSParams()
    l0 = side / resolution
    p = base.replace(dim=2, particle_spacing=l0, heat_source=0.0)
    lat = lattice_constants(p)
    layers = int(math.ceil(p.radius_laplacian))
    n = resolution
    idx = np.arange(-layers, n + layers)
    points = _block(idx, idx, l0)
    ix = np.floor(points[:, 0] / l0 + 1e-9).astype(int)
    iy = np.floor(points[:, 1] / l0 + 1e-9).astype(int)
    inside = (ix >= 0) & (ix < n) & (iy >= 0) & (iy < n)
    kinds = np.where(inside, 0, 1).astype(np.int8)
    exact_all = plate_exact(points[:, 0], points[:, 1], side, base_temperature, amplitude)
    t0 = np.where(inside, base_temperature, exact_all).astype(np.float32)
    field = ThermalField(t0, kinds, params=p, lattice=lat, device=device)
    positions, neighbors, counts = static_neighbors(points, p.radius_laplacian * l0, 2, device)
    alpha = thermal_diffusivity(p)
    end_time = settle_time_ratio * side * side / alpha
    steps = int(math.ceil(end_time / (time_step_ratio * l0 * l0 / alpha)))
    dt = end_time / steps
    for _ in range(steps):
        field.conduct(positions, neighbors, counts, dt)
    t = field.numpy()
    err = (t[inside] - exact_all[inside]) / amplitude
    return ConductionResult(
        resolution,
        l0,
        float(np.sqrt(np.mean(err**2))),
        float(np.max(np.abs(err))),
        steps,
        points[inside],
        t[inside],
        exact_all[inside],
    )


def observed_orders(results: list[ConductionResult]) -> list[float]:
    """log(e_k / e_{k+1}) / log(l0_k / l0_{k+1}) between successive resolutions."""
    return [
        math.log(a.l2_error / b.l2_error) / math.log(a.particle_spacing / b.particle_spacing)
        for a, b in zip(results[:-1], results[1:], strict=True)
    ]


def np_erf(x: np.ndarray) -> np.ndarray:
    """erf of an array (math.erf per element: scipy is not needed for this)."""
    return np.vectorize(math.erf)(np.asarray(x, dtype=np.float64))


@dataclass
class RefinementResult:
    stretch: float
    """Ratio of successive row spacings (1: uniform)."""
    laplacian: str
    """"mps" (eq. 8) or "least_squares" (kernels.conduct_heat_least_squares)."""
    wall: str
    """"fixed" (wall rows at T_w) or "image" (wall rows 2 T_w - T of the mirrored fluid row)."""
    rows: int
    first_spacing: float
    """Spacing of the row at the wall [m]."""
    l2_error: float
    """sqrt(int (T - T_exact)^2 dy / depth) / dT, rows weighted by their spacing [-]."""
    max_error: float
    steps: int
    y: np.ndarray
    temperature: np.ndarray
    exact: np.ndarray


def run_refined_half_space(
    *,
    rows: int = 24,
    stretch: float = 1.0,
    laplacian: str = "least_squares",
    wall: str = "fixed",
    device=None,
    params: MPSParams | None = None,
    diffusion_length: float = 0.01,
    depth_ratio: float = 6.0,
    wall_temperature: float = 373.15,
    initial_temperature: float = 293.15,
    fit_ratio: float = 2.1,
    time_step_ratio: float = 0.2,
) -> RefinementResult:
    """Half-space conduction with `rows` computing points over a depth of depth_ratio L, spacing growing by
    `stretch` per row away from the heated wall (local refinement, issue 7 item 5), same point count whatever
    the stretch. Exact: T_w + (T_0 - T_w) erf(y / (2 L)) at sqrt(alpha t) = L = diffusion_length.

    The 1D field is computed on one column of fluid points; ghost columns at multiples of the uniform spacing
    hx = depth / rows mirror it (even: T of the same row, no x-gradient), ghost rows above the top mirror the
    top rows (even: adiabatic), wall rows below y = 0 mirror the fluid rows and hold T_w ("fixed", like wall
    particles) or 2 T_w - T (the image of the fluid row, "image": Dirichlet on the plane y = 0). The error is
    weighted by the row spacings (a quadrature of the profile), so crowding points near the wall earns nothing
    by itself. dt = time_step_ratio h_min^2 / alpha.
    """
    base = params or MPSParams()
    depth = depth_ratio * diffusion_length
    if stretch == 1.0:
        h = np.full(rows, depth / rows)
    else:
        h0 = depth * (stretch - 1.0) / (stretch**rows - 1.0)
        h = h0 * stretch ** np.arange(rows)
    y = np.cumsum(h) - 0.5 * h
    hx = depth / rows
    p = base.replace(dim=2, particle_spacing=hx, heat_source=0.0)
    lat = lattice_constants(p)
    if laplacian == "mps" and stretch != 1.0:
        raise ValueError("eq. 8 needs one lattice spacing: use laplacian='least_squares' for stretched rows")
    re_max = fit_ratio * h.max() if laplacian == "least_squares" else p.radius_laplacian * hx
    # rows: the fluid rows, wall rows (mirrored below 0) and top ghost rows (mirrored above depth) within reach
    wall_rows = [k for k in range(rows) if y[k] < re_max + h[k]]
    top_rows = [k for k in range(rows) if depth - y[k] < re_max + h[k]]
    row_y = np.concatenate([y, -y[wall_rows], 2.0 * depth - y[top_rows]])
    row_src = np.concatenate([np.arange(rows), np.array(wall_rows), np.array(top_rows)]).astype(int)
    row_kind = np.concatenate([np.zeros(rows), np.ones(len(wall_rows)), 2 * np.ones(len(top_rows))]).astype(int)
    # each row is a line of points at its own spacing h_k (x = m h_k): an isotropically refined point set; the
    # point at x = 0 of a fluid row is the computing point, the others mirror it (a y-only field)
    xs, rs = [], []
    for r, k in enumerate(row_src):
        m = int(math.ceil(re_max / h[k])) + 1
        xs.append(np.arange(-m, m + 1) * h[k])
        rs.append(np.full(2 * m + 1, r))
    gx, gr = np.concatenate(xs), np.concatenate(rs)
    fluid = (gx == 0.0) & (row_kind[gr] == 0)
    order = np.concatenate([np.flatnonzero(fluid), np.flatnonzero(~fluid)])  # fluid first, in row order
    gx, gr, fluid = gx[order], gr[order], fluid[order]
    points = np.zeros((len(gx), 3))
    points[:, 0], points[:, 1] = gx, row_y[gr]
    kinds = np.where(fluid, 0, 1).astype(np.int8)
    fluid_index = {int(r): i for i, r in enumerate(gr[fluid])}  # fluid row k -> point index
    ghosts = np.flatnonzero(~fluid)
    sources = np.array([fluid_index[int(row_src[gr[g]])] for g in ghosts])
    is_wall = row_kind[gr[ghosts]] == 1
    t0 = np.where(fluid, initial_temperature, 0.0)
    t0[ghosts] = np.where(is_wall, wall_temperature, initial_temperature)
    if wall == "image":
        mirrors = (ghosts, sources, is_wall.astype(np.int8))
    else:  # fixed wall rows keep T_w: only the x and top ghosts follow the fluid
        mirrors = (ghosts[~is_wall], sources[~is_wall], np.zeros((~is_wall).sum(), np.int8))
    field = ThermalField(
        t0.astype(np.float32),
        kinds,
        params=p,
        lattice=lat,
        device=device,
        spacing=h[row_src[gr]] if laplacian == "least_squares" else None,
        fit_ratio=fit_ratio,
        mirrors=mirrors,
    )
    slots = int(4.0 * (re_max / h.min()) ** 2) + 64
    positions, neighbors, counts = static_neighbors(points, re_max * 1.0001, 2, device, max_neighbors=slots)
    alpha = thermal_diffusivity(p)
    end_time = diffusion_length**2 / alpha
    steps = int(math.ceil(end_time / (time_step_ratio * h.min() ** 2 / alpha)))
    dt = end_time / steps
    for _ in range(steps):
        field.conduct(positions, neighbors, counts, dt)
    t = field.numpy()[:rows]
    exact = wall_temperature + (initial_temperature - wall_temperature) * np_erf(y / (2.0 * diffusion_length))
    err = (t - exact) / abs(initial_temperature - wall_temperature)
    return RefinementResult(
        stretch,
        laplacian,
        wall,
        rows,
        float(h[0]),
        float(np.sqrt(np.sum(h * err**2) / depth)),
        float(np.abs(err).max()),
        steps,
        y,
        t,
        exact,
    )
