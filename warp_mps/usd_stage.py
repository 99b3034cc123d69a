"""USD stage of a run (DESIGN.md): fluid as time-sampled UsdGeom.Points, walls as their own prim."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

__all__ = ["UsdStageWriter"]


def _colors(values: np.ndarray) -> np.ndarray:
    """Blue (low) to red (high), normalised per frame."""
    lo, hi = float(values.min(initial=0.0)), float(values.max(initial=1.0))
    t = np.clip((values - lo) / max(hi - lo, 1e-12), 0.0, 1.0)[:, None]
    return (1.0 - t) * np.array([0.1, 0.3, 0.9]) + t * np.array([0.9, 0.2, 0.1])


class UsdStageWriter:
    """Write frames to a .usd/.usdc (binary) or .usda stage at `fps` time codes per second."""

    def __init__(self, path: str | Path, *, scene, params, fps: float, color_by: str = "speed"):
        from pxr import Sdf, Usd, UsdGeom, Vt  # usd-core; imported here so HDF5-only runs do not need it

        self._Vt, self._Sdf = Vt, Sdf
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.stage = Usd.Stage.CreateNew(str(self.path))
        UsdGeom.SetStageUpAxis(self.stage, UsdGeom.Tokens.y)
        UsdGeom.SetStageMetersPerUnit(self.stage, 1.0)
        self.stage.SetTimeCodesPerSecond(fps)
        self.stage.SetFramesPerSecond(fps)
        self.stage.SetStartTimeCode(0)
        self.stage.GetRootLayer().customLayerData = {
            "warp_mps_params": params.to_json(),
            "scene": scene.name,
            "scene_options": json.dumps(scene.options.__dict__, sort_keys=True),
        }
        root = UsdGeom.Xform.Define(self.stage, "/World")
        self.stage.SetDefaultPrim(root.GetPrim())
        self._fluid_mask = scene.kinds == 0
        self.fluid = UsdGeom.Points.Define(self.stage, "/World/fluid")
        self.walls = UsdGeom.Points.Define(self.stage, "/World/walls")
        width = float(params.particle_spacing)
        walls = scene.positions[~self._fluid_mask]
        self.walls.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(walls.astype(np.float32)))
        self.walls.CreateWidthsAttr(Vt.FloatArray.FromNumpy(np.full(len(walls), width, np.float32)))
        self.walls.CreateDisplayColorAttr([(0.5, 0.5, 0.5)])
        self._width = Vt.FloatArray.FromNumpy(np.full(int(self._fluid_mask.sum()), width, np.float32))
        pv = UsdGeom.PrimvarsAPI(self.fluid.GetPrim())
        self._pressure = pv.CreatePrimvar("pressure", Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex)
        self._speed = pv.CreatePrimvar("speed", Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex)
        self._color = self.fluid.CreateDisplayColorPrimvar(UsdGeom.Tokens.vertex)
        self.color_by = color_by
        self.frames = 0

    def write_frame(self, snapshot: dict[str, np.ndarray], *, time: float) -> None:
        Vt = self._Vt
        k = self.frames
        m = self._fluid_mask
        x = snapshot["positions"][m].astype(np.float32)
        v = snapshot["velocities"][m].astype(np.float32)
        speed = np.linalg.norm(v, axis=1).astype(np.float32)
        pressure = snapshot["pressure"][m].astype(np.float32)
        self.fluid.GetPointsAttr().Set(Vt.Vec3fArray.FromNumpy(x), k)
        self.fluid.GetVelocitiesAttr().Set(Vt.Vec3fArray.FromNumpy(v), k)
        self.fluid.GetWidthsAttr().Set(self._width, k)
        self._pressure.Set(Vt.FloatArray.FromNumpy(pressure), k)
        self._speed.Set(Vt.FloatArray.FromNumpy(speed), k)
        field = pressure if self.color_by == "pressure" else speed
        self._color.Set(Vt.Vec3fArray.FromNumpy(_colors(field).astype(np.float32)), k)
        self.stage.SetEndTimeCode(k)
        self.frames += 1

    def close(self) -> None:
        if self.stage is not None:
            self.stage.GetRootLayer().Save()
            self.stage = None
