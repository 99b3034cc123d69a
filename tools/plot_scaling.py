"""Log-log plot of time per step against particle count from bench JSON and tools/time_dam_break.py records.

`python tools/plot_scaling.py docs/bench/cpu_2d.json --runs docs/bench/t100.json docs/bench/t200.json
--out docs/bench/scaling.png`
"""

import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("bench", nargs="+", help="JSON written by python -m warp_mps bench --json")
parser.add_argument("--runs", nargs="*", default=[], help="JSON lines of tools/time_dam_break.py, as PATH[=LABEL]")
parser.add_argument("--out", default="docs/bench/scaling.png")
args = parser.parse_args()

fig, ax = plt.subplots(figsize=(6, 4.2))
groups = {}  # (device name, dim) -> [(particles, ms, date)], joined over files (one size per file is fine)
for path in args.bench:
    rep = json.load(open(path))
    for r in rep["runs"]:
        for stage, solver in (("whole step", "Jacobi"), ("whole step, multigrid", "multigrid")):
            if stage in r["stages"]:
                key = (rep["device_name"], rep["dim"], solver)
                groups.setdefault(key, []).append((r["particles"], r["stages"][stage]["median_s"] * 1e3, rep["date"]))
for (name, dim, solver), pts in groups.items():
    pts.sort()
    dates = sorted({d for _, _, d in pts})
    style = "o-" if solver == "Jacobi" else "D-"
    label = f"bench, {name} {dim}D, {solver}-PCG ({', '.join(dates)})"
    ax.loglog([p[0] for p in pts], [p[1] for p in pts], style, label=label)
for spec in args.runs:
    path, _, note = spec.partition("=")
    by_device = {}
    for line in open(path):
        if line.strip():
            r = json.loads(line)
            by_device.setdefault((r["device_name"], r["dim"]), []).append(r)
    for (name, dim), rs in by_device.items():
        rs.sort(key=lambda r: r["particles"])
        label = f"dam-break run, {name} {dim}D" + (f" ({note})" if note else "")
        ax.loglog([r["particles"] for r in rs], [r["median_ms_per_step"] for r in rs], "s--", label=label)
n_ref = [1e3, 1e5]
ax.loglog(n_ref, [1.0, 100.0], "k:", lw=0.8, label="slope 1")
ax.set(xlabel="particles", ylabel="time per step [ms]", title="MPS step, float32, CG to 1e-6")
ax.grid(alpha=0.3, which="both")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(args.out, dpi=110)
print(args.out)
