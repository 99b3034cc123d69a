"""The apparent contact angle of the nucleate boiling scene's bubble while it sits on the wall (issue 9, items 3 and
6; docs/boiling.md, "The bubble's foot angle in the scene").

    PYTHONPATH=$PWD python tools/boiling_foot_angle.py boil_ma110.pkl t110.pkl ... --png foot_angle.png

For every frame of each run of tools/boiling_run.py: the largest bubble's void area A and foot width on the wall
(warp_mps.boiling_analysis.largest_bubble_foot), and the angle in the liquid of the 2D circular cap with that area on
that foot (apparent_contact_angle). Prints the median and range over time windows while the bubble touches the wall,
then per run the first departure of at least the placed bubble's radius (warp_mps.bubble_tracks), the widest foot
of the first 5-30 ms and R_eq at 40 ms, and plots the angle against time with the set angle.
"""

import argparse
import pickle

import numpy as np

from warp_mps.boiling import NucleateBoilingOptions
from warp_mps.boiling_analysis import apparent_contact_angle, largest_bubble_foot, run_params
from warp_mps.bubble_tracks import track_bubbles

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("runs", nargs="+", help="pickles of tools/boiling_run.py")
parser.add_argument("--windows", type=float, nargs="+", default=[0.0, 0.01, 0.02, 0.04, 0.08, 0.15], help="[s] edges")
parser.add_argument("--png", default=None, help="plot of the apparent angle against time")
args = parser.parse_args()

edges = np.asarray(args.windows)
print(
    "| run | set | apparent angle [deg]: median (min-max) over "
    + " / ".join(f"{1e3 * a:g}-{1e3 * b:g}" for a, b in zip(edges[:-1], edges[1:], strict=True))
    + " ms | foot [mm] at the window ends |"
)
print("|---|---|---|---|")
curves, summary = [], []
for path in args.runs:
    with open(path, "rb") as f:
        run = pickle.load(f)
    p = run_params(run)
    if not run.get("frames"):
        print(f"| {path} | - | no frames in the pickle, skipped | - |")
        continue
    rows = []
    for t, x, kinds, _temperature in run["frames"]:
        area, foot = largest_bubble_foot(x, kinds, p)
        rows.append((t, foot, apparent_contact_angle(area, foot)))
    t, foot, angle = (np.array(c) for c in zip(*rows, strict=True))
    cells, feet = [], []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        inside = (t >= a) & (t < b) & np.isfinite(angle)
        cells.append(
            f"{np.median(angle[inside]):.1f} ({angle[inside].min():.1f}-{angle[inside].max():.1f})"
            if inside.any()
            else "-"
        )
        k = np.searchsorted(t, b) - 1
        feet.append(f"{1e3 * foot[k]:.1f}" if 0 <= k < t.size and np.isfinite(foot[k]) else "-")
    name = path.rsplit("/", 1)[-1]
    set_angle = run["args"].get("contact_angle", 45.0)
    print(
        f"| {name} ({run['args']['wall']:g} C) | {set_angle:g} | " + " / ".join(cells) + " | " + " / ".join(feet) + " |"
    )
    curves.append((name, set_angle, t, angle))
    early = (t >= 0.005) & (t <= 0.03)
    tracks = track_bubbles(run["frames"], p)
    first = tracks.first_departure(NucleateBoilingOptions().bubble_radius)  # as tools/boiling_tracks.py counts
    h = run["history"]
    k40 = min(np.searchsorted(h["times"], 0.04), len(h["times"]) - 1)
    summary.append(
        (
            f"{name} ({run['args']['wall']:g} C, {set_angle:g} deg)",
            f"{1e3 * first.time:.1f} ms" if first is not None else "none",
            f"{1e3 * np.nanmax(foot[early]):.1f}" if np.isfinite(foot[early]).any() else "-",
            f"{1e3 * h['radius'][k40]:.3f}",
        )
    )

print("\n| run | departure (frames' tracker) | widest foot over 5-30 ms [mm] | R_eq at 40 ms [mm] |\n|---|---|---|---|")
for row in summary:
    print("| " + " | ".join(row) + " |")

if args.png:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for n, (name, set_angle, t, angle) in enumerate(curves):
        c = plt.get_cmap("tab10")(n % 10)
        ax.plot(1e3 * t, angle, ".-", ms=3, lw=0.8, color=c, label=f"{name} (set {set_angle:g} deg)")
        ax.axhline(set_angle, color=c, ls=":", lw=0.8)
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("apparent contact angle in the liquid [deg]")
    ax.set_title("the bubble's foot: the 2D circular cap of its area on its foot width", fontsize=9)
    ax.set_ylim(0.0, 180.0)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.png, dpi=110)
    print(f"wrote {args.png}")
