"""Draw frames of an HDF5 run with matplotlib (2D: particles coloured by a field; 3D: x-y projection)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .h5part import frame_count, read_frame

__all__ = ["draw_frames"]

FIELDS = {
    "pressure": ("pressure [Pa]", lambda f: f["pressure"]),
    "speed": ("speed [m/s]", lambda f: np.linalg.norm(f["velocities"], axis=1)),
    "number_density": ("n", lambda f: f["number_density"]),
}


def draw_frames(h5_path: str | Path, frames: list[int], png: str | Path, *, color: str = "pressure") -> Path:
    """One panel per frame in a row, fluid coloured by `color`, walls grey; returns the PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if color not in FIELDS:
        raise ValueError(f"color = {color!r}: allowed values are {', '.join(FIELDS)}")
    count = frame_count(h5_path)
    frames = [k if k >= 0 else count + k for k in frames]
    for k in frames:
        if not 0 <= k < count:
            raise ValueError(f"frame {k}: {h5_path} holds frames 0..{count - 1}")
    data = [read_frame(h5_path, k) for k in frames]
    label, get = FIELDS[color]
    values = [get(d)[d["kind"] == 0] for d in data]
    vmax = max(float(np.percentile(v, 99)) for v in values) or 1.0
    fig, axes = plt.subplots(1, len(frames), figsize=(3.6 * len(frames), 3.4), squeeze=False)
    l0 = data[0]["particle_spacing"]
    for ax, d, v in zip(axes[0], data, values, strict=True):
        x = d["positions"]
        fluid = d["kind"] == 0
        size = max(0.5, (72 * 3.0 * l0 / (x[:, 0].max() - x[:, 0].min())) ** 2)
        ax.scatter(x[~fluid, 0], x[~fluid, 1], s=size, c="0.6", marker="s", linewidths=0)
        sc = ax.scatter(x[fluid, 0], x[fluid, 1], s=size, c=v, cmap="viridis", vmin=0.0, vmax=vmax, linewidths=0)
        ax.set_aspect("equal")
        ax.set_title(f"t = {d['time']:.2f} s", fontsize=9)
        ax.tick_params(labelsize=7)
    fig.colorbar(sc, ax=axes[0].tolist(), shrink=0.8, label=label)
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return png
