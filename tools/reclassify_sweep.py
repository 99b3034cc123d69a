"""Re-run the breaking detector on a sweep's kept frames (`python -m warp_mps sweep ... --keep-frames DIR`) without
re-simulating; writes the CSV and PNG as the sweep does, and optionally a picture of each case's onset:

    python tools/reclassify_sweep.py DIR --out docs/breaking --name breaking_modes_dt025 [--legacy] [--onsets]

--set KEY=VALUE passes a keyword argument to classify_breaking; --legacy runs the first detector
(warp_mps.breaking.LEGACY); --onsets draws, per case with an onset, the frames one tenth of a period before, at
and after the onset around the breaking point (fluid coloured by speed), with the earliest arrival time of the
wave there, to check each onset by eye.
"""

import argparse
import ast
import math
from pathlib import Path

import numpy as np

from warp_mps.breaking import LEGACY
from warp_mps.sweep import _agreement, _plot, _write_csv, case_row, load_frames


def phase_arrival(x_end, meta, samples=2000):
    """[s] travel time from the wavemaker (x = 0) to x_end at the local linear phase speed omega / k(d(x)): when the
    first crest sent at t = 0 would be there (the detector's gate, at sqrt(g (d + H)), is earlier)."""
    from warp_mps.breaking import bed_height
    from warp_mps.wavemaker import wavenumber

    xs = np.linspace(0.0, x_end, samples)
    d = meta["depth"] - bed_height(xs, meta["toe"], meta["slope"])
    omega = 2 * math.pi / meta["period"]
    slowness = np.array([wavenumber(meta["period"], max(dd, 1e-4), meta["gravity"]) / omega for dd in d])
    return float(np.trapezoid(slowness, xs))


def draw_onset(frames, meta, row, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    times = np.array([f[0] for f in frames])
    period, depth = meta["period"], meta["depth"]
    shown = [row["onset_time"] - 0.1 * period, row["onset_time"], row["onset_time"] + 0.1 * period]
    fig, axes = plt.subplots(len(shown), 1, figsize=(9, 6.5), sharex=True)
    for ax, t in zip(axes, shown, strict=True):
        t, x, v, kinds = frames[int(np.argmin(np.abs(times - t)))]
        win = (x[:, 0] > row["break_x"] - 0.5) & (x[:, 0] < row["break_x"] + 0.3)
        fluid, wall = win & (kinds == 0), win & (kinds != 0)
        ax.scatter(x[wall, 0], x[wall, 1], s=5, c="0.6", marker="s", linewidths=0)
        speed = np.linalg.norm(v[fluid, :2], axis=1)
        sc = ax.scatter(x[fluid, 0], x[fluid, 1], s=8, c=speed, cmap="viridis", vmin=0, vmax=1.0, linewidths=0)
        ax.axvline(row["break_x"], color="C3", lw=0.8)
        ax.axhline(depth, color="0.5", lw=0.5, ls=":")
        ax.set_aspect("equal")
        ax.set_ylim(depth - 0.06, depth + 0.07)
        ax.set_title(f"t = {t:.2f} s", fontsize=8)
    fig.colorbar(sc, ax=axes.tolist(), shrink=0.6, label="speed [m/s]")
    axes[-1].set_xlabel("x [m]")
    fig.suptitle(
        f"slope {meta['slope']:g}, T = {period:g} s: onset t = {row['onset_time']:.2f} s at x = {row['break_x']:.3f} m "
        f"(red), wave there from t = {row['arrival_time']:.2f} s at the earliest; d_b = {row['break_depth'] * 100:.1f} "
        f"cm, H_b = {row['breaker_height'] * 100:.1f} cm = {row['breaker_height'] / meta['spacing']:.1f} l0, "
        f"{row['detected']}",
        fontsize=8,
    )
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("frames", help="folder of the sweep's npz files")
    parser.add_argument("--out", required=True)
    parser.add_argument("--name", default="breaking_modes")
    parser.add_argument("--legacy", action="store_true", help="the first detector (warp_mps.breaking.LEGACY)")
    parser.add_argument("--onsets", action="store_true", help="a PNG of each case's onset frames in --out")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a keyword argument of classify_breaking (a Python literal), e.g. min_age=0 or jet_window=None",
    )
    args = parser.parse_args()
    detector = dict(LEGACY) if args.legacy else {}
    for item in args.set:
        key, _, value = item.partition("=")
        detector[key] = ast.literal_eval(value)
    rows, depths = [], set()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for path in sorted(Path(args.frames).glob("*.npz")):
        frames, meta = load_frames(path)
        row = case_row(frames, meta, **detector)
        row["resolution"] = meta["resolution"]
        rows.append(row)
        depths.add(meta["depth"])
        print(
            f"{path.name}: {row['detected']} (predicted {row['predicted']}), onset {row['onset_time']:.2f} s at "
            f"x = {row['break_x']:.3f} m, arrival {row['arrival_time']:.2f} s, H_b = "
            f"{row['breaker_height'] / meta['spacing']:.1f} l0, d_b = {row['break_depth'] / meta['spacing']:.1f} l0, "
            f"u/c = {row['crest_speed']:.2f}, overhang {row['overhang'] / meta['spacing']:.0f} l0"
            + (
                f", first crest there at the linear phase speed {phase_arrival(row['break_x'], meta):.2f} s"
                if not math.isnan(row["onset_time"])
                else ""
            )
        )
        if args.onsets and not math.isnan(row["onset_time"]):
            draw_onset(frames, meta, row, out / f"{args.name}_onset_{path.stem}.png")
    heights = {r["wave_height"] for r in rows}
    if len(heights) != 1 or len(depths) != 1:
        raise SystemExit(f"frames of different sweeps: wave heights {heights}, depths {depths}")
    _write_csv(rows, out / f"{args.name}.csv")
    _plot(rows, out / f"{args.name}.png", heights.pop(), depths.pop())
    print(
        f"{_agreement(rows)} of {len(rows)} runs on the side of the Battjes lines their type predicts by the "
        f"overturning jet, {_agreement(rows, 'detected_rotation')} by the front's rotation; "
        f"wrote {out / args.name}.csv/.png"
    )


if __name__ == "__main__":
    main()
