"""The nucleate boiling scene stepped two ways (issue 9, engineer C; docs/boiling.md, "A robust start"): R_eq(t) of a
tools/boiling_run.py run in whole steps against one with --land-on-frames (MPSSolver.advance_to's sequence), the
difference every 5 ms and a plot; pairs of runs (whole, frames), one panel each.

    PYTHONPATH=$PWD python tools/boiling_stepping.py /tmp/s4b/boil110_80.pkl /tmp/s4b/boil110f.pkl \
        /tmp/s4b/boil108.pkl /tmp/s4b/boil108f.pkl
"""

import argparse
import pickle

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("runs", nargs="+", help="pairs: whole-step run, frame-landing run")
parser.add_argument("--out", default="docs/boiling/nucleate_stepping.png")
parser.add_argument("--from-time", type=float, default=0.015, help="start of the band [s]")
args = parser.parse_args()
if len(args.runs) % 2:
    parser.error("runs come in pairs (whole steps, landing on frames)")

pairs = [args.runs[i : i + 2] for i in range(0, len(args.runs), 2)]
fig, axs = plt.subplots(1, len(pairs), figsize=(6 * len(pairs), 4), squeeze=False)
for ax, (whole, frames) in zip(axs[0], pairs, strict=True):
    ra_run, rb_run = (pickle.load(open(path, "rb")) for path in (whole, frames))
    a, b = ra_run["history"], rb_run["history"]
    wall = ra_run["args"]["wall"]
    end = min(a["times"][-1], b["times"][-1])
    grid = np.arange(0.005, end + 1e-9, 0.005)
    ra, rb = np.interp(grid, a["times"], a["radius"]), np.interp(grid, b["times"], b["radius"])
    print(f"T_w = {wall:g} C")
    for t, x, y in zip(grid, ra, rb, strict=True):
        print(
            f"  t = {1e3 * t:5.1f} ms: R_eq whole steps {1e3 * x:.3f} mm, "
            f"landing on frames {1e3 * y:.3f} mm ({y / x - 1:+.1%})"
        )
    fine = np.linspace(args.from_time, end, 400)
    rel = np.interp(fine, b["times"], b["radius"]) / np.interp(fine, a["times"], a["radius"]) - 1.0
    print(
        f"  from {1e3 * args.from_time:g} ms to {1e3 * end:g} ms: (frames / whole - 1) between {rel.min():+.1%} and "
        f"{rel.max():+.1%}, rms {np.sqrt(np.mean(rel**2)):.1%}"
    )
    na, nb = int(np.sum(a["times"] <= end + 1e-9)), int(np.sum(b["times"] <= end + 1e-9))
    ax.plot(1e3 * a["times"], 1e3 * a["radius"], lw=1, label=f"whole steps ({na} steps)")
    ax.plot(1e3 * b["times"], 1e3 * b["radius"], lw=1, label=f"steps landing on 2 ms frames ({nb} steps)")
    ax.set_xlim(0, 1e3 * end)
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("equivalent radius of the largest void [mm]")
    ax.set_title(f"T_w = {wall:g} C, balanced start: two step sequences")
    ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(args.out, dpi=100)
print("wrote", args.out)
