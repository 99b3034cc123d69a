"""Run a scene to an end time, writing frames at fixed intervals of simulated time."""

from __future__ import annotations

import logging
import math
import time as wallclock
from collections.abc import Callable
from dataclasses import dataclass, field

from .solver import MPSSolver, StepStats

__all__ = ["RunSummary", "simulate"]

log = logging.getLogger(__name__)


@dataclass
class RunSummary:
    steps: int = 0
    frames: int = 0
    wall_seconds: float = 0.0
    cg_iterations: int = 0
    cg_unconverged_steps: int = 0
    history: list[StepStats] = field(default_factory=list)

    @property
    def seconds_per_step(self) -> float:
        return self.wall_seconds / max(self.steps, 1)


def simulate(
    solver: MPSSolver,
    *,
    end_time: float,
    frame_dt: float,
    on_frame: Callable[[MPSSolver, int], None] | None = None,
    on_step: Callable[[StepStats], None] | None = None,
    keep_history: bool = False,
) -> RunSummary:
    """Advance `solver` to `end_time` [s]; call on_frame(solver, k) at t = k frame_dt (k = 0 first).

    Frames fall exactly on their times (MPSSolver.advance_to). A SimulationDiverged from a step
    propagates after the frames before it are written.
    """
    if not (end_time > 0.0 and math.isfinite(end_time)):
        raise ValueError(f"end_time = {end_time!r}: must be a positive number of seconds")
    if not (0.0 < frame_dt <= end_time):
        raise ValueError(f"frame_dt = {frame_dt!r}: allowed range is (0, end_time = {end_time:g}]")
    summary = RunSummary()
    frame_count = int(math.floor(end_time / frame_dt + 1e-9))
    start = wallclock.perf_counter()
    if on_frame:
        on_frame(solver, 0)
    summary.frames = 1

    def count(stats: StepStats) -> None:
        summary.steps += 1
        summary.cg_iterations += stats.cg_iterations
        summary.cg_unconverged_steps += int(not stats.cg_converged)
        if keep_history:
            summary.history.append(stats)
        if on_step:
            on_step(stats)

    for k in range(1, frame_count + 1):
        solver.advance_to(k * frame_dt, count)
        if on_frame:
            on_frame(solver, k)
        summary.frames += 1
    summary.wall_seconds = wallclock.perf_counter() - start
    return summary
