"""HDF5 frames in the H5Part layout of DESIGN.md, readable by ParaView's H5Part reader and h5py.

Each frame is one group /Step#K written whole and flushed before the call returns, so a run
killed at any point leaves a readable file that holds every finished frame.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from . import __version__

__all__ = ["H5PartWriter", "read_frame", "frame_count"]


class H5PartWriter:
    """Append frames of one run to `path` (overwritten)."""

    def __init__(self, path: str | Path, *, scene, params, device: str):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = h5py.File(self.path, "w", libver="latest")
        attrs = self._file.attrs
        attrs["scene"] = scene.name
        attrs["dim"] = scene.dim
        attrs["particle_spacing"] = params.particle_spacing
        attrs["params"] = params.to_json()
        attrs["scene_options"] = json.dumps(scene.options.__dict__, sort_keys=True)
        attrs["warp_mps_version"] = __version__
        attrs["device"] = str(device)
        self._kinds = scene.kinds.astype(np.int8)
        self._ids = np.arange(scene.particle_count, dtype=np.int64)
        self.frames = 0
        self._file.flush()

    def write_frame(self, snapshot: dict[str, np.ndarray], *, time: float, step: int) -> None:
        """Write one frame from MPSSolver.snapshot() and flush it to disk."""
        g = self._file.create_group(f"Step#{self.frames}")
        g.attrs["TimeValue"] = float(time)
        g.attrs["Step"] = int(step)
        x = snapshot["positions"]
        v = snapshot["velocities"]
        for axis, name in enumerate("xyz"):
            g.create_dataset(name, data=np.ascontiguousarray(x[:, axis], dtype=np.float32))
            g.create_dataset(f"velocity_{axis}", data=np.ascontiguousarray(v[:, axis], dtype=np.float32))
        g.create_dataset("pressure", data=snapshot["pressure"].astype(np.float32))
        g.create_dataset("number_density", data=snapshot["number_density"].astype(np.float32))
        g.create_dataset("kind", data=self._kinds)
        g.create_dataset("id", data=snapshot.get("ids", self._ids).astype(np.int64))
        g.create_dataset("free_surface", data=snapshot["free_surface"].astype(np.uint8))
        if "temperature" in snapshot:
            g.create_dataset("temperature", data=snapshot["temperature"].astype(np.float32))
        self.frames += 1
        self._file.flush()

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
        return sum(1 for k in f if k.startswith("Step#"))


def read_frame(path: str | Path, k: int) -> dict:
    """Frame k as a dict of numpy arrays plus 'time' [s] and 'step'; positions as an (N, 3) array."""
    with h5py.File(path, "r") as f:
        g = f[f"Step#{k}"]
        out = {name: g[name][()] for name in g}
        out["positions"] = np.stack([out["x"], out["y"], out["z"]], axis=1)
        out["velocities"] = np.stack([out["velocity_0"], out["velocity_1"], out["velocity_2"]], axis=1)
        out["time"] = float(g.attrs["TimeValue"])
        out["step"] = int(g.attrs["Step"])
        out["particle_spacing"] = float(f.attrs["particle_spacing"])
        out["params"] = json.loads(f.attrs["params"])
        out["scene"] = str(f.attrs["scene"])
    return out
