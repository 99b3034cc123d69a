"""The nucleate boiling scene stepped two ways (issue 9, engineer C; docs/boiling.md, "A robust start"): R_eq(t) of a
tools/boiling_run.py run in whole steps against one with --land-on-frames (MPSSolver.advance_to's sequence), the
difference every 5 ms and a plot.

    PYTHONPATH=$PWD python tools/boiling_stepping.py /tmp/s4b/boil110_80.pkl /tmp/s4b/boil110f.pkl
"""

import argparse
import pickle

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("whole")
parser.add_argument("frames")
parser.add_argument("--out", default="docs/boiling/nucleate_stepping.png")
parser.add_argument("--from-time", type=float, default=0.015, help="start of the band [s]")
args = parser.parse_args()

a, b = (pickle.load(open(path, "rb"))["history"] for path in (args.whole, args.frames))
end = min(a["times"][-1], b["times"][-1])
grid = np.arange(0.005, end + 1e-9, 0.005)
ra, rb = np.interp(grid, a["times"], a["radius"]), np.interp(grid, b["times"], b["radius"])
for t, x, y in zip(grid, ra, rb, strict=True):
    print(
        f"t = {1e3 * t:5.1f} ms: R_eq whole steps {1e3 * x:.3f} mm, "
        f"landing on frames {1e3 * y:.3f} mm ({y / x - 1:+.1%})"
    )
fine = np.linspace(args.from_time, end, 400)
ra_f, rb_f = np.interp(fine, a["times"], a["radius"]), np.interp(fine, b["times"], b["radius"])
rel = rb_f / ra_f - 1.0
print(
    f"from {1e3 * args.from_time:g} ms to {1e3 * end:g} ms: (frames / whole - 1) between {rel.min():+.1%} and "
    f"{rel.max():+.1%}, rms {np.sqrt(np.mean(rel**2)):.1%}"
)
fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(1e3 * a["times"], 1e3 * a["radius"], lw=1, label=f"whole steps ({int(np.sum(a['times'] <= end + 1e-9))} steps)")
ax.plot(
    1e3 * b["times"],
    1e3 * b["radius"],
    lw=1,
    label=f"steps landing on 2 ms frames ({int(np.sum(b['times'] <= end + 1e-9))} steps)",
)
ax.set_xlim(0, 1e3 * end)
ax.set_xlabel("t [ms]")
ax.set_ylabel("equivalent radius of the largest void [mm]")
ax.set_title("T_w = 110 C, balanced start: two step sequences")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(args.out, dpi=110)
print("wrote", args.out)
