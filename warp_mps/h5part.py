"""HDF5 frames in the H5Part layout of DESIGN.md, readable by ParaView's H5Part reader and h5py.

Each frame is written whole under a scratch name, renamed to /Step#K and flushed before the call
returns, so a run killed at any point (SIGKILL included) leaves a readable file that holds every
finished frame and no half-written /Step#K.

The file uses HDF5's default (earliest) format on purpose: with `libver="latest"` (superblock v3)
HDF5 marks the file "open for write" in the superblock, and a file whose writer was killed then
refuses to open until `h5clear -s` is run on it (measured: h5py 3, HDF5 1.14). SWMR mode, which
would clear that, cannot create the new groups and datasets every frame needs.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from . import __version__

__all__ = ["H5PartWriter", "FRAME_DATASETS", "read_frame", "frame_count", "frame_names", "is_complete_frame"]

FRAME_DATASETS = {
    "x": np.float32,
    "y": np.float32,
    "z": np.float32,
    "velocity_0": np.float32,
    "velocity_1": np.float32,
    "velocity_2": np.float32,
    "pressure": np.float32,
    "number_density": np.float32,
    "kind": np.int8,
    "id": np.int64,
    "free_surface": np.uint8,
}
"""Per-particle datasets of every /Step#K group and their dtypes (plus `temperature` where a scene has it)."""

_SCRATCH = "_frame_in_progress"


def frame_names(f: h5py.File) -> list[str]:
    """The /Step#K group names of an open file, in K order."""
    names = [k for k in f if k.startswith("Step#") and k[5:].isdigit()]
    return sorted(names, key=lambda k: int(k[5:]))


def is_complete_frame(g: h5py.Group) -> bool:
    """True when group `g` holds every contract dataset, all of one length, and its two attributes."""
    try:
        if "TimeValue" not in g.attrs or "Step" not in g.attrs:
            return False
        lengths = {g[name].shape for name in FRAME_DATASETS}
        return len(lengths) == 1 and len(next(iter(lengths))) == 1
    except (KeyError, OSError):
        return False


class H5PartWriter:
    """Write the frames of one run to `path`.

    Args:
        path: output file; overwritten unless `append`.
        scene, params: the run's Scene and MPSParams (root attributes).
        device: the Warp device the run uses (root attribute).
        append: keep the frames already in `path` (a restart writing to the file it started from) and
            number the new ones after them; a half-written frame left by a killed run is dropped.
    """

    def __init__(self, path: str | Path, *, scene, params, device: str, append: bool = False):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._kinds = scene.kinds.astype(np.int8)
        self._ids = np.arange(scene.particle_count, dtype=np.int64)
        if append:
            self._file = h5py.File(self.path, "a")
            if _SCRATCH in self._file:
                del self._file[_SCRATCH]
            names = frame_names(self._file)
            while names and not is_complete_frame(self._file[names[-1]]):
                del self._file[names.pop()]
            self.frames = len(names)
            self._file.attrs["device"] = str(device)
        else:
            self._file = h5py.File(self.path, "w")
            attrs = self._file.attrs
            attrs["scene"] = scene.name
            attrs["dim"] = scene.dim
            attrs["particle_spacing"] = params.particle_spacing
            attrs["params"] = params.to_json()
            attrs["scene_options"] = json.dumps(scene.options.__dict__, sort_keys=True)
            attrs["warp_mps_version"] = __version__
            attrs["device"] = str(device)
            self.frames = 0
        self._file.flush()

    def write_frame(
        self, snapshot: dict[str, np.ndarray], *, time: float, step: int, attrs: dict | None = None
    ) -> None:
        """Write one frame from MPSSolver.snapshot() and flush it to disk.

        Args:
            snapshot: positions (N, 3) [m], velocities (N, 3) [m/s], pressure [Pa], number_density,
                free_surface, optionally ids and temperature [K].
            time: simulated time [s] (attribute TimeValue).
            step: the solver's step number (attribute Step).
            attrs: extra attributes of the frame group (the restart state, e.g. last_max_speed [m/s]).
        """
        f = self._file
        if _SCRATCH in f:
            del f[_SCRATCH]
        g = f.create_group(_SCRATCH)
        g.attrs["TimeValue"] = float(time)
        g.attrs["Step"] = int(step)
        for key, value in (attrs or {}).items():
            g.attrs[key] = value
        x = snapshot["positions"]
        v = snapshot["velocities"]
        for axis, name in enumerate("xyz"):
            # float64 where the solver has a local origin (MPSSolver.global_positions), else float32
            g.create_dataset(name, data=np.ascontiguousarray(x[:, axis], dtype=np.result_type(x.dtype, np.float32)))
            g.create_dataset(f"velocity_{axis}", data=np.ascontiguousarray(v[:, axis], dtype=np.float32))
        g.create_dataset("pressure", data=snapshot["pressure"].astype(np.float32))
        g.create_dataset("number_density", data=snapshot["number_density"].astype(np.float32))
        g.create_dataset("kind", data=np.asarray(snapshot.get("kinds", self._kinds)).astype(np.int8))
        g.create_dataset("id", data=snapshot.get("ids", self._ids).astype(np.int64))
        g.create_dataset("free_surface", data=snapshot["free_surface"].astype(np.uint8))
        if "temperature" in snapshot:
            g.create_dataset("temperature", data=snapshot["temperature"].astype(np.float32))
        # Only a whole frame gets its H5Part name: a kill before this line leaves the scratch group, which
        # H5Part readers skip and the next writer on the file deletes.
        f.move(_SCRATCH, f"Step#{self.frames}")
        self.frames += 1
        f.flush()

    def close(self) -> None:
        if self._file:
            self._file.close()
            self._file = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def frame_count(path: str | Path) -> int:
    with h5py.File(path, "r") as f:
        return len(frame_names(f))


def read_frame(path: str | Path, k: int) -> dict:
    """Frame k as a dict of numpy arrays plus 'time' [s] and 'step'; positions as an (N, 3) array.

    Negative k counts from the end (-1: the last frame).
    """
    with h5py.File(path, "r") as f:
        names = frame_names(f)
        if not -len(names) <= k < len(names):
            raise IndexError(f"frame {k}: {path} holds frames 0..{len(names) - 1}")
        g = f[names[k]]
        out = {name: g[name][()] for name in g}
        out["positions"] = np.stack([out["x"], out["y"], out["z"]], axis=1)
        out["velocities"] = np.stack([out["velocity_0"], out["velocity_1"], out["velocity_2"]], axis=1)
        out["time"] = float(g.attrs["TimeValue"])
        out["step"] = int(g.attrs["Step"])
        out["frame_attrs"] = dict(g.attrs)
        out["particle_spacing"] = float(f.attrs["particle_spacing"])
        out["params"] = json.loads(f.attrs["params"])
        out["scene"] = str(f.attrs["scene"])
        out["dim"] = int(f.attrs["dim"])
    return out
