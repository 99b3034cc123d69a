"""Wave breaking on a slope (paper 4.2, Koshizuka, Nobe & Oka 1998), 2D MPS; ~3 min on --device cpu.

A wall at the left end of a tank moves with the kinematics of a second-order Stokes wave (or as a piston
or a flap, --wavemaker) and sends waves of height H and period T over a flat bed onto a uniform slope,
where they steepen and break. Frames go to a USD stage (`--stage-path`, `None` to skip) and optionally
to HDF5 (`--h5`).
"""

import argparse

import warp as wp

import warp_mps
from warp_mps.outputs import FrameOutputs
from warp_mps.run import play_example
from warp_mps.scenes import build_scene


class Example:
    def __init__(
        self,
        stage_path="wave_breaking.usd",
        *,
        resolution=15,
        fps=30,
        h5_path=None,
        verbose=False,
        **scene_options,
    ):
        self.frame_dt = 1.0 / fps
        depth = scene_options.get("water_depth", 0.15)
        self.params = warp_mps.MPSParams(dim=2, particle_spacing=depth / resolution)
        self.scene = build_scene("wave_breaking", self.params, **scene_options)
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
            print(f"frame {self.frame}: t = {self.sim_time:.3f} s, CG {stats.cg_iterations} it")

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
        default="wave_breaking.usd",
        help="Path to the output USD file.",
    )
    parser.add_argument("--num-frames", type=int, default=180, help="Total number of frames (at --fps).")
    parser.add_argument("--fps", type=int, default=30, help="Frames per simulated second.")
    parser.add_argument("--resolution", type=int, default=15, help="Particles over the still-water depth (h / l0).")
    parser.add_argument("--wave-height", type=float, default=0.06, help="H [m].")
    parser.add_argument("--wave-period", type=float, default=1.2, help="T [s].")
    parser.add_argument("--slope", type=float, default=0.2, help="tan(beta) of the beach.")
    parser.add_argument("--wavemaker", choices=("stokes2", "piston", "flap"), default="stokes2")
    parser.add_argument("--h5", type=str, default=None, help="Also write frames to this HDF5 (H5Part) file.")
    parser.add_argument("--verbose", action="store_true", help="Print per-frame information.")

    args = parser.parse_known_args()[0]
    wp.config.log_level = wp.LOG_INFO if args.verbose else wp.LOG_WARNING

    with wp.ScopedDevice(args.device):
        example = Example(
            stage_path=args.stage_path,
            resolution=args.resolution,
            fps=args.fps,
            h5_path=args.h5,
            verbose=args.verbose,
            wave_height=args.wave_height,
            wave_period=args.wave_period,
            slope=args.slope,
            wavemaker=args.wavemaker,
        )
        play_example(example, args.num_frames, desc="wave breaking", quiet=args.verbose)
