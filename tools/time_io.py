"""Cost of writing one frame to HDF5 (H5Part) and USD, for docs/io.md (issue 3, item 6).

A 2D still-water tank at small spacing gives ~100k particles; positions are jittered and velocities and
pressure filled with noise every frame, so neither writer sees repeated arrays. Times are medians over
--frames frames; the USD figure includes the stage's Save at the end shared out over the frames (the crate
is written once, on close).

    OPENBLAS_NUM_THREADS=1 python tools/time_io.py --particle-spacing 0.00064 --frames 10
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import warp as wp

from warp_mps import MPSParams, MPSSolver, build_scene
from warp_mps.h5part import H5PartWriter
from warp_mps.usd_stage import UsdStageWriter


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--particle-spacing", type=float, default=0.00064, help="l0 [m]")
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--usd-suffix", default=".usd", choices=(".usd", ".usda"))
    args = parser.parse_known_args()[0]
    wp.config.log_level = wp.LOG_WARNING
    params = MPSParams(dim=2, particle_spacing=args.particle_spacing)
    scene = build_scene("still_water", params)
    solver = MPSSolver(scene, params, device=args.device)
    rng = np.random.default_rng(0)
    n = scene.particle_count
    h5_times, usd_times, snap_times = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        h5 = H5PartWriter(Path(tmp) / "io.h5", scene=scene, params=params, device=str(solver.device))
        usd = UsdStageWriter(Path(tmp) / f"io{args.usd_suffix}", scene=scene, params=params, fps=50.0)
        for k in range(args.frames):
            # new values every frame, as in a run: USD's crate stores an array equal to the last sample once
            jitter = rng.normal(0.0, 0.01 * args.particle_spacing, (n, 3)) * (scene.kinds == 0)[:, None]
            solver.positions.assign((scene.positions + jitter).astype(np.float32))
            solver.velocities.assign(rng.normal(0.0, 0.1, (n, 3)).astype(np.float32))
            solver.pressure.assign(rng.uniform(0.0, 2000.0, n).astype(np.float32))
            t0 = time.perf_counter()
            snap = solver.snapshot()
            t1 = time.perf_counter()
            h5.write_frame(snap, time=0.02 * k, step=k, attrs={"last_max_speed": 0.0})
            t2 = time.perf_counter()
            usd.write_frame(snap, time=0.02 * k, frame=k)
            t3 = time.perf_counter()
            snap_times.append(t1 - t0)
            h5_times.append(t2 - t1)
            usd_times.append(t3 - t2)
        t0 = time.perf_counter()
        usd.close()
        save = time.perf_counter() - t0
        h5.close()
        usd_size = (Path(tmp) / f"io{args.usd_suffix}").stat().st_size
        h5_size = (Path(tmp) / "io.h5").stat().st_size
    snap_s, h5_s, usd_s = (statistics.median(v) for v in (snap_times, h5_times, usd_times))
    usd_total = usd_s + save / args.frames
    print(f"{n} particles ({scene.fluid_count} fluid), l0 = {args.particle_spacing:g} m, {args.frames} frames")
    print(f"snapshot (device -> host)   {snap_s * 1e3:7.1f} ms")
    print(f"HDF5 write + flush          {h5_s * 1e3:7.1f} ms   ({h5_size / args.frames / 1e6:.1f} MB/frame)")
    print(
        f"USD{args.usd_suffix} set + save/frame     {usd_total * 1e3:7.1f} ms   "
        f"(set {usd_s * 1e3:.1f} ms, save {save * 1e3:.0f} ms in all; {usd_size / args.frames / 1e6:.1f} MB/frame)"
    )
    print(f"both formats, per frame     {(snap_s + h5_s + usd_total) * 1e3:7.1f} ms")


if __name__ == "__main__":
    main()
