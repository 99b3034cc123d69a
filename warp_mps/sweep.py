"""`python -m warp_mps sweep wave_breaking`: breaking type over a grid of slopes and wave periods (paper Fig. 12).

Each run: the wave tank at h/l0 = `resolution`, the wavemaker ramped over `ramp_periods`, until the first
full-height wave has broken (ramp + travel to the shoreline at the group velocity + 1.5 periods); frames
every `frame_dt` go to warp_mps.breaking.classify_breaking. The surf-similarity number of each run,
xi_0 = tan(beta) / sqrt(H0 / L0) (Battjes 1974), uses L0 = g T^2 / (2 pi) and the deep-water height
H0 = H / K_s from the wavemaker's H by linear shoaling, K_s = sqrt(c_g0 / c_g(h)).
"""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

__all__ = ["surf_similarity", "run_case", "sweep"]


def surf_similarity(slope: float, height: float, period: float, depth: float, gravity: float = 9.81) -> float:
    from .wavemaker import group_velocity, wavenumber

    k = wavenumber(period, depth, gravity)
    c_group = group_velocity(k, depth, 2 * math.pi / period)
    c_group_deep = gravity * period / (4 * math.pi)
    h0 = height / math.sqrt(c_group_deep / c_group)
    l0 = gravity * period**2 / (2 * math.pi)
    return slope / math.sqrt(h0 / l0)


def predicted_type(xi: float, spilling_below: float = 0.5, plunging_to: float = 3.3) -> str:
    if xi < spilling_below:
        return "spilling"
    return "plunging" if xi <= plunging_to else "surging"


SWEPT = ("slope", "wave_period", "wave_height", "water_depth", "ramp_periods")
"""Scene options the sweep sets itself (refused in --set)."""


def run_case(
    slope,
    period,
    *,
    height,
    depth,
    resolution,
    device=None,
    ramp_periods=1.0,
    frame_dt=0.02,
    param_changes=None,
    scene_changes=None,
    keep_frames=None,
):
    """One case: simulate, then classify (`case_row`). keep_frames: a folder where the frames go first, one
    compressed npz per case (`save_frames`), so the detector can be re-run on them (tools/reclassify_sweep.py)."""
    import warp as wp

    from .params import MPSParams
    from .run import simulate
    from .scenes import build_scene
    from .solver import MPSSolver

    p = MPSParams(particle_spacing=depth / resolution, **(param_changes or {}))
    scene = build_scene(
        "wave_breaking",
        p,
        **(scene_changes or {}),
        slope=slope,
        wave_period=period,
        wave_height=height,
        water_depth=depth,
        ramp_periods=ramp_periods,
    )
    solver = MPSSolver(scene, p, device=device)
    m = scene.wall_motion
    end_time = m.ramp_time + scene.info["shoreline"] / m.group_velocity + 1.5 * period
    frames = []

    def on_frame(s, k):
        snap = s.snapshot()
        frames.append((s.time, snap["positions"], snap["velocities"], snap["kinds"]))

    wall = simulate(solver, end_time=end_time, frame_dt=frame_dt, on_frame=on_frame).wall_seconds
    wp.synchronize()
    meta = {
        "slope": slope,
        "period": period,
        "wave_height": height,
        "resolution": resolution,
        "spacing": p.particle_spacing,
        "depth": m.depth,
        "toe": scene.info["toe"],
        "wavelength": m.wavelength,
        "ramp_time": m.ramp_time,
        "gravity": p.gravity,
        "particles": scene.particle_count,
        "wall_seconds": wall,
        "param_changes": param_changes or {},
        "scene_changes": scene_changes or {},
    }
    if keep_frames is not None:
        save_frames(Path(keep_frames) / case_name(slope, period), frames, meta)
    return case_row(frames, meta)


def case_name(slope: float, period: float) -> str:
    return f"slope{slope:g}_T{period:g}.npz"


def save_frames(path, frames, meta) -> None:
    """One compressed npz: times [F], positions and velocities [F, n, 3] (float32), kinds [n] and the case's
    meta (JSON), all that `case_row` needs. The particle set and kinds of this scene do not change in a run."""
    kinds = frames[0][3]
    if any(len(f[3]) != len(kinds) or not np.array_equal(f[3], kinds) for f in frames):
        raise ValueError("the particle set changed during the run: frames cannot be stacked")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        path,
        times=np.array([f[0] for f in frames], np.float64),
        positions=np.stack([f[1] for f in frames]).astype(np.float32),
        velocities=np.stack([f[2] for f in frames]).astype(np.float32),
        kinds=np.asarray(kinds, np.int8),
        meta=json.dumps(meta),
    )


def load_frames(path):
    """(frames [(time, positions, velocities, kinds)], meta) from a `save_frames` file."""
    with np.load(path) as z:
        meta = json.loads(str(z["meta"]))
        kinds = z["kinds"]
        frames = [(float(t), x, v, kinds) for t, x, v in zip(z["times"], z["positions"], z["velocities"], strict=True)]
    return frames, meta


def case_row(frames, meta, **detector) -> dict:
    """The sweep's CSV row of one case from its frames (keyword arguments go to classify_breaking)."""
    from .breaking import classify_breaking

    slope, period, height = meta["slope"], meta["period"], meta["wave_height"]
    result = classify_breaking(
        frames,
        spacing=meta["spacing"],
        depth=meta["depth"],
        toe=meta["toe"],
        slope=slope,
        period=period,
        wavelength=meta["wavelength"],
        t_min=meta["ramp_time"],
        wave_height=height,
        **detector,
    )
    xi = surf_similarity(slope, height, period, meta["depth"], meta["gravity"])
    return {
        "slope": slope,
        "period": period,
        "frequency": 1.0 / period,
        "wave_height": height,
        "xi0": xi,
        "predicted": predicted_type(xi),
        "detected": result.kind,
        "onset_time": result.time,
        "break_x": result.x,
        "break_depth": result.depth,
        "breaker_height": result.height,
        "arrival_time": result.arrival,
        "crest_speed": result.crest_speed,
        "overhang": result.overhang,
        "rotation": result.rotation,
        "detected_rotation": result.kind_rotation,
        "particles": meta["particles"],
        "wall_seconds": meta["wall_seconds"],
    }


def _plot(rows, path, height, depth):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharey=True)
    marker = {"plunging": ("o", "C3"), "spilling": ("s", "C0"), "none": ("x", "k"), "diverged": ("^", "C1")}
    f = np.linspace(min(r["frequency"] for r in rows) * 0.8, max(r["frequency"] for r in rows) * 1.2, 200)
    for ax, key, what in (
        (axes[0], "detected", "overturning jet"),
        (axes[1], "detected_rotation", "front rotation >= pi/2"),
    ):
        for kind, (mk, color) in marker.items():
            sel = [r for r in rows if r[key] == kind]
            if sel:
                ax.scatter(
                    [r["frequency"] for r in sel],
                    [r["slope"] for r in sel],
                    marker=mk,
                    c=color,
                    s=60,
                    label=f"MPS: {kind}",
                )
        for xi, style in ((0.5, "--"), (3.3, ":")):
            slope = [xi / surf_similarity(1.0, height, 1.0 / ff, depth) for ff in f]
            ax.plot(f, slope, "k" + style, lw=1, label=f"xi_0 = {xi} (Battjes 1974)")
        agree = _agreement(rows, key)
        ax.set(
            xlabel="wave frequency 1/T [Hz]",
            title=f"type by {what}: {agree} of {len(rows)} as predicted",
        )
        ax.set_ylim(0, max(r["slope"] for r in rows) * 1.3)
        ax.text(0.98, 0.95, "plunging above --, spilling below", transform=ax.transAxes, ha="right", fontsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    axes[0].set_ylabel("slope tan(beta)")
    fig.suptitle(f"Breaker type, H = {height} m, h = {depth} m, h/l0 = {rows[0].get('resolution', '?')}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _agreement(rows, key: str = "detected") -> int:
    return sum(r["predicted"] == r[key] or (r["predicted"] == "surging" and r[key] == "none") for r in rows)


def _case(job):
    """One sweep case in a worker process (spawned: its own Warp runtime); a diverged run is a row too."""
    import warp as wp

    from .solver import SimulationDiverged

    slope, period, kw = job
    wp.config.log_level = wp.LOG_WARNING
    try:
        row = run_case(slope, period, **kw)
    except SimulationDiverged as err:
        row = {"slope": slope, "period": period, "frequency": 1.0 / period, "detected": "diverged", "error": str(err)}
        row["xi0"] = surf_similarity(slope, kw["height"], period, kw["depth"])
        row["predicted"] = predicted_type(row["xi0"])
        row["detected_rotation"] = "diverged"
    row["resolution"] = kw["resolution"]
    return row


def _write_csv(rows, path):
    fields = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(sorted(rows, key=lambda r: (r["slope"], r["period"])))


def sweep(args) -> int:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from tqdm import tqdm

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from .params import MPSParams, ParameterError

    scene_changes = getattr(args, "scene_changes", {}) or {}
    param_changes = getattr(args, "param_changes", {}) or {}
    swept = sorted((set(scene_changes) & set(SWEPT)) | ({"particle_spacing"} & set(param_changes)))
    if swept:
        raise ParameterError(
            f"--set {', '.join(swept)}: set by the sweep itself (--slopes, --periods, --wave-height, --water-depth, "
            "--ramp-periods, --resolution)"
        )
    MPSParams(particle_spacing=args.water_depth / args.resolution, **param_changes)  # refuse bad values up front
    kw = {
        "height": args.wave_height,
        "depth": args.water_depth,
        "resolution": args.resolution,
        "device": args.device,
        "ramp_periods": args.ramp_periods,
        "param_changes": param_changes,
        "scene_changes": scene_changes,
        "keep_frames": getattr(args, "keep_frames", None),
    }
    jobs = [(s, t, kw) for s in args.slopes for t in args.periods]
    rows = []
    # Each case in its own process (--jobs at a time): small tanks leave a GPU mostly idle, so cases side by
    # side on one device multiply the throughput; the CSV is rewritten after each case (nothing lost on a crash).
    with ProcessPoolExecutor(max_workers=args.jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(_case, job) for job in jobs]
        for fut in tqdm(as_completed(futures), total=len(futures), desc="sweep", unit="run", disable=args.quiet):
            row = fut.result()
            rows.append(row)
            print(json.dumps(row), file=sys.stderr)
            _write_csv(rows, out / "breaking_modes.csv")
    _plot(rows, out / "breaking_modes.png", args.wave_height, args.water_depth)
    print(
        f"{_agreement(rows)} of {len(rows)} runs on the side of the Battjes lines their type predicts by the "
        f"overturning jet, {_agreement(rows, 'detected_rotation')} by the front's rotation; wrote {out}"
    )
    return 0
