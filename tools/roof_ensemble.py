"""Issue 9, items 1 and 5: an ensemble of the stable roof (warp_mps.rayleigh_taylor.roof_run), potential_share x the
starting amplitude (the perturbation), at water's own viscosity with surface tension. Prints, per run, when more
than 5 particles have rained into the void, the first mode's range against linear theory's, the rms of a_1 - theory
over the first 50 ms and the vapour kept; plots a_1 against theory, one panel per share.

    PYTHONPATH=$PWD python tools/roof_ensemble.py --shares 0.2,0.3,0.4 --amplitudes 2e-4,2.5e-4,3e-4 \
        --png docs/boiling/roof_ensemble.png

The defaults are docs/boiling.md's stable roof ("A liquid layer on vapour"): W = H = 6 mm < 7.87 mm, G = 2 mm,
l0 = 0.25 mm, 150 ms; 30-60 s a run on a CPU.
"""

import argparse
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import warp as wp  # noqa: E402

from warp_mps.cli import add_run_options, comma_floats, run_changes  # noqa: E402
from warp_mps.rayleigh_taylor import roof_run  # noqa: E402

wp.config.log_level = wp.LOG_WARNING


parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--shares", type=comma_floats, default=[0.3], help="potential_share values, comma-separated")
parser.add_argument("--amplitudes", type=comma_floats, default=[2.5e-4], help="a_0 values [m], comma-separated")
parser.add_argument("--spacing", type=float, default=2.5e-4, help="l0 [m]")
parser.add_argument("--width", type=float, default=0.006, help="W [m]")
parser.add_argument("--depth", type=float, default=0.006, help="H [m]")
parser.add_argument("--gap", type=float, default=0.002, help="G [m]")
parser.add_argument("--end-time", type=float, default=0.15, help="[s]")
parser.add_argument("--png", default="", help="plot path (none: no plot)")
add_run_options(parser)
parser.set_defaults(surface_tension=0.0589)
args = parser.parse_args()
if args.surface_tension <= 0.0:
    parser.error(f"--surface-tension {args.surface_tension!r}: the hybrid needs sigma > 0")

runs = {}
for share in args.shares:
    for a0 in args.amplitudes:
        t0 = time.time()
        r = roof_run(
            spacing=args.spacing,
            width=args.width,
            depth=args.depth,
            gap=args.gap,
            amplitude=a0,
            end_time=args.end_time,
            device=args.device,
            changes=run_changes(args) | {"potential_share": share},
        )
        t, a, theory = r["times"], r["mode"], r["theory"]
        wet = np.flatnonzero(r["rain"] > 5)
        rained = f"{t[wet[0]] * 1e3:6.1f} ms" if wet.size else "   never"
        held = t < (t[wet[0]] if wet.size else np.inf)
        early = t < 0.05
        rms = float(np.sqrt(np.mean((a[early] - theory[early]) ** 2)))
        kept = r["vapour_mass"][-1] / r["vapour_mass"][0]
        print(
            f"share {share:.2f}, a_0 {a0 * 1e3:.3f} mm: > 5 rained {rained}; a_1 while held "
            f"[{a[held].min() * 1e3:.3f}, {a[held].max() * 1e3:.3f}] mm, theory [{theory.min() * 1e3:.3f}, "
            f"{theory.max() * 1e3:.3f}]; rms(a_1 - theory, < 50 ms) {rms * 1e3:.3f} mm; most rained "
            f"{int(r['rain'].max())}; m_v kept {kept:.3f}; ended {r['ended']} at {t[-1]:.4f} s; "
            f"{time.time() - t0:.0f} s",
            flush=True,
        )
        runs[(share, a0)] = r

if args.png:
    fig, axes = plt.subplots(1, len(args.shares), figsize=(4.0 * len(args.shares), 3.2), squeeze=False, sharey=True)
    for ax, share in zip(axes[0], args.shares, strict=True):
        for i, a0 in enumerate(args.amplitudes):
            r = runs[(share, a0)]
            ax.plot(r["times"], r["mode"] * 1e3, color=f"C{i}", lw=0.8, label=f"a_0 {a0 * 1e3:g} mm")
            ax.plot(r["times"], r["theory"] * 1e3, color=f"C{i}", ls="--", lw=0.8)
        ax.set_title(f"potential_share {share:g}", fontsize=9)
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=7)
    axes[0][0].set_ylabel("a_1 [mm] (dashed: linear theory)")
    fig.suptitle(f"stable roof, W = {args.width * 1e3:g} mm, W / l0 = {args.width / args.spacing:.0f}", fontsize=9)
    fig.tight_layout()
    fig.savefig(args.png, dpi=120)
    print(f"wrote {args.png}")
