"""MAFL convection through a uniform flow with Eulerian (fixed) computing points, oblique to the lattice.

Each step is the MPS-MAFL chain with the flow prescribed: the points move with the flow, r_L = r + u dt
(the Lagrangian step, carrying their values), then go back to r: relocation d = -u dt, and MAFL convects the
field for it (kernels.mafl). The exact solution is the initial field translated by u t. Used by
tests/test_mafl.py and tools/mafl_advection.py (docs/mafl.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from .mafl import MAFLConvection, uniform_displacement
from .params import MPSParams
from .thermal_validation import static_neighbors

__all__ = ["AdvectionResult", "run_oblique_advection", "initial_profile"]


@dataclass
class AdvectionResult:
    scheme: str
    limiter: bool
    profile: str
    """"pulse" (Gaussian) or "step" (a plane front normal to the flow)."""
    courant: float
    """|u| dt / l0"""
    steps: int
    l2_error: float
    """RMS of phi - phi_exact over the measured window (amplitude 1)."""
    diffusion: float
    """Numerical diffusion coefficient D_num / (|u| l0) [-] from the spread of the field (see run_oblique_advection)."""
    overshoot: float
    """max(phi - 1, -phi) over the window: new extrema, 0 for a monotone scheme."""
    peak: float
    """Largest phi in the window (pulse: exact peak 1)."""
    positions: np.ndarray
    phi: np.ndarray
    exact: np.ndarray
    window: np.ndarray


def initial_profile(profile: str, points: np.ndarray, centre: np.ndarray, direction: np.ndarray, width: float):
    """Pulse: exp(-|x - c|^2 / (2 width^2)); step: 1 upstream of the plane through c normal to the flow."""
    rel = points[:, :2] - centre
    if profile == "pulse":
        return np.exp(-(rel**2).sum(axis=1) / (2.0 * width**2))
    return (rel @ direction < 0.0).astype(np.float64)


def run_oblique_advection(
    scheme: str,
    profile: str,
    *,
    device=None,
    angle_degrees: float = 30.0,
    courant: float = 0.25,
    distance: float = 0.3,
    particle_spacing: float = 0.01,
    pulse_width: float = 0.03,
    vector: bool = False,
    limiter: bool = False,
) -> AdvectionResult:
    """Convect `profile` over `distance` [m] at angle_degrees to the lattice's x axis, fixed points.

    Lattice 80 x 60 l0 (l0 = particle_spacing, all fluid), flow |u| = 1 m/s, dt = courant l0 / |u|. The window
    is the points at least 8 l0 inside the lattice whose characteristic x - u t starts 8 l0 inside it too: the
    others hold fluid that came in through an edge, where no inflow value is prescribed. Numerical diffusion:
    pulse, D = (var_s - var_s exact) / (2 t) from the second moment along the flow s; step, the front spread
    sigma = sqrt(pi) int phi (1 - phi) ds of an erfc front (phi = erfc(s / (sqrt 2 sigma)) / 2), D = sigma^2 / (2 t),
    over a band of the window across the flow. `vector`: the field goes through the velocity path of the
    kernel (component 0 of a vec3, the other two constant), which must give the same numbers. `limiter`: the
    ULTIMATE limiter on the faces (params.mafl_limiter); off by default here, to measure the bare schemes.
    """
    l0 = particle_spacing
    p = MPSParams(dim=2, particle_spacing=l0, mafl_scheme=scheme, mafl_limiter=limiter)
    nx, ny = 80, 60
    gx, gy = np.meshgrid((np.arange(nx) + 0.5) * l0, (np.arange(ny) + 0.5) * l0, indexing="ij")
    points = np.zeros((gx.size, 3))
    points[:, 0], points[:, 1] = gx.ravel(), gy.ravel()
    theta = math.radians(angle_degrees)
    direction = np.array([math.cos(theta), math.sin(theta)])
    speed = 1.0
    dt = courant * l0 / speed
    steps = int(round(distance / (speed * dt)))
    centre = np.array([0.25, 0.2])
    phi0 = initial_profile(profile, points, centre, direction, pulse_width)
    shift = np.zeros(3)
    shift[:2] = direction * speed * dt
    mafl = MAFLConvection(len(points), params=p, device=device)
    # list radius: the fit's reach plus the Lagrangian shift of one step
    positions, neighbors, counts = static_neighbors(points, mafl.reach() + 1.05 * courant * l0, 2, device)
    lagrangian = wp.array((points + shift).astype(np.float32), dtype=wp.vec3, device=device)
    kinds = wp.zeros(len(points), dtype=wp.int8, device=device)
    displacement = uniform_displacement(len(points), -shift, device)
    if vector:
        v0 = np.stack([phi0, np.full_like(phi0, 0.5), np.zeros_like(phi0)], axis=1).astype(np.float32)
        field = wp.array(v0, dtype=wp.vec3, device=device)
    else:
        field = wp.array(phi0.astype(np.float32), dtype=float, device=device)
    for _ in range(steps):
        if vector:
            mafl.convect(lagrangian, kinds, neighbors, counts, displacement=displacement, vector=field)
        else:
            mafl.convect(lagrangian, kinds, neighbors, counts, displacement=displacement, scalar=field)
    phi = field.numpy()[:, 0].astype(np.float64) if vector else field.numpy().astype(np.float64)
    t = steps * dt
    travelled = direction * speed * t
    exact = initial_profile(profile, points, centre + travelled, direction, pulse_width)
    margin = 8 * l0
    window = _inside(points[:, :2], nx * l0, ny * l0, margin) & _inside(
        points[:, :2] - travelled, nx * l0, ny * l0, margin
    )
    err = phi[window] - exact[window]
    rel = points[:, :2] - (centre + travelled)
    s = rel @ direction
    lateral = rel @ np.array([-direction[1], direction[0]])
    if profile == "pulse":
        w = np.where(window, phi, 0.0)
        we = np.where(window, exact, 0.0)
        var = (w * (s - (w * s).sum() / w.sum()) ** 2).sum() / w.sum()
        var_exact = (we * (s - (we * s).sum() / we.sum()) ** 2).sum() / we.sum()
        diffusion = (var - var_exact) / (2.0 * t)
    else:
        band = window & (np.abs(lateral) < 0.1) & (np.abs(s) < 0.12)
        sigma = math.sqrt(math.pi) * (phi[band] * (1.0 - phi[band])).sum() * l0 * l0 / 0.2
        diffusion = sigma**2 / (2.0 * t)
    overshoot = float(max(phi[window].max() - 1.0, -phi[window].min(), 0.0))
    return AdvectionResult(
        scheme,
        limiter,
        profile,
        courant,
        steps,
        float(np.sqrt(np.mean(err**2))),
        float(diffusion / (speed * l0)),
        overshoot,
        float(phi[window].max()),
        points,
        phi,
        exact,
        window,
    )


def _inside(xy: np.ndarray, width: float, height: float, margin: float) -> np.ndarray:
    x, y = xy[:, 0], xy[:, 1]
    return (x > margin) & (x < width - margin) & (y > margin) & (y < height - margin)
