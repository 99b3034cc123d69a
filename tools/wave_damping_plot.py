"""Figure of the damping study (docs/wave_breaking.md): gauge records of one run and the decay per wavelength of
every run in a JSON-lines file written by tools/wave_damping.py.

    python tools/wave_damping_plot.py docs/breaking/damping.jsonl /tmp/wd/default15.npz --out docs/breaking/damping.png
"""

import argparse
import json

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("jsonl")
parser.add_argument("npz")
parser.add_argument("--out", default="docs/breaking/damping.png")
args = parser.parse_args()

records = [json.loads(line) for line in open(args.jsonl) if line.strip()]
# the table of docs/wave_breaking.md; +- from the standard errors of the two mean heights (std / sqrt(waves))
print("| run | h/l0 | --set | H(x1) [cm] | H(x2) [cm] | lost per wavelength | +- |")
print("|---|---|---|---|---|---|---|")
for r in records:
    se = [s / np.sqrt(w) / h for s, w, h in zip(r["height_std"], r["waves"], r["heights"], strict=True)]
    d_rate = np.hypot(se[0], se[-1]) / (r["gauges"][-1] - r["gauges"][0])
    lost = 100 * r["per_wavelength"]
    err = 100 * np.exp(-r["rate"] * r["wavelength"]) * d_rate * r["wavelength"]
    print(
        f"| {r['label']} | {r['h_over_l0']} | {' '.join(r['set']) or '-'} | {100 * r['heights'][0]:.2f} | "
        f"{100 * r['heights'][-1]:.2f} | {lost:.1f} % | {err:.1f} |"
    )
d = np.load(args.npz)
fig, (a0, a1) = plt.subplots(1, 2, figsize=(11, 3.8), gridspec_kw={"width_ratios": [1.2, 1]})
for g, x in enumerate(d["gauges"]):
    a0.plot(d["t"], d["eta"][:, g] * 100, lw=0.9, label=f"x = {x:.2f} m")
    a0.axvspan(*d["windows"][g], color=f"C{g}", alpha=0.08)
a0.axhline(0, color="k", lw=0.5)
a0.set(xlabel="t [s]", ylabel="eta [cm]", title=f"gauges, {d['label']} (windows shaded)")
a0.legend(fontsize=8)
a0.grid(alpha=0.3)
labels = [f"{r['label']} (h/l0 {r['h_over_l0']})" for r in records]
values = [100 * r["per_wavelength"] for r in records]
y = np.arange(len(records))
a1.barh(y, values, color=["C3" if v > 5 else "C0" for v in values])
a1.axvline(100 * (1 - np.exp(-records[0]["viscous_rate"] * records[0]["wavelength"])), color="k", ls="--", lw=1)
a1.set_yticks(y, labels, fontsize=7)
a1.invert_yaxis()
a1.set(xlabel="height lost per wavelength [%] (dashed: viscous theory)", title="decay along the flat bed")
a1.grid(alpha=0.3, axis="x")
fig.tight_layout()
fig.savefig(args.out, dpi=110)
