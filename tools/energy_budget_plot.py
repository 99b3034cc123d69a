"""Plot the standing-wave runs of tools/energy_budget.py (their --npz files): the wave's energy against t / T per
configuration (the mode's kinetic energy M A^2 / 2 at its peak in each half period, where the surface is flat, over
the linear wave energy E0; averaged over the runs of a configuration), and the cumulative work of each stage on the
mode for the first run.

    python tools/energy_budget_plot.py "default 15@/tmp/a.npz,/tmp/b.npz" "default 20@/tmp/c.npz" \
        --out docs/breaking/energy_budget.png
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

parser = argparse.ArgumentParser()
parser.add_argument("configs", nargs="+", help="LABEL@RUN.npz[,RUN.npz...]")
parser.add_argument("--viscous-gamma", type=float, default=7.56e-3, help="1/s, linear viscous theory (the tool's)")
parser.add_argument("--out", required=True)
args = parser.parse_args()

fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(13, 4.8))
first = None
for config in args.configs:
    label, paths = config.rsplit("@", 1)
    peaks = []
    for path in paths.split(","):
        d = np.load(path)
        t, T = d["t"], float(d["T"])
        half = np.floor(2 * t / T).astype(int)
        peaks.append([(d["A"][half == n] ** 2).max() for n in range(half.max())])
        first = first or (d, label)
    count = min(len(p) for p in peaks)
    mean = np.mean([p[:count] for p in peaks], axis=0)
    ax0.plot(0.5 * np.arange(count) + 0.25, mean, "o-", ms=3, label=f"{label} ({len(peaks)} runs)")
d0, _ = first
T0 = float(d0["T"])
s = np.linspace(0, 5, 50)
ax0.plot(s, np.exp(-2 * args.viscous_gamma * s * T0), "k--", lw=1, label="linear viscous theory")
ax0.set_yscale("log")
ax0.set_ylim(5e-3, 2)
ax0.set_xlabel("t / T")
ax0.set_ylabel("wave energy / E0 (peak M A^2 / 2 per half period)")
ax0.set_title("standing wave, mode 1, a/h = 0.05")
ax0.grid(alpha=0.3)
ax0.legend(fontsize=8)
d, label = first
t, T, E0 = d["t"], float(d["T"]), float(d["E0"])
for key, name in (
    ("M_pressure", "pressure (eq. 6, all)"),
    ("M_collision", "collision"),
    ("M_viscosity", "viscosity"),
    ("M_gravity", "gravity"),
    ("dKE_mode", "sum = mode's dKE"),
):
    ax1.plot(t / T, d[key] / E0, lw=1.0, label=name)
ax1.set_xlabel("t / T")
ax1.set_ylabel("cumulative work on the mode / E0")
ax1.set_title(f"work of each stage on the mode ({label})")
ax1.grid(alpha=0.3)
ax1.legend(fontsize=8)
fig.tight_layout()
fig.savefig(args.out, dpi=110)
print(args.out)
