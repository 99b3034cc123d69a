"""The paper's Fig. 15 for the nucleate boiling scene (issue 9, engineer C; docs/boiling.md, "Heat transfer against
superheat"): the total heat flux of a boiling cycle against the wall superheat, with Rohsenow's boiling curve, and the
cycle's split into latent heat, convection and conduction, from tools/boiling_run.py's runs.

    PYTHONPATH=$PWD python tools/boiling_fig15.py /tmp/s4b/boil106.pkl /tmp/s4b/boil110.pkl /tmp/s4b/boil114.pkl

The cycle (warp_mps.boiling_analysis.boiling_cycle): waiting t_w (Han & Griffith's criterion, pure conduction) plus
growth to departure t_d (or t_d = --growth-end, 80 ms, when the bubble did not depart: marked open); the 2D slice
mapped to an axisymmetric bubble about its axis (r-z); a site's area pi R_s^2 with R_s the tank's half width
(3 mm). The total heat flux q = N_a E_cycle / (t_w + t_d) with N_a of Lemmert & Chawla 1977;
q_s = E_cycle / (pi R_s^2 (t_w + t_d)) a site alone on its area.
"""

import argparse
import os
import pickle

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from warp_mps.boiling import boiling_params  # noqa: E402
from warp_mps.boiling_analysis import (  # noqa: E402
    DEPARTURE_HOLD,
    boiling_cycle,
    departure,
    lemmert_chawla_site_density,
    rohsenow_heat_flux,
    run_params,
)
from warp_mps.bubble_tracks import track_bubbles  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("runs", nargs="+")
parser.add_argument("--out", default="docs/boiling", help="folder for nucleate_fig15.png (made if missing)")
parser.add_argument("--bulk", type=float, default=96.0, help="T_b [C] of the runs")
parser.add_argument("--site-radius", type=float, default=3.0e-3, help="R_s [m]")
parser.add_argument(
    "--growth-end", type=float, default=0.08, help="t_d [s] of a run whose bubble did not depart (the same for all)"
)
parser.add_argument(
    "--frames-departure",
    action="store_true",
    help="the departure from every bubble tracked over the frames (warp_mps.bubble_tracks), not the largest void's",
)
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)  # the plots at the end: fail now, not after the run

water = boiling_params(surface_tension=0.0589)  # water's own properties (the correlations), not the scene's x30
runs = sorted((pickle.load(open(path, "rb")) for path in args.runs), key=lambda r: r["args"]["wall"])
rows = []
for r in runs:
    wall = r["args"]["wall"]
    h = r["history"]
    gone = departure(h["times"], h["touching"], hold=DEPARTURE_HOLD)
    tracked = None
    if args.frames_departure:
        events = track_bubbles(r["frames"], run_params(r)).departures
        gone = tracked = int(np.searchsorted(h["times"], events[0].time - 1e-12)) if events else None
    end = None if gone is not None else int(np.searchsorted(h["times"], args.growth_end - 1e-9))
    c = boiling_cycle(
        h,
        water,
        waiting_time=r["info"]["waiting_time"],
        superheat_bulk=wall - args.bulk,
        site_radius=args.site_radius,
        end=end,
        departure_index=tracked,
    )
    n_a = float(lemmert_chawla_site_density(wall - 100.0))
    area = np.pi * args.site_radius**2
    rows.append((wall - 100.0, c, n_a))
    print(
        f"T_w = {wall:g} C: t_w = {c.waiting_time:.3f} s, t_d = {1e3 * c.growth_time:.1f} ms "
        f"({'departed' if c.departed else 'no departure: growth window'}); per cycle [mJ]: waiting conduction "
        f"{1e3 * c.waiting_heat:.3f}, growth wall heat {1e3 * c.conduction:.3f}, latent {1e3 * c.latent:.3f}, "
        f"convection {1e3 * c.convection:.3f}; q_s = {1e-3 * c.site_flux:.2f} kW/m^2, N_a = {n_a:.3g} /m^2 "
        f"(N_a pi R_s^2 = {n_a * area:.1f}), q = N_a E / t_c = {1e-3 * c.total_flux(n_a):.1f} kW/m^2, Rohsenow "
        f"{1e-3 * float(rohsenow_heat_flux(water, wall - 100.0)):.1f} kW/m^2"
    )

dt = np.array([row[0] for row in rows])
done = np.array([row[1].departed for row in rows])
q = np.array([row[1].total_flux(row[2]) for row in rows])
qs = np.array([row[1].site_flux for row in rows])
line = np.linspace(max(dt.min() - 1.0, 0.5), dt.max() + 1.0, 100)

fig, axs = plt.subplots(1, 3, figsize=(15, 4.4))
ax = axs[0]
for c_sf, style in ((0.013, "-"), (0.0068, ":")):
    ax.plot(
        line,
        1e-3 * rohsenow_heat_flux(water, line, c_sf=c_sf),
        "k" + style,
        lw=1,
        label=f"Rohsenow 1952, C_sf = {c_sf}",
    )
for sel, fill, note in ((done, None, "departed"), (~done, "none", f"no departure: t_d = {1e3 * args.growth_end:g} ms")):
    if sel.any():
        ax.plot(
            dt[sel], 1e-3 * q[sel], "ro", ms=7, mfc=fill, label=f"N_a E_cycle / t_cycle, Lemmert & Chawla N_a ({note})"
        )
        ax.plot(
            dt[sel], 1e-3 * qs[sel], "bs", ms=7, mfc=fill, label=f"E_cycle / (pi R_s^2 t_cycle), R_s = 3 mm ({note})"
        )
ax.set_yscale("log")
ax.set_xlabel("wall superheat T_w - T_sat [K] (bulk 96 C)")
ax.set_ylabel("total heat flux [kW/m^2]")
ax.set_title("heat transfer against superheat (cf. the paper's Fig. 15)")
ax.set_ylim(5.0, 2.0e4)
ax.legend(fontsize=6.5, loc="upper left")

ax = axs[1]
width = 0.6
for i, (d, c, _n) in enumerate(rows):
    per = 1.0 / (np.pi * args.site_radius**2 * c.period) * 1e-3  # J -> kW/m^2 over the cycle
    rest = c.energy - c.latent - c.convection
    parts = [
        ("latent (to t_d)", c.latent, "tab:red"),
        ("convection (through the layer's top, to t_d)", c.convection, "tab:green"),
        ("conduction (the rest: held in the layer)", rest, "tab:blue"),
    ]
    bottom = 0.0
    for name, e, color in parts:
        hatch = None if c.departed else "//"
        ax.bar(d, e * per, width, bottom=bottom, color=color, label=name if i == 0 else None, hatch=hatch)
        bottom += e * per
ax.set_xlabel("wall superheat T_w - T_sat [K]")
ax.set_ylabel("cycle-mean flux of a site [kW/m^2]")
ax.set_title("a cycle's wall heat E_cycle, split (hatched: no departure)")
ax.legend(fontsize=7)

ax = axs[2]
growth = {k: [] for k in ("wall", "latent", "convection")}
for _d, c, _n in rows:
    per = 1.0 / (np.pi * args.site_radius**2 * c.growth_time) * 1e-3
    growth["wall"].append(c.conduction * per)
    growth["latent"].append(c.latent * per)
    growth["convection"].append(c.convection * per)
ax.plot(dt, growth["wall"], "o-", color="tab:blue", label="wall heat (conduction, eq. 3)")
ax.plot(dt, growth["latent"], "o-", color="tab:red", label="latent (net evaporation)")
ax.plot(dt, growth["convection"], "o-", color="tab:green", label="convection (enthalpy through the layer's top)")
ax.set_xlabel("wall superheat T_w - T_sat [K]")
ax.set_ylabel("mean over the growth time, r-z, per pi R_s^2 [kW/m^2]")
ax.set_title("the growth period alone (the run)")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(f"{args.out}/nucleate_fig15.png", dpi=100)
print("wrote", f"{args.out}/nucleate_fig15.png")
