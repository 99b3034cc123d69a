"""Issue 9, item 4: the 1D Stefan problem (planar evaporation front) against its exact similarity solution.

Water at 1 atm (rho 958 kg/m^3, C_p 4216 J/kg/K, k 0.679 W/m/K, h_fg 2.257e6 J/kg, T_sat 373.15 K), superheat
400 K (St = 0.747, lambda = 0.962), l0 = 0.1 mm, column 4 x 100 particles, 15 s (the front moves ~31 l0).
Prints the fronts and the energy balance for r_e = 4.0 l0 (the paper's Laplacian radius) and, with --radii,
for 2.1 and 3.1 l0 too; writes docs/boiling/stefan_front.png and stefan_profile.png.

    PYTHONPATH=$PWD python tools/stefan_problem.py [--radii 4.0 3.1 2.1] [--end-time 15]
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import warp as wp  # noqa: E402

from warp_mps.phase_change import StefanOptions, run_stefan, stefan_params, stefan_temperature  # noqa: E402

wp.config.log_level = wp.LOG_WARNING

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--radii", type=float, nargs="+", default=[4.0])
parser.add_argument("--end-time", type=float, default=15.0)
parser.add_argument("--rows", type=int, default=100)
parser.add_argument("--superheat", type=float, default=400.0)
parser.add_argument("--out", default="docs/boiling")
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)  # the plots at the end: fail now, not after the run

fig, ax = plt.subplots(figsize=(6, 4))
fig2, ax2 = plt.subplots(figsize=(6, 4))
for k, re in enumerate(args.radii):
    p = stefan_params(radius_laplacian=re)
    l0 = p.particle_spacing
    run = run_stefan(p, StefanOptions(height=args.rows * l0, superheat=args.superheat), end_time=args.end_time)
    half = run.times >= 0.5 * run.times[-1]
    slope = np.polyfit(np.sqrt(run.times[half]), run.front_energy[half], 1)[0]
    exact_slope = 2.0 * run.stefan_lambda * np.sqrt(run.diffusivity)
    lag = run.exact_front - run.front_energy
    print(f"r_e = {re} l0: lambda = {run.stefan_lambda:.4f}, alpha = {run.diffusivity:.4g} m^2/s")
    print("   t [s]   s_exact/l0   s_E/l0   s_rows/l0   (latent - sensible)/sensible")
    for i in range(0, len(run.times), max(1, len(run.times) // 10)):
        print(
            f"  {run.times[i]:6.2f}   {run.exact_front[i] / l0:9.3f}   {run.front_energy[i] / l0:7.3f}   "
            f"{run.front_rows[i] / l0:8.1f}   {run.energy_error[i]:+.2e}"
        )
    print(
        f"  end: s_E / s_exact - 1 = {run.front_energy[-1] / run.exact_front[-1] - 1:+.4f}; lag s_exact - s_E = "
        f"{lag[-1] / l0:.2f} l0 (range over the 2nd half {lag[half].min() / l0:.2f}-{lag[half].max() / l0:.2f} l0)"
    )
    print(
        f"  ds/d sqrt(t) over the 2nd half: {slope:.4e} m/s^0.5 against 2 lambda sqrt(alpha) = {exact_slope:.4e} "
        f"({slope / exact_slope - 1:+.4f}); max |energy error| {np.abs(run.energy_error).max():.2e}"
    )
    # profile against the exact one moved by the measured lag (the same front position)
    order = np.argsort(run.depth)
    t_inf = 373.15 + args.superheat
    shifted = stefan_temperature(run.depth + lag[-1], run.times[-1], run.stefan_lambda, run.diffusivity, t_inf, 373.15)
    dev = np.abs(run.temperature - run.exact_temperature).max() / args.superheat
    dev_shift = np.abs(run.temperature - shifted).max() / args.superheat
    print(f"  profile: max |T - T_exact| / (T_inf - T_sat) = {dev:.4f}; against T_exact(x + lag): {dev_shift:.4f}")
    c = f"C{k}"
    ax.plot(np.sqrt(run.times), run.front_energy / l0, "-", color=c, label=f"MPS, $r_e$ = {re} $l_0$ (energy)")
    ax.step(np.sqrt(run.times), run.front_rows / l0, ":", color=c, where="post", lw=0.8)
    ax2.plot(run.depth[order] / l0, run.temperature[order], ".", color=c, ms=3, label=f"MPS, $r_e$ = {re} $l_0$")
ax.plot(np.sqrt(run.times), run.exact_front / l0, "k--", label=r"exact $2\lambda\sqrt{\alpha t}$")
ax.set_xlabel(r"$\sqrt{t}$ [s$^{1/2}$]")
ax.set_ylabel("evaporated depth s / $l_0$")
st = stefan_params().specific_heat * args.superheat / 2.257e6
ax.set_title(f"Stefan problem, St = {st:.3f} (dotted: whole rows)")
ax.legend()
fig.tight_layout()
fig.savefig(f"{args.out}/stefan_front.png", dpi=120)
xs = np.linspace(0, run.depth.max(), 400)
ax2.plot(
    xs / l0,
    stefan_temperature(xs, run.times[-1], run.stefan_lambda, run.diffusivity, 373.15 + args.superheat, 373.15),
    "k--",
    label="exact",
)
ax2.set_xlabel("depth below the initial surface / $l_0$")
ax2.set_ylabel("T [K]")
ax2.set_title(f"temperature at t = {run.times[-1]:.1f} s")
ax2.legend()
fig2.tight_layout()
fig2.savefig(f"{args.out}/stefan_profile.png", dpi=120)
