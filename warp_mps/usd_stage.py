"""USD stage of a run (DESIGN.md): fluid as time-sampled UsdGeom.Points, walls as their own prim.

Prims: `/World` (default prim, Xform), `/World/fluid` (Points: points, velocities, widths, displayColor
and the primvars `pressure` [Pa] and `speed` [m/s], all time-sampled, one time code per frame),
`/World/walls` (Points, not time-sampled: the scenes' walls are fixed) and, with `surface_mesh=True`
(3D), `/World/surface` (Mesh of the free surface per frame, warp_mps.surface_mesh). The format follows
the extension: `.usd`/`.usdc` binary crate, `.usda` text.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

__all__ = ["UsdStageWriter", "COLOR_FIELDS"]

COLOR_FIELDS = ("speed", "pressure")
"""Fields displayColor can show."""


def _colors(values: np.ndarray) -> np.ndarray:
    """Blue (low) to red (high), normalised per frame."""
    lo, hi = float(values.min(initial=0.0)), float(values.max(initial=1.0))
    t = np.clip((values - lo) / max(hi - lo, 1e-12), 0.0, 1.0)[:, None]
    return (1.0 - t) * np.array([0.1, 0.3, 0.9]) + t * np.array([0.9, 0.2, 0.1])


class UsdStageWriter:
    """Write frames to a .usd/.usdc (binary) or .usda (text) stage at `fps` time codes per second.

    Args:
        path: the stage file; its extension picks the format.
        scene, params: the run's Scene and MPSParams (customLayerData).
        fps: time codes per second (1 / frame interval [s]).
        color_by: field of displayColor, one of COLOR_FIELDS.
        surface_mesh: also write `/World/surface`, a free-surface mesh per frame (3D scenes only).
        device: Warp device of the surface mesh's splat and marching cubes.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        scene,
        params,
        fps: float,
        color_by: str = "speed",
        surface_mesh: bool = False,
        device=None,
    ):
        from pxr import Sdf, Usd, UsdGeom, Vt  # usd-core; imported here so HDF5-only runs do not need it

        if color_by not in COLOR_FIELDS:
            raise ValueError(f"color_by = {color_by!r}: allowed values are {', '.join(COLOR_FIELDS)}")
        if surface_mesh and scene.dim != 3:
            raise ValueError(f"surface_mesh: needs a 3D scene, {scene.name} is {scene.dim}D")
        self._Vt, self._Sdf = Vt, Sdf
        self.path = Path(path)
        if self.path.suffix not in (".usd", ".usdc", ".usda"):
            raise ValueError(f"USD path {self.path}: extension must be .usd, .usdc or .usda")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.exists():
            self.path.unlink()  # CreateNew refuses a layer that is already open or on disk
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
            "frame_dt": 1.0 / fps,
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
        self.walls.CreateExtentAttr(UsdGeom.PointBased.ComputeExtent(self.walls.GetPointsAttr().Get()))
        self._width_value = width
        self._width = Vt.FloatArray.FromNumpy(np.full(int(self._fluid_mask.sum()), width, np.float32))
        self.fluid.CreateWidthsAttr()
        self.fluid.SetWidthsInterpolation(UsdGeom.Tokens.vertex)
        pv = UsdGeom.PrimvarsAPI(self.fluid.GetPrim())
        self._pressure = pv.CreatePrimvar("pressure", Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex)
        self._speed = pv.CreatePrimvar("speed", Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex)
        self._color = self.fluid.CreateDisplayColorPrimvar(UsdGeom.Tokens.vertex)
        self.color_by = color_by
        self.mesher = None
        if surface_mesh:
            from .surface_mesh import SurfaceMesher

            self.mesher = SurfaceMesher(params.particle_spacing, device=device)
            self.surface = UsdGeom.Mesh.Define(self.stage, "/World/surface")
            self.surface.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
            self.surface.CreateDisplayColorAttr([(0.2, 0.45, 0.9)])
        self.frames = 0
        self._first_code = None

    def write_frame(self, snapshot: dict[str, np.ndarray], *, time: float, frame: int | None = None) -> None:
        """Write one frame at time code `frame` (default: the next one after the last written).

        Args:
            snapshot: MPSSolver.snapshot() (positions [m], velocities [m/s], pressure [Pa], ...).
            time: simulated time [s] (time code = frame = time * fps for the runs of the CLI).
            frame: time code of the frame; a restart passes the frame number of the run it continues.
        """
        from pxr import UsdGeom

        Vt = self._Vt
        k = self.frames if frame is None else int(frame)
        # the snapshot's kinds where it has them: a scene with inflow/outflow changes its fluid set every frame
        m = np.asarray(snapshot["kinds"]) == 0 if "kinds" in snapshot else self._fluid_mask
        x = snapshot["positions"][m].astype(np.float32)
        v = snapshot["velocities"][m].astype(np.float32)
        speed = np.linalg.norm(v, axis=1).astype(np.float32)
        pressure = snapshot["pressure"][m].astype(np.float32)
        points = Vt.Vec3fArray.FromNumpy(x)
        self.fluid.GetPointsAttr().Set(points, k)
        self.fluid.GetVelocitiesAttr().Set(Vt.Vec3fArray.FromNumpy(v), k)
        if len(self._width) != len(x):
            self._width = Vt.FloatArray.FromNumpy(np.full(len(x), self._width_value, np.float32))
        self.fluid.GetWidthsAttr().Set(self._width, k)
        if len(x):
            self.fluid.GetExtentAttr().Set(Vt.Vec3fArray.FromNumpy(np.stack([x.min(axis=0), x.max(axis=0)])), k)
        self._pressure.Set(Vt.FloatArray.FromNumpy(pressure), k)
        self._speed.Set(Vt.FloatArray.FromNumpy(speed), k)
        field = pressure if self.color_by == "pressure" else speed
        self._color.Set(Vt.Vec3fArray.FromNumpy(_colors(field).astype(np.float32)), k)
        if self.mesher is not None:
            verts, faces = self.mesher.extract(x)
            mesh_points = Vt.Vec3fArray.FromNumpy(verts)
            self.surface.GetPointsAttr().Set(mesh_points, k)
            self.surface.GetFaceVertexCountsAttr().Set(Vt.IntArray.FromNumpy(np.full(len(faces), 3, np.int32)), k)
            self.surface.GetFaceVertexIndicesAttr().Set(Vt.IntArray.FromNumpy(faces.reshape(-1)), k)
            self.surface.GetExtentAttr().Set(UsdGeom.PointBased.ComputeExtent(mesh_points), k)
        if self._first_code is None:
            self._first_code = k
            self.stage.SetStartTimeCode(k)
        self.stage.SetEndTimeCode(k)
        self.frames += 1

    def close(self) -> None:
        if self.stage is not None:
            self.stage.GetRootLayer().Save()
            self.stage = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
