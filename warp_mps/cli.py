"""Command line: `python -m warp_mps run SCENE ...` (DESIGN.md, Command line)."""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
import time
import typing
from pathlib import Path

from .params import PRESETS, MPSParams, ParameterError
from .scenes import SCENES, scene_option_names

__all__ = ["main", "parse_set_options"]


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value}: must be >= 1")
    return value


def _coerce(name: str, text: str, kind) -> typing.Any:
    try:
        if kind is bool:
            if text.lower() in ("1", "true", "yes", "on"):
                return True
            if text.lower() in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if kind is int:
            return int(text)
        if kind is str:
            return text
        return float(text)
    except ValueError:
        raise ParameterError(f"--set {name}={text}: expected a value of type {kind.__name__}") from None


_TYPE_OF = {"float": float, "int": int, "bool": bool, "str": str}


def _field_types(cls) -> dict:
    """Field name -> the Python type a `--set` text is coerced to (float where the annotation is unusual)."""
    return {f.name: _TYPE_OF.get(str(f.type), float) for f in dataclasses.fields(cls)}


def _split_set_item(item: str) -> tuple[str, str]:
    if "=" not in item:
        raise ParameterError(f"--set {item!r}: expected KEY=VALUE")
    key, text = item.split("=", 1)
    return key.strip(), text.strip()


def parse_param_options(items: list[str]) -> dict:
    """`--set KEY=VALUE` items as MPSParams fields, typed as the fields are; unknown keys refused (for the tools whose
    scenes have no options of their own)."""
    param_types = _field_types(MPSParams)
    params = {}
    for item in items:
        key, text = _split_set_item(item)
        if key not in param_types:
            raise ParameterError(f"--set {key}: unknown key; parameters: {', '.join(param_types)}")
        params[key] = _coerce(key, text, param_types[key])
    return params


def add_run_options(parser: argparse.ArgumentParser, subject: str = "the run") -> None:
    """The options the bubble tools of issue 9 share (tools/bubble_rise.py, taylor_bubble.py, rayleigh_taylor.py):
    --surface-tension, --set, --device, --wall-limit and --pickle; read them with run_changes and wall_time_stop."""
    parser.add_argument("--surface-tension", type=float, default=0.0, help=f"sigma [N/m] on {subject} (0 = off)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help=f"MPSParams field on {subject}")
    parser.add_argument("--device", default="cpu", help="Warp device (cpu, cuda:0)")
    parser.add_argument(
        "--wall-limit", type=float, default=0.0, help=f"[s] of wall time, then {subject} stops (0: none)"
    )
    parser.add_argument("--pickle", default="", help="also save the run's histories and frames to this pickle")


def run_changes(args: argparse.Namespace) -> dict:
    """The MPSParams changes of add_run_options' --set items, with --surface-tension's sigma when it is on."""
    changes = parse_param_options(args.set)
    if args.surface_tension > 0.0:
        changes["surface_tension"] = args.surface_tension
    return changes


def comma_floats(text: str) -> list[float]:
    """An argparse `type`: "a,b,c" as a list of floats, at least one (tools/roof_ensemble.py, rise_roof_flow.py)."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"{text!r}: expected comma-separated numbers") from e
    if not values:
        raise argparse.ArgumentTypeError(f"{text!r}: expected at least one number")
    return values


def wall_time_stop(limit: float):
    """A `stop` callable for the runs' loops: True once `limit` [s] of wall time have passed since this call; None
    (never stop) for limit <= 0."""
    if limit <= 0.0:
        return None
    start = time.time()
    return lambda: time.time() - start > limit


def parse_set_options(scene: str, items: list[str]) -> tuple[dict, dict]:
    """Split `--set KEY=VALUE` items into (MPSParams fields, scene options), typed; unknown keys refused."""
    param_types = _field_types(MPSParams)
    scene_keys = scene_option_names(scene)
    scene_types = _field_types(SCENES[scene][1])
    params, options = {}, {}
    for item in items:
        key, text = _split_set_item(item)
        if key in scene_keys:
            options[key] = _coerce(key, text, scene_types[key])
        elif key in param_types:
            params[key] = _coerce(key, text, param_types[key])
        else:
            raise ParameterError(
                f"--set {key}: unknown key; scene {scene} options: {', '.join(scene_keys)}; "
                f"parameters: {', '.join(param_types)}"
            )
    return params, options


def _run(args) -> int:
    import warp as wp
    from tqdm import tqdm

    from .outputs import FrameOutputs
    from .run import simulate
    from .scenes import build_scene
    from .solver import MPSSolver, SimulationDiverged

    overrides, options = parse_set_options(args.scene, args.set or [])
    base = dict(PRESETS[args.preset])
    base.update(overrides)
    if args.particle_spacing is not None:
        base["particle_spacing"] = args.particle_spacing
    params = MPSParams(dim=args.dim, **base)
    scene = build_scene(args.scene, params, **options)
    if args.usd_surface and not args.usd:
        raise ParameterError("--usd-surface: needs --usd PATH")
    if args.usd_surface and params.dim != 3:
        raise ParameterError(f"--usd-surface: the surface mesh needs a 3D run (--dim 3), this one is {params.dim}D")
    restart = None
    if args.restart_from:
        from .restart import load_restart

        restart = load_restart(args.restart_from, scene=scene, params=params)
        if restart.time >= args.end_time - 1e-12:
            raise ParameterError(
                f"--end-time {args.end_time:g}: the restart file {args.restart_from} ends at t = {restart.time:g} s; "
                "the end time must be later"
            )
    wp.config.log_level = wp.LOG_INFO if args.verbose else wp.LOG_WARNING
    wp.init()
    solver = MPSSolver(scene, params, device=args.device)
    append = False
    if restart is not None:
        from .restart import restore_solver

        restore_solver(solver, restart)
        append = bool(args.h5) and Path(args.h5).resolve() == Path(args.restart_from).resolve()
    outputs = FrameOutputs(
        solver,
        fps=1.0 / args.frame_dt,
        h5=args.h5,
        usd=args.usd,
        h5_append=append,
        usd_color=args.usd_color,
        usd_surface=args.usd_surface,
    )
    last_frame = {"time": None, "first": True}

    def on_frame(s, k):
        last_frame["time"] = s.time
        first, last_frame["first"] = last_frame["first"], False
        outputs.write(s, k, skip_h5=first and append)  # a restart frame appended to its own file is already there

    bar = tqdm(
        total=args.end_time,
        unit="s",
        disable=args.quiet,
        bar_format="{l_bar}{bar}| {n:.4f}/{total:.4f} s [{elapsed}<{remaining}{postfix}]",
    )
    state = {"t0": None, "steps": 0}

    def on_step(st):
        if state["t0"] is None:
            state["t0"] = time.perf_counter()
        state["steps"] += 1
        bar.update(st.time - bar.n)
        if state["steps"] % 10 == 0:
            rate = state["steps"] / max(time.perf_counter() - state["t0"], 1e-9)
            bar.set_postfix_str(f"{rate:.1f} steps/s, CG {st.cg_iterations} it, dt {st.dt:.2e} s", refresh=False)

    print(
        f"warp-mps: {scene.name} {params.dim}D, {scene.particle_count} particles ({scene.fluid_count} fluid), "
        f"l0 = {params.particle_spacing:g} m, device {solver.device}",
        file=sys.stderr,
    ) if not args.quiet else None
    try:
        summary = simulate(solver, end_time=args.end_time, frame_dt=args.frame_dt, on_frame=on_frame, on_step=on_step)
    except SimulationDiverged as err:
        bar.close()
        written = (
            f"frames up to t = {last_frame['time']:.4g} s are on disk" if outputs.active else "no output requested"
        )
        print(f"error: {err} ({written})", file=sys.stderr)
        return 3
    finally:
        outputs.close()
    bar.close()
    if not args.quiet:
        print(
            f"done: {summary.steps} steps, {summary.frames} frames in {summary.wall_seconds:.1f} s "
            f"({summary.seconds_per_step * 1e3:.1f} ms/step, "
            f"mean CG {summary.cg_iterations / max(summary.steps, 1):.1f} it, "
            f"{summary.cg_unconverged_steps} steps at the CG cap)",
            file=sys.stderr,
        )
    return 0


def _preview(args) -> int:
    from .preview import draw_frames

    frames = []
    for item in args.frame or ["-1"]:
        for text in item.split(","):
            try:
                frames.append(int(text))
            except ValueError:
                raise ParameterError(f"--frame {text!r}: expected an integer frame index") from None
    png = draw_frames(args.file, frames, args.png, color=args.color)
    print(f"wrote {png}", file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m warp_mps", description="MPS (Koshizuka & Oka) on NVIDIA Warp")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scene", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    run.add_argument("scene", choices=sorted(SCENES))
    run.add_argument("--device", default=None, help="Warp device: cpu, cuda:0, ...")
    run.add_argument("--dim", type=int, default=2, choices=(2, 3))
    run.add_argument("--particle-spacing", type=float, default=None, help="l0 [m]")
    run.add_argument("--end-time", type=float, default=1.0, help="[s]")
    run.add_argument("--frame-dt", type=float, default=0.02, help="simulated time between frames [s]")
    run.add_argument("--h5", default=None, help="HDF5 (H5Part) output path")
    run.add_argument("--usd", default=None, help="USD stage output path (.usd binary, .usda text)")
    run.add_argument("--usd-color", default="speed", choices=("speed", "pressure"), help="field of displayColor")
    run.add_argument(
        "--usd-surface", action="store_true", help="3D: also a free-surface mesh per frame in the USD stage"
    )
    run.add_argument(
        "--restart-from",
        default=None,
        metavar="H5",
        help="continue from the last frame of this HDF5 file (same scene and parameters); "
        "--h5 naming the same file appends to it",
    )
    run.add_argument("--preset", default="default", choices=sorted(PRESETS), help="parameter set")
    run.add_argument("--set", action="append", metavar="KEY=VALUE", help="scene option or MPSParams field")
    run.add_argument("--quiet", action="store_true")
    run.add_argument("--verbose", action="store_true", help="Warp's module-load messages")
    bench = sub.add_parser(
        "bench", help="time each stage of the step", formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    bench.add_argument("--device", default=None)
    bench.add_argument("--dim", type=int, default=2, choices=(2, 3))
    bench.add_argument("--particle-count", type=int, nargs="+", default=[1000, 10000], help="approximate sizes")
    bench.add_argument("--repeat", type=int, default=10)
    bench.add_argument("--json", default=None, help="write the full report here")
    bench.add_argument("--quiet", action="store_true")
    bench.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="MPSParams field (an option's stage is timed)"
    )
    pre = sub.add_parser(
        "preview",
        help="draw frames of an HDF5 or USD output to a PNG",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    pre.add_argument("file", help="run output: .h5 (H5Part) or .usd/.usdc/.usda")
    pre.add_argument(
        "--frame",
        action="append",
        metavar="K[,K...]",
        help="frame index, negative from the end (-1: last); a comma list or repeated for several panels (default: -1)",
    )
    pre.add_argument("--png", required=True, help="output image")
    pre.add_argument("--color", default="pressure", choices=("pressure", "speed", "number_density"))
    sw = sub.add_parser(
        "sweep",
        help="breaking type over slopes x periods (wave_breaking)",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    sw.add_argument("scene", choices=["wave_breaking"])
    sw.add_argument("--device", default=None)
    sw.add_argument("--slopes", type=float, nargs="+", default=[0.1, 0.2, 0.3], help="tan(beta)")
    sw.add_argument("--periods", type=float, nargs="+", default=[0.8, 1.2, 1.6], help="T [s]")
    sw.add_argument("--wave-height", type=float, default=0.05, help="H [m]")
    sw.add_argument("--water-depth", type=float, default=0.15, help="h [m]")
    sw.add_argument("--resolution", type=int, default=10, help="h / l0")
    sw.add_argument("--ramp-periods", type=float, default=1.0)
    sw.add_argument("--out", default="docs/breaking")
    sw.add_argument("--jobs", type=_positive_int, default=1, help="cases run side by side, each in its own process")
    sw.add_argument(
        "--keep-frames",
        default=None,
        metavar="DIR",
        help="write each case's frames here (one compressed npz per case) for tools/reclassify_sweep.py",
    )
    sw.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="MPSParams field or scene option for every case (not the swept ones), e.g. cg_tolerance=1e-5",
    )
    sw.add_argument("--quiet", action="store_true")
    tr = sub.add_parser(
        "tradeoff",
        help="wall time against error over resolution, CG tolerance, Courant, precision, r_e (docs/tradeoff.md)",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    tr.add_argument("--device", default=None)
    tr.add_argument(
        "--grid",
        nargs="+",
        default=["resolution", "tolerance", "courant", "precision", "radii"],
        help="knobs to vary about the baseline",
    )
    tr.add_argument("--out", default="docs/tradeoff", help="folder for the CSV and the Pareto plot")
    tr.add_argument("--assets", default=None, help="folder of the reference CSVs (default: the checkout's assets/)")
    tr.add_argument("--quiet", action="store_true")
    val = sub.add_parser(
        "validate",
        help="dam break vs Martin & Moyce, still-water pressure (docs/validation.md)",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    val.add_argument("--device", default=None)
    val.add_argument("--resolutions", type=int, nargs="+", default=[10, 20, 40], help="a / l0 of the dam breaks")
    val.add_argument("--still-water-resolution", type=int, default=20, help="h / l0")
    val.add_argument("--out", default="docs/validation", help="folder for CSV, JSON and PNG")
    val.add_argument("--assets", default=None, help="folder of the reference CSVs (default: the checkout's assets/)")
    val.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="MPSParams field for every run (e.g. an opt-in)"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    try:
        if args.command == "run":
            return _run(args)
        if args.command == "bench":
            from .bench import bench

            return bench(args)
        if args.command == "preview":
            return _preview(args)
        if args.command == "sweep":
            from .sweep import sweep

            args.param_changes, args.scene_changes = parse_set_options("wave_breaking", args.set)
            return sweep(args)
        if args.command == "tradeoff":
            from .tradeoff import tradeoff

            return tradeoff(args)
        if args.command == "validate":
            from .validate_cli import validate

            return validate(args)
    except (ParameterError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 1
