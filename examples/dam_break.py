"""Dam break: a water column collapses in a tank (Koshizuka & Oka 1996), 2D MPS; ~1 min on --device cpu.

The column (a = 0.146 m wide, 2a high) stands against the left wall of a tank 4a wide. It collapses,
runs along the bed, climbs the right wall and falls back (paper Fig. 7). Frames go to a USD stage
(`--stage-path`, `None` to skip) and optionally to HDF5 (`--h5`).
"""

import argparse

import warp as wp

import warp_mps
from warp_mps.outputs import FrameOutputs
from warp_mps.run import play_example
from warp_mps.scenes import build_scene


class Example:
    def __init__(self, stage_path="dam_break.usd", *, resolution=20, dim=2, fps=60, h5_path=None, verbose=False):
        self.frame_dt = 1.0 / fps
        self.params = warp_mps.MPSParams(dim=dim, particle_spacing=0.146 / resolution)
        self.scene = build_scene("dam_break", self.params)
        self.solver = warp_mps.MPSSolver(self.scene, self.params)
        self.sim_time = 0.0
        # USD stage (the example's renderer) and optional HDF5 frames
        self.outputs = FrameOutputs(self.solver, fps=fps, h5=h5_path, usd=stage_path)
        self.verbose = verbose
        self.frame = 0

    def step(self):
        """Advance one frame (several MPS steps at the Courant time step)."""
        target = (self.frame + 1) * self.frame_dt
        stats = self.solver.advance_to(target)
        self.sim_time = target
        self.frame += 1
        if self.verbose:
            print(
                f"frame {self.frame}: t = {self.sim_time:.3f} s, "
                f"CG {stats.cg_iterations} it, u_max {stats.max_speed:.2f} m/s"
            )

    def render(self):
        self.outputs.write(self.solver, self.frame)

    def close(self):
        self.outputs.close()


if __name__ == "__main__":
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", type=str, default=None, help="Override the default Warp device.")
    parser.add_argument(
        "--stage-path",
        type=lambda x: None if x == "None" else str(x),
        default="dam_break.usd",
        help="Path to the output USD file.",
    )
    parser.add_argument("--num-frames", type=int, default=60, help="Total number of frames (at --fps).")
    parser.add_argument("--fps", type=int, default=60, help="Frames per simulated second.")
    parser.add_argument("--resolution", type=int, default=20, help="Particles across the column width a (a / l0).")
    parser.add_argument("--dim", type=int, default=2, choices=(2, 3), help="Space dimension.")
    parser.add_argument("--h5", type=str, default=None, help="Also write frames to this HDF5 (H5Part) file.")
    parser.add_argument("--verbose", action="store_true", help="Print per-frame information.")

    args = parser.parse_known_args()[0]
    wp.config.log_level = wp.LOG_INFO if args.verbose else wp.LOG_WARNING

    with wp.ScopedDevice(args.device):
        example = Example(
            stage_path=args.stage_path,
            resolution=args.resolution,
            dim=args.dim,
            fps=args.fps,
            h5_path=args.h5,
            verbose=args.verbose,
        )
        play_example(example, args.num_frames, desc="dam break", quiet=args.verbose)
