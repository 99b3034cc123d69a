"""Run a scene to an end time, writing frames at fixed intervals of simulated time."""

from __future__ import annotations

import logging
import math
import time as wallclock
from collections.abc import Callable
from dataclasses import dataclass

from .solver import MPSSolver, StepStats

__all__ = ["RunSummary", "play_example", "simulate"]

log = logging.getLogger(__name__)


@dataclass
class RunSummary:
    steps: int = 0
    frames: int = 0
    wall_seconds: float = 0.0
    cg_iterations: int = 0
    cg_unconverged_steps: int = 0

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
    write_first_frame: bool = True,
) -> RunSummary:
    """Advance `solver` to `end_time` [s]; call on_frame(solver, k) at t = k frame_dt (k = 0 first).

    A solver restored at t0 > 0 (warp_mps.restart) continues from there: its first frame is k0 = t0 /
    frame_dt when t0 lies on this run's frame grid (so the frame times, and hence the steps, are those
    of an uninterrupted run), else frames fall at t0 + j frame_dt numbered k0 = round(t0 / frame_dt) + j.
    `write_first_frame=False` skips the call for the starting state (a restart appending to its file).

    Frames fall exactly on their times (MPSSolver.advance_to). A SimulationDiverged from a step
    propagates after the frames before it are written.
    """
    if not (end_time > 0.0 and math.isfinite(end_time)):
        raise ValueError(f"end_time = {end_time!r}: must be a positive number of seconds")
    if not (0.0 < frame_dt <= end_time):
        raise ValueError(f"frame_dt = {frame_dt!r}: allowed range is (0, end_time = {end_time:g}]")
    t0 = solver.time
    if t0 >= end_time - 1e-12 * max(end_time, 1.0):
        raise ValueError(f"end_time = {end_time!r}: must be later than the start time {t0:g} s")
    summary = RunSummary()
    first = round(t0 / frame_dt)
    if abs(first * frame_dt - t0) <= 1e-9 * max(t0, 1.0):
        last = int(math.floor(end_time / frame_dt + 1e-9))
        targets = [(k, k * frame_dt) for k in range(first + 1, last + 1)]
    else:
        count = int(math.floor((end_time - t0) / frame_dt + 1e-9))
        targets = [(first + j, t0 + j * frame_dt) for j in range(1, count + 1)]
    start = wallclock.perf_counter()
    if on_frame and write_first_frame:
        on_frame(solver, first)
    summary.frames = int(write_first_frame)

    def count_step(stats: StepStats) -> None:
        summary.steps += 1
        summary.cg_iterations += stats.cg_iterations
        summary.cg_unconverged_steps += int(not stats.cg_converged)
        if on_step:
            on_step(stats)

    for k, target in targets:
        solver.advance_to(target, count_step)
        if on_frame:
            on_frame(solver, k)
        summary.frames += 1
    summary.wall_seconds = wallclock.perf_counter() - start
    return summary


def play_example(example, num_frames: int, *, desc: str, quiet: bool = False) -> None:
    """The examples' main loop (Warp's shape: step(), render(), close()): frame 0, then `num_frames` steps and
    renders under a progress bar, then particles, steps and ms per step; the outputs are closed even when a
    step fails, so every finished frame is on disk."""
    from tqdm import trange

    example.render()
    try:
        start = wallclock.perf_counter()
        for _ in trange(num_frames, desc=desc, unit="frame", disable=quiet):
            example.step()
            example.render()
        wall = wallclock.perf_counter() - start
        s = example.solver
        print(
            f"{s.particle_count:,} particles ({s.scene.fluid_count:,} fluid), {s.step_index} steps to t = "
            f"{s.time:.3g} s in {wall:.1f} s with output on {s.device}: "
            f"{1e3 * wall / max(s.step_index, 1):.2f} ms/step"
        )
    finally:
        example.close()
