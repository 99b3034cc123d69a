"""`python -m warp_mps validate`: the core-solver validation runs, as CSV, JSON and plots for docs/."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

__all__ = ["validate"]


def validate(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import warp as wp
    from tqdm import tqdm

    from .analysis import load_reference
    from .cli import parse_param_options
    from .params import MPSParams
    from .validation import run_dam_break, run_still_water

    wp.config.log_level = wp.LOG_WARNING
    changes = parse_param_options(getattr(args, "set", None) or [])  # refused before any folder or run
    params = MPSParams().replace(**changes) if changes else None  # None: each run's own defaults
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    report = {"device": None, "params_set": changes, "dam_break": [], "still_water": None}
    fig, (ax_z, ax_h) = plt.subplots(1, 2, figsize=(11, 4.2))
    for res in args.resolutions:
        with tqdm(total=1.0, desc=f"dam break a/l0={res}", bar_format="{l_bar}{bar}| {elapsed}<{remaining}") as bar:
            r = run_dam_break(
                res,
                device=args.device,
                assets=args.assets,
                params=params,
                progress=lambda f, bar=bar: bar.update(f - bar.n),
            )
        report["device"] = r.device
        row = {
            "a_over_l0": res,
            "front_rms": r.front["rms"],
            "front_max_relative": r.front["max_relative"],
            "front_mean_relative": r.front["mean_relative"],
            "height_rms": r.height["rms"],
            "height_max_relative": r.height["max_relative"],
            "fluid_count_start_end": r.fluid_count,
            "outside": r.outside,
            "max_interior_n_deviation": r.max_n_deviation,
            "steps": r.steps,
            "wall_seconds": r.wall_seconds,
            "mean_cg_iterations": r.mean_cg_iterations,
        }
        report["dam_break"].append(row)
        print(json.dumps(row), file=sys.stderr)
        np.savetxt(
            out / f"dam_break_front_{res}.csv",
            np.c_[r.T, r.Z, r.tau, r.H],
            delimiter=",",
            header="T,Z,tau,H",
            comments="",
        )
        ax_z.plot(r.T, r.Z, label=f"MPS a/l0 = {res} (RMS {r.front['rms']:.3f})")
        ax_h.plot(r.tau, r.H, label=f"MPS a/l0 = {res}")
    front = load_reference("martin_moyce_1952_front_n2.csv", args.assets)
    height = load_reference("martin_moyce_1952_height_n2.csv", args.assets)
    ax_z.plot(front[:, 0], front[:, 1], "ko", label="Martin & Moyce 1952")
    ax_z.set(xlabel="T = t sqrt(2g/a)", ylabel="Z = z/a", title="Dam break: leading edge", xlim=(0, 3.3))
    ax_h.plot(height[:, 0], height[:, 1], "ko", label="Martin & Moyce 1952")
    ax_h.set(
        xlabel="tau = t sqrt(g/a)", ylabel="H = eta/(2a)", title="Dam break: residual column height", xlim=(0, 2.5)
    )
    for ax in (ax_z, ax_h):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "dam_break_front.png", dpi=110)

    sw = run_still_water(args.still_water_resolution, device=args.device, params=params)
    report["still_water"] = {
        "h_over_l0": sw.resolution,
        "slope_ratio": sw.slope_ratio,
        "bottom_ratio": sw.bottom_ratio,
        "scatter_over_rho_g_h": sw.scatter,
        "settled_depth_m": sw.depth,
        "max_speed": sw.max_speed,
        "mean_interior_n_ratio": sw.mean_n_ratio,
        "fluid_count_start_end": sw.fluid_count,
        "steps": sw.steps,
        "wall_seconds": sw.wall_seconds,
    }
    print(json.dumps(report["still_water"]), file=sys.stderr)
    fig, ax = plt.subplots(figsize=(5, 4.2))
    ax.plot(sw.mean_pressure / 1e3, sw.y, ".", ms=3, label="MPS, time-averaged per particle")
    yy = np.linspace(0, sw.depth, 20)
    ax.plot(1000 * 9.81 * (sw.depth - yy) / 1e3, yy, "k-", label="rho g (h - y)")
    ax.set(xlabel="pressure [kPa]", ylabel="y [m]", title=f"Still water, h/l0 = {sw.resolution}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "still_water_pressure.png", dpi=110)
    (out / "validation.json").write_text(json.dumps(report, indent=2))
    return 0
