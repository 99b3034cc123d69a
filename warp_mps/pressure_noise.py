"""Pressure noise, measured (issue 8): particle-level scatter in still water and a dam-break wall-pressure probe.

`python -m warp_mps.pressure_noise still-water [--variants ...] [--set KEY=VALUE ...]` prints, per variant of the
parameters (VARIANTS, or --set on top of the defaults), the instantaneous particle scatter
RMS(p - rho g (h - y)) / (rho g h) averaged over the settled period, the scatter of the time-mean pressure,
and the bottom pressure of the hydrostatic fit (warp_mps.validation.run_still_water, h/l0 = 20 by default).
`python -m warp_mps.pressure_noise probe [--variants ...]` runs the dam break and records, every step, the mean
pressure of the wall particles on a patch of the downstream wall near the bed, with the conservation checks;
--png plots the histories. `front` runs warp_mps.validation.run_dam_break per variant (the front against Martin
& Moyce, as tests/test_validation.py bounds it). docs/pressure_noise.md holds the figures.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict, dataclass, field

import numpy as np

from .analysis import hydrostatic_fit, main_body
from .params import MPSParams

__all__ = [
    "VARIANTS",
    "StillWaterNoise",
    "WallProbe",
    "count_spikes",
    "measure_still_water",
    "measure_wall_probe",
    "main",
]

# The variants measured in docs/pressure_noise.md: each option alone on top of the defaults (the paper's
# operators with the textbook stabilisers: relaxation 0.2, minimum-pressure gradient, P >= 0, collisions), the
# existing stabilisers switched off one at a time, and the best combination found.
VARIANTS: dict[str, dict] = {
    "default": {},
    "hs": {"pressure_source": "hs"},
    "ecs": {"pressure_source": "ecs"},
    "mixed": {"pressure_source": "mixed"},
    "hl": {"higher_order_laplacian": True},
    "cmps": {"cmps_gradient": True},
    "cmps_symmetric": {"cmps_gradient": True, "minimum_pressure_gradient": False},
    "shifting": {"particle_shifting": 0.05},
    "compressibility": {"compressibility": 0.45e-9},
    "no_clamp": {"clamp_negative_pressure": False},
    "no_minimum_gradient": {"minimum_pressure_gradient": False},
    "no_collision": {"collision": False},
    # the divergence-type sources with the Laplacian on the gradient's r_e = 2.1 l0 (stable, see the docs)
    "hs_re2.1": {"pressure_source": "hs", "radius_laplacian": 2.1},
    "ecs_re2.1": {"pressure_source": "ecs", "radius_laplacian": 2.1},
    "mixed_re2.1": {"pressure_source": "mixed", "radius_laplacian": 2.1},
    "re2.1": {"radius_laplacian": 2.1},
    "hl_shifting": {"higher_order_laplacian": True, "particle_shifting": 0.03},
    "hl_shifting_re2.1": {"higher_order_laplacian": True, "particle_shifting": 0.03, "radius_laplacian": 2.1},
    # Khayyer & Gotoh's full set (CMPS-HS-HL-ECS) with shifting, and the same with the symmetric gradient
    "all_on": {
        "pressure_source": "ecs",
        "radius_laplacian": 2.1,
        "higher_order_laplacian": True,
        "cmps_gradient": True,
        "particle_shifting": 0.03,
    },
    "all_on_symmetric": {
        "pressure_source": "ecs",
        "radius_laplacian": 2.1,
        "higher_order_laplacian": True,
        "cmps_gradient": True,
        "minimum_pressure_gradient": False,
        "particle_shifting": 0.03,
    },
    # the best still-water combination measured (docs/pressure_noise.md)
    "shifting_re2.1": {"particle_shifting": 0.03, "radius_laplacian": 2.1},
    "best": {"particle_shifting": 0.03, "radius_laplacian": 2.1},
}


@dataclass
class StillWaterNoise:
    """Still-water pressure noise of one parameter set (warp_mps.validation.run_still_water)."""

    variant: str
    changes: dict
    resolution: int
    """h / l0"""
    scatter: float = math.nan
    """RMS of p - rho g (h - y) over rho g h, each frame of the settled period, then averaged over the frames"""
    time_mean_scatter: float = math.nan
    """the same RMS for each particle's time-mean pressure (the noise left after averaging)"""
    bottom_ratio: float = math.nan
    """p(y = 0) / (rho g h) of the least-squares line through the time-mean pressures"""
    slope_ratio: float = math.nan
    max_speed: float = math.nan
    """largest fluid speed over the settled period [m/s] (spurious currents)"""
    mean_n_ratio: float = math.nan
    steps: int = 0
    wall_seconds: float = 0.0
    diverged: str | None = None
    """SimulationDiverged message, where the run stopped"""

    @property
    def bottom_error(self) -> float:
        return self.bottom_ratio - 1.0


def measure_still_water(
    changes: dict,
    *,
    variant: str = "",
    resolution: int = 20,
    device: str | None = None,
    settle_time: float = 1.0,
    average_time: float = 1.0,
    dim: int = 2,
    width: float = 0.2,
    depth: float = 0.2,
) -> StillWaterNoise:
    """Settle the still_water tank (water `depth` [m] deep, `width` [m] wide, h/l0 = resolution) with
    MPSParams(**changes), then measure."""
    from .solver import SimulationDiverged
    from .validation import run_still_water

    out = StillWaterNoise(variant or _name(changes), dict(changes), resolution)
    try:
        r = run_still_water(
            resolution,
            device=device,
            settle_time=settle_time,
            average_time=average_time,
            params=MPSParams(**changes),
            dim=dim,
            width=width,
            depth=depth,
        )
    except SimulationDiverged as e:
        out.diverged = str(e)
        return out
    p = MPSParams()
    out.scatter = r.scatter
    out.time_mean_scatter = hydrostatic_fit(r.y, r.mean_pressure, r.depth, p.density, p.gravity)["scatter"]
    out.bottom_ratio = r.bottom_ratio
    out.slope_ratio = r.slope_ratio
    out.max_speed = r.max_speed
    out.mean_n_ratio = r.mean_n_ratio
    out.steps = r.steps
    out.wall_seconds = r.wall_seconds
    return out


@dataclass
class WallProbe:
    """Dam break with a pressure probe on the downstream wall (measure_wall_probe)."""

    variant: str
    changes: dict
    resolution: int
    """a / l0"""
    probe_height: float = 0.0
    """the patch spans the wall particles with 0 < y < probe_height [m]"""
    probe_particles: int = 0
    t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """step times [s]"""
    pressure: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """mean pressure of the probe's wall particles after each step [Pa]"""
    frame_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wall_depth: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """water height at the downstream wall (top of the main body within 2 l0 of it) at the frames [m]"""
    quasi_static: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """rho g (wall_depth - probe centre), interpolated to the step times [Pa]"""
    impact_time: float = math.nan
    """first step with the probe above 0.05 rho g a [s]"""
    window: float = 0.0
    """the smoothness figures cover [impact_time, impact_time + window] [s]"""
    window_complete: bool = False
    """False where the run stopped before the window's end"""
    spikes: int = 0
    """excursions of the probe above quasi_static + spike_threshold in the window (count_spikes)"""
    spike_threshold: float = 0.0
    """[Pa]"""
    noise_rms: float = math.nan
    """RMS of the probe minus its running median (5 ms) in the window, over rho g a"""
    smooth: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """the probe's running median over 5 ms [Pa]"""
    peak: float = math.nan
    """largest probe pressure in the window, over rho g a"""
    fluid_count: tuple[int, int] = (0, 0)
    outside: int = 0
    max_n_deviation: float = 0.0
    steps: int = 0
    wall_seconds: float = 0.0
    diverged: str | None = None


def count_spikes(excess: np.ndarray, threshold: float) -> int:
    """Number of maximal runs of consecutive samples with excess > threshold (one spike = one run)."""
    above = np.asarray(excess) > threshold
    return int(np.sum(above[1:] & ~above[:-1]) + int(above[0])) if len(above) else 0


def _running_median(x: np.ndarray, width: int) -> np.ndarray:
    half = max(width // 2, 1)
    pad = np.pad(x, half, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(pad, 2 * half + 1)
    return np.median(windows, axis=1)


def measure_wall_probe(
    changes: dict,
    *,
    variant: str = "",
    resolution: int = 20,
    end_time: float = 0.7,
    window: float = 0.4,
    device: str | None = None,
    probe_height_ratio: float = 0.2,
    spike_threshold_ratio: float = 0.5,
) -> WallProbe:
    """Koshizuka & Oka's dam break (a = 0.146 m, a/l0 = resolution) to `end_time` [s] with MPSParams(**changes).

    The probe is the mean pressure of the solved wall layer of the downstream wall with 0 < y < probe_height_ratio
    a (a patch of 4 wall particles at a/l0 = 20), read after every step. Its quasi-static reference is the
    hydrostatic pressure rho g (eta - y_c) of the water height eta at the wall (frames every 2.5 ms) at the patch
    centre y_c; a spike is an excursion above it by more than spike_threshold_ratio rho g a. The figures of
    smoothness cover `window` [s] from the impact (the first step with the probe above 0.05 rho g a), so runs of
    different lengths compare; the default end time leaves the window complete (impact at t = 0.26-0.27 s).
    """
    from .run import simulate
    from .scenes import build_scene
    from .solver import MPSSolver, SimulationDiverged

    a = 0.146
    p = MPSParams(**changes).replace(particle_spacing=a / resolution)
    l0 = p.particle_spacing
    scene = build_scene("dam_break", p)
    a_sim = scene.info["column_width"]
    x, kinds = scene.positions, scene.kinds
    x_wall = float(x[kinds == 1, 0].max())  # the solved layer of the downstream wall, x = 4a + l0/2
    height = probe_height_ratio * a_sim
    probe = np.flatnonzero((kinds == 1) & (np.abs(x[:, 0] - x_wall) < 0.25 * l0) & (x[:, 1] > 0) & (x[:, 1] < height))
    solver = MPSSolver(scene, p, device=device)
    out = WallProbe(variant or _name(changes), dict(changes), resolution, height, len(probe))
    rows, frames = [], []
    n_dev = [0.0]
    n0 = solver.lattice.n0_number_density
    rho_g_a = p.density * p.gravity * a_sim

    def on_step(stats):
        pr = solver.pressure.numpy()
        rows.append((solver.time, float(pr[probe].mean())))

    def on_frame(s, k):
        snap = s.snapshot()
        pos, kd = snap["positions"], snap["kinds"]
        body = main_body(pos, kd, l0)
        near = body[pos[body, 0] > x_wall - 0.5 * l0 - 2.0 * l0]
        eta = float(pos[near, 1].max() + 0.5 * l0) if len(near) else 0.0
        frames.append((s.time, eta))
        interior = (kd == 0) & (snap["free_surface"] == 0)
        if k > 0 and interior.any():
            n_dev[0] = max(n_dev[0], abs(float(snap["number_density"][interior].mean()) / n0 - 1.0))

    try:
        summary = simulate(solver, end_time=end_time, frame_dt=2.5e-3, on_frame=on_frame, on_step=on_step)
        out.steps, out.wall_seconds = summary.steps, summary.wall_seconds
    except SimulationDiverged as e:
        out.diverged = str(e)
    if not rows or len(frames) < 2:
        return out
    t, pr = (np.array(c) for c in zip(*rows, strict=True))
    ft, eta = (np.array(c) for c in zip(*frames, strict=True))
    out.t, out.pressure, out.frame_t, out.wall_depth = t, pr, ft, eta
    y_c = 0.5 * height
    out.quasi_static = p.density * p.gravity * np.maximum(np.interp(t, ft, eta) - y_c, 0.0)
    hit = np.flatnonzero(pr > 0.05 * rho_g_a)
    out.spike_threshold = spike_threshold_ratio * rho_g_a
    out.window = window
    dt_med = float(np.median(np.diff(t))) if len(t) > 1 else 1e-3
    out.smooth = _running_median(pr, max(3, int(round(5e-3 / dt_med))))
    if len(hit):
        out.impact_time = float(t[hit[0]])
        w = (t >= out.impact_time) & (t <= out.impact_time + window)
        out.window_complete = bool(t[-1] >= out.impact_time + window)
        out.peak = float(pr[w].max() / rho_g_a)
        out.spikes = count_spikes(pr[w] - out.quasi_static[w], out.spike_threshold)
        out.noise_rms = float(np.sqrt(np.mean((pr[w] - out.smooth[w]) ** 2)) / rho_g_a)
    snap = solver.snapshot()
    fluid_x = snap["positions"][scene.kinds == 0]
    out.outside = int(np.sum(np.any((fluid_x < scene.domain_lower) | (fluid_x > scene.domain_upper), axis=1)))
    out.fluid_count = (scene.fluid_count, int(np.isfinite(fluid_x).all(axis=1).sum()))
    out.max_n_deviation = n_dev[0]
    return out


def _name(changes: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in changes.items()) or "default"


def _parse_sets(items: list[str] | None) -> dict:
    from .cli import parse_set_options

    params, options = parse_set_options("still_water", items or [])
    if options:
        raise SystemExit(f"--set: scene options are not varied here: {', '.join(options)}")
    return params


def _selected(args) -> list[tuple[str, dict]]:
    chosen = []
    for name in args.variants or []:
        if name not in VARIANTS:
            raise SystemExit(f"--variants: unknown {name!r}; known: {', '.join(VARIANTS)}")
        chosen.append((name, VARIANTS[name]))
    if args.set:
        chosen.append((args.name or "custom", _parse_sets(args.set)))
    return chosen or [("default", {})]


def _still_water(args) -> int:
    rows = []
    print(
        f"{'variant':<24} {'scatter':>8} {'t-mean':>7} {'bottom':>7} {'slope':>6} {'u_max':>6} {'steps':>6} {'s':>5}",
        file=sys.stderr,
    )
    for name, changes in _selected(args):
        kw = {}
        if args.dim == 3:  # tests/test_validation.py's 3D tank: 0.1 m cube of water, 0.5 s + 0.5 s
            kw = {"dim": 3, "width": 0.1, "depth": 0.1, "settle_time": 0.5, "average_time": 0.5}
        r = measure_still_water(changes, variant=name, resolution=args.resolution, device=args.device, **kw)
        rows.append(asdict(r))
        if r.diverged:
            print(f"{name:<24} diverged: {r.diverged}", file=sys.stderr)
        else:
            print(
                f"{name:<24} {r.scatter:8.2%} {r.time_mean_scatter:7.2%} {r.bottom_ratio:7.4f} {r.slope_ratio:6.3f} "
                f"{r.max_speed:6.3f} {r.steps:6d} {r.wall_seconds:5.1f}",
                file=sys.stderr,
            )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    if args.png:
        _plot_still_water(rows, args.png)
    return 0


def _plot_still_water(rows: list[dict], path: str) -> None:
    """Bars of the scatter and the bottom-pressure error per variant, with the issue's targets (5 %, 2 %)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [r["variant"] for r in rows]
    y = np.arange(len(rows))
    fig, (ax_s, ax_b) = plt.subplots(1, 2, figsize=(11, 0.35 * len(rows) + 1.5), sharey=True)
    for ax, key, target, label in (
        (ax_s, "scatter", 0.05, "particle scatter RMS(p - rho g (h - y)) / (rho g h)"),
        (ax_b, "bottom_error", 0.02, "bottom pressure / (rho g h) - 1"),
    ):
        values = [r["bottom_ratio"] - 1.0 if key == "bottom_error" else r[key] for r in rows]
        diverged = [r["diverged"] is not None for r in rows]
        ax.barh(y, [0.0 if d else v for v, d in zip(values, diverged, strict=True)], color="tab:blue")
        for k, d in enumerate(diverged):
            if d:
                ax.text(0.0, k, " diverged", va="center", fontsize=8, color="tab:red")
        ax.axvline(target, color="k", ls="--", lw=0.8)
        if key == "bottom_error":
            ax.axvline(-target, color="k", ls="--", lw=0.8)
        ax.set_xlabel(label)
        ax.grid(axis="x", alpha=0.3)
    ax_s.set_yticks(y, names)
    ax_s.invert_yaxis()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _probe(args) -> int:
    results = []
    for name, changes in _selected(args):
        r = measure_wall_probe(
            changes,
            variant=name,
            resolution=args.resolution,
            end_time=args.end_time,
            window=args.window,
            device=args.device,
        )
        results.append(r)
        state = f"diverged: {r.diverged}" if r.diverged else ""
        if not r.window_complete:
            state = "(window incomplete) " + state
        print(
            f"{name:<24} peak {r.peak:6.2f} rho g a, spikes {r.spikes:3d} (> {r.spike_threshold:.0f} Pa over "
            f"quasi-static), noise RMS {r.noise_rms:.3f} rho g a, fluid "
            f"{r.fluid_count[0]}/{r.fluid_count[1]}, outside {r.outside}, max |n/n0 - 1| {r.max_n_deviation:.4f}, "
            f"{r.steps} steps, {r.wall_seconds:.1f} s {state}",
            file=sys.stderr,
        )
    if args.json:
        rows = []
        for r in results:
            d = asdict(r)
            for key in ("t", "pressure", "frame_t", "wall_depth", "quasi_static", "smooth"):
                d.pop(key)
            rows.append(d)
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    if args.csv_prefix:
        for r in results:
            np.savetxt(
                f"{args.csv_prefix}{r.variant}.csv",
                np.c_[r.t, r.pressure, r.smooth, r.quasi_static],
                delimiter=",",
                header="t [s],probe pressure [Pa],running median 5 ms [Pa],quasi-static rho g (eta - y_c) [Pa]",
                comments="",
            )
    if args.png:
        _plot_probe(results, args.png)
    return 0


def _front(args) -> int:
    """The dam-break front against Martin & Moyce and the conservation checks, per variant (item 4)."""
    from pathlib import Path

    from .solver import SimulationDiverged
    from .validation import run_dam_break

    assets = str(Path(__file__).resolve().parent.parent / "assets")
    rows = []
    for name, changes in _selected(args):
        try:
            r = run_dam_break(args.resolution, device=args.device, params=MPSParams(**changes), assets=assets)
        except SimulationDiverged as e:
            rows.append({"variant": name, "changes": changes, "diverged": str(e)})
            print(f"{name:<24} diverged: {e}", file=sys.stderr)
            continue
        row = {
            "variant": name,
            "changes": changes,
            "front_rms": r.front["rms"],
            "front_mean_relative": r.front["mean_relative"],
            "height_rms": r.height["rms"],
            "fluid_count_start_end": r.fluid_count,
            "outside": r.outside,
            "max_interior_n_deviation": r.max_n_deviation,
            "steps": r.steps,
            "wall_seconds": r.wall_seconds,
            "mean_cg_iterations": r.mean_cg_iterations,
            "diverged": None,
        }
        rows.append(row)
        print(
            f"{name:<24} front RMS {r.front['rms']:.3f} (lead {r.front['mean_relative']:+.1%}), height RMS "
            f"{r.height['rms']:.3f}, fluid {r.fluid_count[0]}/{r.fluid_count[1]}, outside {r.outside}, "
            f"max |n/n0 - 1| {r.max_n_deviation:.4f}, {r.steps} steps, {r.wall_seconds:.1f} s, "
            f"CG {r.mean_cg_iterations:.0f}/step",
            file=sys.stderr,
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


def _ensemble(args) -> int:
    """Each variant at Courant numbers C0 (1 - 0.01 k), k < members: the runs are chaotic after the impact, so
    one run's spike count is one sample; the spread over the members is its scatter."""
    rows = []
    for name, changes in _selected(args):
        c0 = changes.get("courant", MPSParams().courant)
        members = []
        for k in range(args.members):
            member = dict(changes, courant=c0 * (1.0 - 0.01 * k))
            r = measure_wall_probe(member, variant=name, resolution=args.resolution, end_time=args.end_time,
                                   window=args.window, device=args.device)  # fmt: skip
            members.append({"courant": member["courant"], "spikes": r.spikes, "noise_rms": r.noise_rms,
                            "peak": r.peak, "window_complete": r.window_complete, "diverged": r.diverged})  # fmt: skip
        done = [m for m in members if m["window_complete"]]
        row = {"variant": name, "changes": changes, "members": members}
        for key in ("spikes", "noise_rms", "peak"):
            values = np.array([m[key] for m in done], dtype=float)
            row[key] = [float(values.mean()), float(values.std(ddof=1))] if len(values) > 1 else [math.nan, math.nan]
        rows.append(row)
        print(
            f"{name:<24} spikes {row['spikes'][0]:6.1f} +- {row['spikes'][1]:5.1f}, noise RMS "
            f"{row['noise_rms'][0]:.2f} +- {row['noise_rms'][1]:.2f} rho g a, peak {row['peak'][0]:.1f} +- "
            f"{row['peak'][1]:.1f} rho g a "
            f"({len(done)} of {len(members)} members complete)",
            file=sys.stderr,
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


def _plot_probe(results: list[WallProbe], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(results), 1, figsize=(10, 3.0 * len(results)), sharex=True, sharey=True, squeeze=False)
    p = MPSParams()
    for ax, r in zip(axes[:, 0], results, strict=True):
        a = 0.146
        scale = p.density * p.gravity * a
        tau = math.sqrt(p.gravity / a)
        ax.plot(r.t * tau, r.pressure / scale, lw=0.6, label=f"probe ({r.probe_particles} wall particles, y < 0.2 a)")
        ax.plot(r.t * tau, r.smooth / scale, color="tab:orange", lw=1.2, label="running median, 5 ms")
        ax.plot(r.t * tau, r.quasi_static / scale, "k--", lw=1.0, label="quasi-static rho g (eta_wall - y_c)")
        if math.isfinite(r.impact_time):
            for edge in (r.impact_time, r.impact_time + r.window):
                ax.axvline(edge * tau, color="0.6", lw=0.6)
        ax.plot(
            r.t * tau, (r.quasi_static + r.spike_threshold) / scale, ":", color="0.5", lw=0.8, label="spike threshold"
        )
        ax.set_ylabel("p / (rho g a)")
        ax.set_title(
            f"{r.variant}: {r.spikes} spikes in the {r.window:g} s window, noise RMS {r.noise_rms:.3f} rho g a, "
            f"peak {r.peak:.2f} rho g a"
        )
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t sqrt(g / a)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m warp_mps.pressure_noise",
        description=__doc__.splitlines()[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    commands = (
        ("still-water", "still-water scatter"),
        ("probe", "dam-break wall-pressure probe"),
        ("front", "dam-break front against Martin & Moyce, conservation"),
        ("ensemble", "wall probe over Courant-perturbed members"),
    )
    for name, help_text in commands:
        s = sub.add_parser(name, help=help_text, formatter_class=argparse.ArgumentDefaultsHelpFormatter)
        s.add_argument("--variants", nargs="+", help=f"named parameter sets: {', '.join(VARIANTS)}")
        s.add_argument("--set", action="append", metavar="KEY=VALUE", help="MPSParams field on top of the defaults")
        s.add_argument("--name", default=None, help="label of the --set variant")
        s.add_argument("--resolution", type=int, default=20, help="h/l0 (still water) or a/l0 (probe)")
        s.add_argument("--device", default=None)
        s.add_argument("--json", default=None, help="write the results here")
        s.add_argument("--png", default=None, help="plot of the results")
        if name == "still-water":
            s.add_argument("--dim", type=int, default=2, choices=(2, 3), help="3: a 0.1 m cube of water, 0.5 s + 0.5 s")
        if name == "ensemble":
            s.add_argument("--members", type=int, default=5)
        if name in ("probe", "ensemble"):
            s.add_argument("--end-time", type=float, default=0.7, help="[s]")
            s.add_argument("--window", type=float, default=0.4, help="smoothness window after the impact [s]")
            s.add_argument("--csv-prefix", default=None, help="write PREFIX<variant>.csv per history")
    args = parser.parse_args(argv)
    import warp as wp

    wp.config.log_level = wp.LOG_WARNING
    if args.variants is None and not args.set:
        args.variants = ["default"]
    commands = {"still-water": _still_water, "probe": _probe, "front": _front, "ensemble": _ensemble}
    return commands[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
