"""Nucleate boiling (paper 4.3; Yoon, Koshizuka & Oka 2001; experiment of Han & Griffith 1965), 2D MPS with
lumped-vapour bubbles, phase change and surface tension; ~2 min on --device cpu.

Water at 1 atm, bulk 96 C, over a wall held at 110 C: the thermal boundary layer of the waiting period (pure
conduction, t_w from Han & Griffith's nucleation criterion) is taken as its exact solution, then a vapour bubble of
R_0 = 0.3 mm is placed on the wall (contact angle 45 deg at the heated wall). The bubble grows by evaporation at its
interface (docs/boiling.md, "The nucleate boiling scene (engineer C)"). Frames go to a USD stage (`--stage-path`,
`None` to skip), optionally to HDF5 (`--h5`) and to a PNG sequence (`--png-dir`: the particles coloured by
temperature); the bubble's equivalent radius is printed per frame with --verbose.
"""

import argparse
import math
import os

import warp as wp

import warp_mps
from warp_mps.boiling import EscapeRemoval, scene_params
from warp_mps.outputs import FrameOutputs
from warp_mps.run import play_example
from warp_mps.scenes import build_scene


class Example:
    def __init__(
        self,
        stage_path="nucleate_boiling.usd",
        *,
        resolution=60,
        fps=500,
        h5_path=None,
        png_dir=None,
        verbose=False,
        viscosity_factor=30.0,
        **scene_options,
    ):
        self.frame_dt = 1.0 / fps
        depth = scene_options.get("water_depth", 0.006)
        # surface tension, 45 deg at the heated wall, viscosity x factor, release time (docs/boiling.md)
        self.params = scene_params(depth / resolution, viscosity_factor=viscosity_factor)
        self.scene = build_scene("nucleate_boiling", self.params, **scene_options)
        self.solver = warp_mps.MPSSolver(self.scene, self.params)
        self.removal = EscapeRemoval(self.solver)  # liquid thrown above the side walls leaves (docs/boiling.md)
        self.sim_time = 0.0
        # USD stage (the example's renderer), optional HDF5 frames and PNG images
        self.outputs = FrameOutputs(self.solver, fps=fps, h5=h5_path, usd=stage_path)
        self.png_dir = png_dir
        if png_dir:
            os.makedirs(png_dir, exist_ok=True)
        self.verbose = verbose
        self.frame = 0

    def step(self):
        """Advance one frame: whole MPS steps at the solver's own dt until the frame time is reached (not shortened to
        land on it, as advance_to does: the start of this scene is sensitive to the step sequence, docs/boiling.md;
        stepped so, the run is tools/boiling_run.py's, step for step)."""
        target = (self.frame + 1) * self.frame_dt
        while self.solver.time < target - 1e-12:
            self.removal.apply()
            stats = self.solver.step()
        self.sim_time = self.solver.time
        self.frame += 1
        if self.verbose:
            bubbles = self.solver.bubbles.bubbles.values()
            r = max((math.sqrt(b.volume / math.pi) for b in bubbles), default=0.0)
            print(
                f"frame {self.frame}: t = {1e3 * self.sim_time:.1f} ms, R_eq = {1e3 * r:.3f} mm, "
                f"CG {stats.cg_iterations} it, removed above the walls {self.removal.count}"
            )

    def render(self):
        self.outputs.write(self.solver, self.frame)
        if self.png_dir:
            render_png(self.solver, os.path.join(self.png_dir, f"frame_{self.frame:04d}.png"), self.scene)

    def close(self):
        self.outputs.close()


def render_png(solver, path, scene):
    """The particles coloured by temperature [C] (96-110), walls grey, as one PNG (matplotlib, Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    snap = solver.snapshot()
    x, kinds, t = snap["positions"] * 1e3, snap["kinds"], snap["temperature"] - 273.15
    fluid = kinds == 0
    o = scene.options
    fig, ax = plt.subplots(figsize=(4, 4.4))
    ax.scatter(x[~fluid, 0], x[~fluid, 1], s=1, c="0.6", linewidths=0)
    sc = ax.scatter(
        x[fluid, 0],
        x[fluid, 1],
        s=2,
        c=t[fluid],
        cmap="coolwarm",
        vmin=o.bulk_temperature - 273.15,
        vmax=o.wall_temperature - 273.15,
        linewidths=0,
    )
    fig.colorbar(sc, ax=ax, label="T [C]", shrink=0.7)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"t = {1e3 * solver.time:.1f} ms")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", type=str, default=None, help="Override the default Warp device.")
    parser.add_argument(
        "--stage-path",
        type=lambda x: None if x == "None" else str(x),
        default="nucleate_boiling.usd",
        help="Path to the output USD file.",
    )
    parser.add_argument("--num-frames", type=int, default=20, help="Total number of frames (at --fps).")
    parser.add_argument("--fps", type=int, default=500, help="Frames per simulated second.")
    parser.add_argument("--resolution", type=int, default=60, help="Particles over the pool depth (6 mm / l0).")
    parser.add_argument("--wall-temperature", type=float, default=110.0, help="T_w [C].")
    parser.add_argument("--viscosity-factor", type=float, default=30.0, help="Liquid viscosity / water's.")
    parser.add_argument(
        "--band-refinement",
        type=float,
        default=1.0,
        help="l0 / h_0 of the thermal band: points concentrated in the wall's boundary layer (1: none).",
    )
    parser.add_argument("--h5", type=str, default=None, help="Also write frames to this HDF5 (H5Part) file.")
    parser.add_argument("--png-dir", type=str, default=None, help="Also write each frame as a PNG into this folder.")
    parser.add_argument("--verbose", action="store_true", help="Print per-frame information.")

    args = parser.parse_known_args()[0]
    wp.config.log_level = wp.LOG_INFO if args.verbose else wp.LOG_WARNING

    with wp.ScopedDevice(args.device):
        example = Example(
            stage_path=args.stage_path,
            resolution=args.resolution,
            fps=args.fps,
            h5_path=args.h5,
            png_dir=args.png_dir,
            verbose=args.verbose,
            viscosity_factor=args.viscosity_factor,
            wall_temperature=273.15 + args.wall_temperature,
            band_refinement=args.band_refinement,
        )
        play_example(example, args.num_frames, desc="nucleate boiling", quiet=args.verbose)
