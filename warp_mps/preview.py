"""Draw frames of a run's HDF5 or USD output with matplotlib (2D: particles coloured by a field; 3D: a side
view, the x-y projection with the nearest particles drawn last)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .h5part import frame_count, read_frame

__all__ = ["draw_frames", "load_frames", "FIELDS"]

FIELDS = {
    "pressure": "pressure [Pa]",
    "speed": "speed [m/s]",
    "number_density": "number density n [-]",
}


def _h5_frames(path: Path, frames: list[int]) -> list[dict]:
    count = frame_count(path)
    out = []
    for k in frames:
        if not -count <= k < count:
            raise ValueError(f"frame {k}: {path} holds frames 0..{count - 1} (or -{count}..-1 from the end)")
        d = read_frame(path, k)
        fluid = d["kind"] == 0
        out.append(
            {
                "time": d["time"],
                "fluid": d["positions"][fluid],
                "walls": d["positions"][~fluid],
                "pressure": d["pressure"][fluid],
                "speed": np.linalg.norm(d["velocities"][fluid], axis=1),
                "number_density": d["number_density"][fluid],
                "particle_spacing": d["particle_spacing"],
                "dim": d["dim"],
            }
        )
    return out


def _usd_frames(path: Path, frames: list[int]) -> list[dict]:
    from pxr import Usd, UsdGeom

    stage = Usd.Stage.Open(str(path))
    if stage is None:
        raise ValueError(f"{path}: not a readable USD stage")
    fluid = UsdGeom.Points(stage.GetPrimAtPath("/World/fluid"))
    if not fluid:
        raise ValueError(f"{path}: no /World/fluid points prim (not a warp-mps stage)")
    params = json.loads(stage.GetRootLayer().customLayerData.get("warp_mps_params", "{}"))
    codes = [int(c) for c in fluid.GetPointsAttr().GetTimeSamples()]
    walls_prim = UsdGeom.Points(stage.GetPrimAtPath("/World/walls"))
    walls = np.asarray(walls_prim.GetPointsAttr().Get()) if walls_prim else np.zeros((0, 3))
    pv = UsdGeom.PrimvarsAPI(fluid.GetPrim())
    fps = stage.GetTimeCodesPerSecond()
    out = []
    for k in frames:
        if not -len(codes) <= k < len(codes):
            raise ValueError(f"frame {k}: {path} holds frames 0..{len(codes) - 1} (or -{len(codes)}..-1 from the end)")
        code = codes[k]
        x = np.asarray(fluid.GetPointsAttr().Get(code))
        speed = pv.GetPrimvar("speed").Get(code)
        pressure = pv.GetPrimvar("pressure").Get(code)
        out.append(
            {
                "time": code / fps,
                "fluid": x,
                "walls": walls,
                "pressure": np.asarray(pressure) if pressure is not None else np.zeros(len(x)),
                "speed": np.asarray(speed) if speed is not None else np.zeros(len(x)),
                "number_density": None,
                "particle_spacing": float(params.get("particle_spacing", 0.01)),
                "dim": int(params.get("dim", 2 if np.all(x[:, 2] == 0) else 3)),
            }
        )
    return out


def load_frames(path: str | Path, frames: list[int]) -> list[dict]:
    """Frames of an .h5 (H5Part) or .usd/.usdc/.usda output as dicts of fluid/wall positions and fields.

    Frame indices count from 0; negative ones from the end.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    if path.suffix in (".h5", ".hdf5", ".h5part"):
        return _h5_frames(path, frames)
    if path.suffix in (".usd", ".usdc", ".usda"):
        return _usd_frames(path, frames)
    raise ValueError(f"{path}: unknown extension {path.suffix!r} (expected .h5, .usd, .usdc or .usda)")


def draw_frames(path: str | Path, frames: list[int], png: str | Path, *, color: str = "pressure") -> Path:
    """One panel per frame in a row, fluid coloured by `color` (one scale for all panels), walls grey.

    Returns the PNG path.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if color not in FIELDS:
        raise ValueError(f"color = {color!r}: allowed values are {', '.join(FIELDS)}")
    if not frames:
        raise ValueError("no frame requested")
    data = load_frames(path, frames)
    if any(d[color] is None for d in data):
        raise ValueError(f"color = {color!r}: {path} does not store it (USD stages hold pressure and speed)")
    values = [np.asarray(d[color], dtype=np.float64) for d in data]
    vmax = max(float(np.percentile(v, 99)) if len(v) else 0.0 for v in values) or 1.0
    vmin = 0.0 if color != "number_density" else min(float(v.min()) for v in values if len(v))
    all_x = np.concatenate([np.concatenate([d["fluid"], d["walls"]]) for d in data])
    lo, hi = all_x.min(axis=0), all_x.max(axis=0)
    width_in = 3.6 * max(1.0, (hi[0] - lo[0]) / max(hi[1] - lo[1], 1e-9) / 1.6)
    fig, axes = plt.subplots(1, len(frames), figsize=(width_in * len(frames), 3.4), squeeze=False)
    l0 = data[0]["particle_spacing"]
    sc = None
    for ax, d, v in zip(axes[0], data, values, strict=True):
        # marker area [pt^2] of one particle spacing at the figure's scale
        size = max(0.5, (72 * width_in * 0.8 * l0 / max(hi[0] - lo[0], 1e-9)) ** 2)
        fluid, walls = d["fluid"], d["walls"]
        if d["dim"] == 3:  # side view: draw far (small z) particles first so the near ones cover them
            order = np.argsort(fluid[:, 2])
            fluid, v = fluid[order], v[order]
            walls = walls[walls[:, 2] <= walls[:, 2].min() + 0.5 * l0] if len(walls) else walls
        ax.scatter(walls[:, 0], walls[:, 1], s=size, c="0.65", marker="s", linewidths=0)
        sc = ax.scatter(fluid[:, 0], fluid[:, 1], s=size, c=v, cmap="viridis", vmin=vmin, vmax=vmax, linewidths=0)
        ax.set_xlim(lo[0] - l0, hi[0] + l0)
        ax.set_ylim(lo[1] - l0, hi[1] + l0)
        ax.set_aspect("equal")
        ax.set_title(f"t = {d['time']:.2f} s", fontsize=9)
        ax.set_xlabel("x [m]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0][0].set_ylabel("y [m]", fontsize=8)
    fig.colorbar(sc, ax=axes[0].tolist(), shrink=0.8, label=FIELDS[color])
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return png
