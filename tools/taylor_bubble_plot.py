"""Nose height against time of several tools/taylor_bubble.py runs (their --pickle files) on one plot, each with the
slope of U = 0.23 sqrt(g h) through its fit window's start, and a table of the fits (issue 9, item 5).

    PYTHONPATH=$PWD python tools/taylor_bubble_plot.py a.pkl b.pkl ... --labels A B ... --png out.png
"""

import argparse
import pickle

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("pickles", nargs="+")
parser.add_argument("--labels", nargs="*", default=None)
parser.add_argument("--png", default="")
args = parser.parse_args()
labels = args.labels or args.pickles
if len(labels) != len(args.pickles):
    parser.error("give one label per pickle")

fig, ax = plt.subplots(figsize=(6.5, 4.5))
print("run | h / l0 | end [s] | fit window [s] | U [m/s] | U / 0.23 sqrt(g h) | V_b / V_0 at the end | voids at end")
for k, (path, label) in enumerate(zip(args.pickles, labels, strict=True)):
    with open(path, "rb") as f:
        data = pickle.load(f)
    a, r = data["args"], data["run"]
    t, y, w = r["times"], r["nose"], r["window"]
    filled = r["volume"][-1] < 0.05 * r["volume"][0]  # the void filled: thin grey, not to hide the others
    style = dict(color="0.6", lw=0.6, ls="--") if filled else dict(color=plt.cm.tab20(k % 20), lw=1.2)
    (line,) = ax.plot(t, y * 1e3, label=label + (" (filled)" if filled else ""), **style)
    if w.any():
        t0 = t[w][0]
        y0 = y[w][0]
        tt = np.array([t0, t[-1]])
        ax.plot(tt, (y0 + r["reference"] * (tt - t0)) * 1e3, ":", color=line.get_color(), lw=1)
        window = f"{t[w][0]:.3f}-{t[w][-1]:.3f}"
    else:
        window = "-"
    print(
        f"{label} | {a['width'] / a['spacing']:.0f} | {t[-1]:.3f} | {window} | {r['rise_velocity']:.4f} | "
        f"{r['rise_velocity'] / r['reference']:.3f} | {r['volume'][-1] / r['volume'][0]:.2f} | {r['count'][-1]}"
    )
ax.set_xlabel("t [s] (after the bubble is cut in)")
ax.set_ylabel("nose height [mm]")
ax.set_title("2D Taylor bubble, h = 24 mm; dotted: 0.23 sqrt(g h) from each fit's start", fontsize=9)
ax.legend(fontsize=7)
fig.tight_layout()
if args.png:
    fig.savefig(args.png, dpi=120)
