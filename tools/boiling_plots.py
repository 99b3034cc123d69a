"""Plots of tools/boiling_run.py's runs (issue 9, engineer C): bubble radius against time (with Fritz's departure
radius), the heat split against wall superheat, and a frame sequence of the first run, under docs/boiling/.

    PYTHONPATH=$PWD python tools/boiling_plots.py /tmp/boil106.pkl /tmp/boil110.pkl /tmp/boil114.pkl
"""

import argparse
import os
import pickle

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from warp_mps.boiling import planar_departure_radius  # noqa: E402
from warp_mps.boiling_analysis import DEPARTURE_HOLD, base_width, departure, run_params  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("runs", nargs="+")
parser.add_argument("--out", default="docs/boiling", help="folder for the PNGs (made if missing)")
parser.add_argument("--frames-of", type=int, default=None, help="index of the run whose frames to draw (110 C)")
parser.add_argument("--frames-png", default="nucleate_frames.png")
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)  # the plots at the end: fail now, not after the run

runs = [pickle.load(open(path, "rb")) for path in args.runs]
runs.sort(key=lambda r: r["args"]["wall"])

fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4))
for r in runs:
    a = r["history"]
    (line,) = ax.plot(1e3 * a["times"], 1e3 * a["radius"], lw=1, label=f"T_w = {r['args']['wall']:g} C")
    k = departure(a["times"], a["touching"], hold=DEPARTURE_HOLD)
    if k is not None:
        ax.plot(1e3 * a["times"][k], 1e3 * a["radius"][k], "ko")
    params = run_params(r)  # each run's own l0 (the foot is measured in it)
    base = [(t, base_width(x, kinds, params)) for t, x, kinds, _ in r["frames"]]
    bx.plot([1e3 * t for t, _ in base], [1e3 * b for _, b in base], "o-", ms=2, lw=1, color=line.get_color())
ax.axhline(1e3 * runs[0]["fritz_radius"], color="k", ls="--", lw=0.8, label="Fritz departure radius (45 deg, 3D)")
ax.axhline(1e3 * planar_departure_radius(params, 45.0), color="k", ls=":", lw=0.8, label="2D force balance (45 deg)")
ax.set_xlabel("t [ms]")
ax.set_ylabel("equivalent radius sqrt(V_b / pi) [mm]")
ax.set_title("nucleate boiling scene, bulk 96 C (dots: departure)")
ax.legend(fontsize=7)
bx.set_xlabel("t [ms]")
bx.set_ylabel("width of the bubble's foot on the wall [mm]")
bx.set_title("foot (void below y = l0/2), every frame")
fig.tight_layout()
fig.savefig(f"{args.out}/nucleate_radius.png", dpi=120)

fig, ax = plt.subplots(figsize=(6, 4))
superheat = np.array([r["args"]["wall"] - 100.0 for r in runs])
width = 0.006
for key, label in (("latent", "latent"), ("conduction", "conduction (wall)"), ("convection", "convection")):
    q = [r["history"][key][-1] / (r["history"]["times"][-1] * width) for r in runs]
    ax.plot(superheat, np.array(q) * 1e-3, "o-", label=label)
ax.set_xlabel("wall superheat T_w - T_sat [K]")
ax.set_ylabel("mean heat flux over the heated wall [kW/m^2]")
ax.set_title("heat transfer split (mean over each run)")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(f"{args.out}/nucleate_heat_split.png", dpi=120)

walls = [r["args"]["wall"] for r in runs]
pick = args.frames_of if args.frames_of is not None else (walls.index(110.0) if 110.0 in walls else 0)
frames = runs[pick]["frames"]
sel = np.linspace(0, len(frames) - 1, 8).round().astype(int)
fig, axs = plt.subplots(2, 4, figsize=(10, 8.6))
for ax, i in zip(axs.ravel(), sel, strict=True):
    t, x, kinds, temp = frames[i]
    f = kinds == 0
    ax.scatter(1e3 * x[~f, 0], 1e3 * x[~f, 1], s=1, c="0.6", linewidths=0)
    ax.scatter(1e3 * x[f, 0], 1e3 * x[f, 1], s=2, c=temp[f] - 273.15, cmap="coolwarm", vmin=96, vmax=110, linewidths=0)
    ax.set_xlim(0.5, 5.5)
    ax.set_ylim(-0.4, 6.3)
    ax.set_aspect("equal")
    ax.set_title(f"{1e3 * t:.0f} ms", fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])
fig.suptitle(f"T_w = {runs[pick]['args']['wall']:g} C, bulk 96 C: particles coloured by T (96-110 C)")
fig.tight_layout()
fig.savefig(f"{args.out}/{args.frames_png}", dpi=75)
print("wrote", f"{args.out}/nucleate_radius.png, nucleate_heat_split.png, nucleate_frames.png")
