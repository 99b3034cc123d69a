"""Restart a run from the last frame of its HDF5 file (`python -m warp_mps run ... --restart-from out.h5`).

A frame of the H5Part file holds everything that evolves from one step to the next: positions and
velocities (float32, as on the device), pressure (float32: the warm start of the next CG, so it must
be restored bit for bit), the time and step number (group attributes TimeValue, Step) and the largest
fluid speed of the last step that sets the next Courant dt (attribute `last_max_speed` [m/s]). The
neighbour list, number density, free surface and the CG work vectors are rebuilt by the next step
from those. So a restart from frame K continues exactly as the run that wrote it would have.

Scenes whose physics keeps state that a frame does not hold (RESTART_UNSUPPORTED: the inlet's free slots, the
bubbles' vapour masses, the phase change's accumulators and the thermal field's Kahan compensation) are refused
up front, rather than restarted into a silently different run.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from .h5part import frame_names, is_complete_frame
from .params import MPSParams, ParameterError

__all__ = ["RESTART_UNSUPPORTED", "RestartError", "RestartState", "load_restart", "restore_solver"]

log = logging.getLogger(__name__)

RESTART_UNSUPPORTED = {
    "inflow": "the inlet's free particle slots and next particle id",
    "bubbles": "each bubble's vapour mass and labels",
    "phase_change": "the evaporation accumulators and the particles already evaporated",
    "temperature": "the thermal field's compensation term (frames hold T in float32 only)",
}
"""Scene physics whose state the H5Part frames do not hold, with what is missing: a restart of such a run is refused."""


class RestartError(ParameterError):
    """The restart file is missing, unreadable, holds no complete frame or belongs to another run."""


@dataclass
class RestartState:
    """One frame of a run, read back for a restart."""

    path: Path
    frame: int
    """Index K of the /Step#K group read."""
    time: float
    """[s]"""
    step: int
    positions: np.ndarray
    """(N, 3) float32 [m]"""
    velocities: np.ndarray
    """(N, 3) float32 [m/s]"""
    pressure: np.ndarray
    """(N,) float32 [Pa]"""
    number_density: np.ndarray
    free_surface: np.ndarray
    last_max_speed: float
    """Largest fluid speed after the frame's step [m/s]; sets the next Courant time step."""


def _differences(stored: dict, wanted: dict) -> list[str]:
    keys = sorted(set(stored) | set(wanted))
    return [
        f"{k}: file {stored.get(k, '<absent>')!r}, this run {wanted.get(k, '<absent>')!r}"
        for k in keys
        if stored.get(k) != wanted.get(k)
    ]


def load_restart(path: str | Path, *, scene, params: MPSParams) -> RestartState:
    """Read the last complete frame of `path` and check it is a frame of this scene and parameter set.

    Raises:
        RestartError: naming the file and the problem.
    """
    path = Path(path)
    where = f"restart file {path}"
    missing = [f"{name} ({RESTART_UNSUPPORTED[name]})" for name in sorted(scene.physics & set(RESTART_UNSUPPORTED))]
    if missing:
        raise RestartError(
            f"{where}: scene {scene.name!r} cannot be restarted: its frames do not hold the state of "
            f"{'; '.join(missing)}; run it from the start"
        )
    if not path.is_file():
        raise RestartError(f"{where}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as err:
        raise RestartError(f"{where}: not a readable HDF5 file ({err})") from None
    with f:
        try:
            stored_scene = str(f.attrs["scene"])
            stored_params = json.loads(f.attrs["params"])
            stored_options = json.loads(f.attrs.get("scene_options", "{}"))
        except (KeyError, ValueError) as err:
            raise RestartError(f"{where}: not a warp-mps H5Part file (root attributes: {err})") from None
        if stored_scene != scene.name:
            raise RestartError(f"{where}: written by scene {stored_scene!r}, this run is scene {scene.name!r}")
        diff = _differences(stored_params, json.loads(params.to_json()))
        if diff:
            raise RestartError(f"{where}: written with other parameters ({'; '.join(diff)})")
        diff = _differences(stored_options, dict(scene.options.__dict__))
        if diff:
            raise RestartError(f"{where}: written with other scene options ({'; '.join(diff)})")
        names = frame_names(f)
        complete = [k for k, name in enumerate(names) if is_complete_frame(f[name])]
        if not complete:
            raise RestartError(f"{where}: holds no complete frame")
        k = complete[-1]
        if k != len(names) - 1:
            log.warning("%s: frames after %d are incomplete; restarting from frame %d", where, k, k)
        g = f[names[k]]
        n = g["x"].shape[0]
        if n != scene.particle_count:
            raise RestartError(f"{where}: frame {k} has {n} particles, the scene has {scene.particle_count}")
        if not np.array_equal(g["kind"][()], scene.kinds.astype(np.int8)):
            raise RestartError(f"{where}: frame {k} particle kinds differ from the scene's")
        positions = np.stack([g[a][()] for a in "xyz"], axis=1)  # float64 if the writer's were (local origin)
        velocities = np.stack([g[f"velocity_{a}"][()] for a in range(3)], axis=1).astype(np.float32)
        pressure = g["pressure"][()].astype(np.float32)
        if not (np.isfinite(positions).all() and np.isfinite(velocities).all() and np.isfinite(pressure).all()):
            raise RestartError(f"{where}: frame {k} holds NaN or inf values")
        fluid = scene.kinds == 0
        if "last_max_speed" in g.attrs:
            last_max_speed = float(g.attrs["last_max_speed"])
        else:
            # Older files: the same quantity from the stored velocities (the Courant dt may then differ in
            # the last bit from the run that wrote the file).
            last_max_speed = float(np.linalg.norm(velocities[fluid], axis=1).max(initial=0.0))
            log.warning("%s: frame %d has no last_max_speed; using the largest stored fluid speed", where, k)
        return RestartState(
            path=path,
            frame=k,
            time=float(g.attrs["TimeValue"]),
            step=int(g.attrs["Step"]),
            positions=positions,
            velocities=velocities,
            pressure=pressure,
            number_density=g["number_density"][()].astype(np.float32),
            free_surface=g["free_surface"][()].astype(np.uint8),
            last_max_speed=last_max_speed,
        )


def restore_solver(solver, state: RestartState) -> None:
    """Put `state` into the solver's public arrays and counters (time, step index, Courant speed)."""
    solver.set_positions(state.positions)
    solver.velocities.assign(state.velocities)
    solver.pressure.assign(state.pressure)
    solver.number_density.assign(state.number_density)
    solver.free_surface.assign(state.free_surface)
    solver.time = state.time
    solver.step_index = state.step
    solver._last_max_speed = state.last_max_speed
