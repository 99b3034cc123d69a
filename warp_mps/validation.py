"""Validation runs of the core solver: dam break against Martin & Moyce (1952), still-water pressure.

Used by `python -m warp_mps validate ...` (figures for docs/validation.md) and by the slow tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .analysis import (
    compare_with_reference,
    dam_break_column_height,
    dam_break_front,
    hydrostatic_fit,
    load_reference,
)
from .params import MPSParams
from .run import simulate
from .scenes import build_scene
from .solver import MPSSolver

__all__ = ["DamBreakResult", "StillWaterResult", "run_dam_break", "run_still_water"]


@dataclass
class DamBreakResult:
    resolution: int
    """a / l0"""
    T: np.ndarray
    """t sqrt(2 g / a)"""
    Z: np.ndarray
    """front / a"""
    tau: np.ndarray
    """t sqrt(g / a)"""
    H: np.ndarray
    """column height / (2 a)"""
    front: dict
    height: dict
    fluid_count: tuple[int, int]
    """(at start, at end)"""
    max_n_deviation: float
    """largest |mean interior n/n0 - 1| over frames"""
    outside: int
    steps: int
    wall_seconds: float
    mean_cg_iterations: float
    device: str
    params: dict = field(default_factory=dict)


def run_dam_break(
    resolution: int,
    *,
    device: str | None = None,
    T_end: float = 3.2,
    params: MPSParams | None = None,
    dim: int = 2,
    progress=None,
    assets: str | None = None,
) -> DamBreakResult:
    """Run the Koshizuka & Oka dam break (a = 0.146 m) at l0 = a / resolution and compare it with
    Martin & Moyce: front Z(T) for T <= 3 and column height H(tau) over the same time. `assets` is the
    folder of the reference CSVs (default: the checkout's assets/)."""
    a = 0.146
    base = params or MPSParams()
    p = base.replace(dim=dim, particle_spacing=a / resolution)
    scene = build_scene("dam_break", p)
    a_sim = scene.info["column_width"]
    solver = MPSSolver(scene, p, device=device)
    g = p.gravity
    t_scale = math.sqrt(2.0 * g / a_sim)
    end_time = T_end / t_scale
    frame_dt = end_time / 80
    rows = []
    n_dev = [0.0]
    n0 = solver.lattice.n0_number_density
    fluid0 = scene.fluid_count

    def on_frame(s, k):
        snap = s.snapshot()
        x, kinds = snap["positions"], snap["kinds"]
        rows.append(
            (
                s.time,
                dam_break_front(x, kinds, p.particle_spacing),
                dam_break_column_height(x, kinds, p.particle_spacing),
            )
        )
        interior = (kinds == 0) & (snap["free_surface"] == 0)
        if k > 0 and interior.any():  # n and the surface flags exist from the first step on
            n_dev[0] = max(n_dev[0], abs(float(snap["number_density"][interior].mean()) / n0 - 1.0))
        if progress:
            progress(s.time / end_time)

    summary = simulate(solver, end_time=end_time, frame_dt=frame_dt, on_frame=on_frame)
    t, z, h = (np.array(c) for c in zip(*rows, strict=True))
    T = t * t_scale
    Z = z / a_sim
    tau = t * math.sqrt(g / a_sim)
    H = h / scene.info["column_height"]
    front = compare_with_reference(T, Z, load_reference("martin_moyce_1952_front_n2.csv", assets), 3.0)
    height = compare_with_reference(tau, H, load_reference("martin_moyce_1952_height_n2.csv", assets), tau.max())
    snap = solver.snapshot()
    fluid_x = snap["positions"][scene.kinds == 0]
    outside = int(np.sum(np.any((fluid_x < scene.domain_lower) | (fluid_x > scene.domain_upper), axis=1)))
    return DamBreakResult(
        resolution=resolution,
        T=T,
        Z=Z,
        tau=tau,
        H=H,
        front=front,
        height=height,
        fluid_count=(fluid0, int(np.sum(np.isfinite(fluid_x).all(axis=1)))),
        max_n_deviation=n_dev[0],
        outside=outside,
        steps=summary.steps,
        wall_seconds=summary.wall_seconds,
        mean_cg_iterations=summary.cg_iterations / max(summary.steps, 1),
        device=str(solver.device),
        params={"particle_spacing": p.particle_spacing},
    )


@dataclass
class StillWaterResult:
    resolution: int
    """h / l0"""
    slope_ratio: float
    bottom_ratio: float
    scatter: float
    """particle-level RMS of p - rho g (h - y) over rho g h, averaged over the sampled frames"""
    depth: float
    y: np.ndarray
    mean_pressure: np.ndarray
    max_speed: float
    mean_n_ratio: float
    fluid_count: tuple[int, int]
    steps: int
    wall_seconds: float
    device: str


def run_still_water(
    resolution: int = 20,
    *,
    device: str | None = None,
    settle_time: float = 1.0,
    average_time: float = 1.0,
    params: MPSParams | None = None,
    dim: int = 2,
    width: float = 0.2,
    depth: float = 0.2,
) -> StillWaterResult:
    """Settle a tank of depth h = `depth` at l0 = h / resolution, then time-average each particle's
    pressure over `average_time` and fit it against rho g (h - y); the depth is the measured mean
    free-surface height of the settled water, not the initial one (the fluid compacts by ~l0/2 onto
    the walls)."""
    base = params or MPSParams()
    p = base.replace(dim=dim, particle_spacing=depth / resolution)
    scene = build_scene("still_water", p, water_depth=depth, tank_width=width, tank_height=1.25 * depth)
    solver = MPSSolver(scene, p, device=device)
    fluid = scene.kinds == 0
    samples = []
    stats = {"max_speed": 0.0, "n": []}

    def on_frame(s, k):
        if s.time < settle_time - 1e-12:
            return
        snap = s.snapshot()
        samples.append(
            (snap["positions"][fluid, 1].copy(), snap["pressure"][fluid].copy(), snap["free_surface"][fluid].copy())
        )
        stats["max_speed"] = max(stats["max_speed"], float(np.linalg.norm(snap["velocities"][fluid], axis=1).max()))
        interior = fluid & (snap["free_surface"] == 0)
        stats["n"].append(float(snap["number_density"][interior].mean()) / solver.lattice.n0_number_density)

    summary = simulate(solver, end_time=settle_time + average_time, frame_dt=average_time / 50, on_frame=on_frame)
    y = np.mean([s[0] for s in samples], axis=0)
    pr = np.mean([s[1] for s in samples], axis=0)
    # The free surface (P = 0) sits at the surface particles: h is their mean height plus l0/2 (cell top).
    surface_heights = [s[0][s[2] == 1] for s in samples]
    top = [yy[yy > 0.5 * depth] for yy in surface_heights]
    h = float(np.mean([t.mean() for t in top if len(t)])) + 0.5 * p.particle_spacing
    fit = hydrostatic_fit(y, pr, h, p.density, p.gravity)
    scatter = float(np.mean([hydrostatic_fit(s[0], s[1], h, p.density, p.gravity)["scatter"] for s in samples]))
    final = solver.snapshot()
    return StillWaterResult(
        resolution=resolution,
        slope_ratio=fit["slope_ratio"],
        bottom_ratio=fit["bottom_ratio"],
        scatter=scatter,
        depth=h,
        y=y,
        mean_pressure=pr,
        max_speed=stats["max_speed"],
        mean_n_ratio=float(np.mean(stats["n"])),
        fluid_count=(int(fluid.sum()), int(np.isfinite(final["positions"][fluid]).all(axis=1).sum())),
        steps=summary.steps,
        wall_seconds=summary.wall_seconds,
        device=str(solver.device),
    )
