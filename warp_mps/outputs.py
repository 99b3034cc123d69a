"""The frame writers of one run, HDF5 and/or USD, fed from the solver: shared by the CLI and the examples."""

from __future__ import annotations

from .h5part import H5PartWriter

__all__ = ["FrameOutputs"]


class FrameOutputs:
    """Write a frame of `solver` to every requested file; paths left None are skipped.

    HDF5 frames carry `last_max_speed`, the Courant state a restart needs (warp_mps.restart).
    """

    def __init__(
        self,
        solver,
        *,
        fps: float,
        h5: str | None = None,
        usd: str | None = None,
        h5_append: bool = False,
        usd_color: str = "speed",
        usd_surface: bool = False,
    ):
        scene, params = solver.scene, solver.params
        self.h5 = (
            H5PartWriter(h5, scene=scene, params=params, device=str(solver.device), append=h5_append) if h5 else None
        )
        self.usd = None
        if usd:
            from .usd_stage import UsdStageWriter  # usd-core only when a stage is asked for

            self.usd = UsdStageWriter(
                usd,
                scene=scene,
                params=params,
                fps=fps,
                color_by=usd_color,
                surface_mesh=usd_surface,
                device=solver.device,
            )

    @property
    def active(self) -> bool:
        return self.h5 is not None or self.usd is not None

    def write(self, solver, frame: int, *, skip_h5: bool = False) -> None:
        """Frame `frame` (time code of the USD stage) from the solver's current state."""
        if not self.active:
            return
        snap = solver.snapshot()
        if self.h5 is not None and not skip_h5:
            attrs = {"last_max_speed": solver._last_max_speed}
            self.h5.write_frame(snap, time=solver.time, step=solver.step_index, attrs=attrs)
        if self.usd is not None:
            self.usd.write_frame(snap, time=solver.time, frame=frame)

    def close(self) -> None:
        for writer in (self.h5, self.usd):
            if writer is not None:
                writer.close()
