"""Departures of every bubble of tools/boiling_run.py's runs, read from their frames (issue 9, session 7;
warp_mps.bubble_tracks, docs/boiling.md "Departures read from the frames (session 7)").

    PYTHONPATH=$PWD python tools/boiling_tracks.py /tmp/s4b/boil1{06,08,10,12,14}.pkl --png /tmp/tracks.png

Prints, per run, the voids and slivers of the frames, the per-step detector's departure (largest void only) and each
departure event of the tracker: time, R_eq against Fritz's 0.5 fritz_departure_diameter(params, contact_angle), the
rise, and the remnant left on the wall. The plot: R_eq of every track against time (one colour per track; stars:
departures, open circles: the remnant at a departure; grey: the per-step largest void). Runs of the same wall
temperature, angle, l0 and thermal model (wall, interface mirror) are summed up as an ensemble at the end: how many
depart, and the mean and spread of their first departures' time and R_eq (of a bubble at least the placed one's
radius: a smaller void that necks off is a fragment); --ensemble-png draws each ensemble's R_eq
curves in one panel.
"""

import argparse
import pickle
import time

import numpy as np

from warp_mps.boiling import NucleateBoilingOptions, fritz_departure_diameter, planar_departure_radius
from warp_mps.boiling_analysis import DEPARTURE_HOLD, departure, lattice_spacing, run_params
from warp_mps.bubble_tracks import MAX_SPEED, track_bubbles

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("runs", nargs="+", help="pickles of tools/boiling_run.py")
parser.add_argument("--png", default=None, help="plot of R_eq per track against time")
parser.add_argument("--hold", type=float, default=DEPARTURE_HOLD, help="[s] shortest final stretch off the wall")
parser.add_argument("--max-speed", type=float, default=MAX_SPEED, help="[m/s] nearest-centroid fallback's reach")
parser.add_argument("--plot-min-frames", type=int, default=2, help="tracks shorter than this: dots, not lines")
parser.add_argument(
    "--min-departure-radius",
    type=float,
    default=NucleateBoilingOptions().bubble_radius,
    help="[m] ensembles count a run's first departure of at least this R_eq (a void smaller than the placed bubble "
    "that necks off is a fragment, not the bubble)",
)
parser.add_argument(
    "--ensemble-png",
    default=None,
    help="plot of each ensemble's per-step R_eq, one panel per ensemble, stars: departures",
)
args = parser.parse_args()


def off_stretches(h) -> str:
    """The per-step largest void's stretches off the wall (after touching it) of at least the hold, as text."""
    times, touching = np.asarray(h["times"]), np.asarray(h["touching"], dtype=bool)
    out, start = [], None
    for i in range(1, len(times)):
        if touching[i - 1] and not touching[i]:
            start = i
        elif start is not None and touching[i]:
            if times[i] - times[start] >= args.hold:
                out.append(f"{mm(times[start]):.2f}-{mm(times[i]):.2f} ms (R_eq {mm(h['radius'][start]):.3f} mm)")
            start = None
    return f"; off the wall, then touching again: {', '.join(out)}" if out else ""


def mm(x):
    return 1e3 * x


def first_departure(tracks):
    """The run's first departure of a bubble of at least --min-departure-radius, or None."""
    return tracks.first_departure(args.min_departure_radius)


results = []
for path in args.runs:
    with open(path, "rb") as f:
        run = pickle.load(f)
    ra = run.get("args", {})
    frames = run.get("frames") or []
    if len(frames) < 1:
        print(f"== {path}: no frames, skipped")
        continue
    p = run_params(run)
    l0 = p.particle_spacing
    if frames[0][0] == 0.0 and abs(lattice_spacing(frames[0]) / l0 - 1.0) > 0.01:
        print(f"   WARNING: the first frame's lattice is {mm(lattice_spacing(frames[0])):.4g} mm, not l0")
    angle = ra.get("contact_angle", 45.0)
    fritz = 0.5 * fritz_departure_diameter(p, angle)
    planar = planar_departure_radius(p, angle)
    start = time.perf_counter()
    tr = track_bubbles(frames, p, hold=args.hold, max_speed=args.max_speed)
    wall = time.perf_counter() - start
    t = tr.times
    counts = np.array([len(f.voids) for f in tr.frames])
    slivers = np.concatenate([f.slivers for f in tr.frames]) / l0**p.dim
    print(
        f"== {path}: T_w = {ra.get('wall', float('nan')):g} C, l0 = {mm(l0):.4g} mm, contact angle {angle:g} deg, "
        f"{len(frames[0][1])} particles, {len(frames)} frames to {mm(t[-1]):.1f} ms"
        + (f" (the run: {run['failure']})" if run.get("failure") else "")
    )
    per = np.array([len(f.slivers) for f in tr.frames])
    print(
        f"   voids per frame: median {np.median(counts):.0f}, max {counts.max()}; slivers dropped (enclosed holes "
        f"< {p.bubble_minimum_area:g} l0^2): {len(slivers)} in {len(frames)} frames (mean {per.mean():.1f}, max "
        f"{per.max()} per frame)" + (f", area {slivers.min():.2f}-{slivers.max():.2f} l0^2" if len(slivers) else "")
    )
    once = [tk for tk in tr.tracks.values() if len(tk.frames) == 1]
    line = f"   tracks: {len(tr.tracks)}, {len(once)} of them seen in one frame only"
    if once:
        area = np.array([tk.radius[0] for tk in once]) ** 2 * np.pi / l0**p.dim
        line += f" ({area.min():.1f}-{area.max():.1f} l0^2, {sum(tk.touching[0] for tk in once)} on the wall)"
    print(f"{line}; {1e3 * wall / len(frames):.0f} ms per frame")
    h = run.get("history") or {}
    k = departure(h["times"], h["touching"], hold=DEPARTURE_HOLD) if "touching" in h else None
    if "touching" not in h:
        print("   per-step detector: no per-step history in the pickle")
    elif k is None:
        print(f"   per-step detector (largest void): no departure by {mm(h['times'][-1]):.1f} ms" + off_stretches(h))
    else:
        print(
            f"   per-step detector (largest void): departure at {mm(h['times'][k]):.2f} ms, "
            f"R_eq = {mm(h['radius'][k]):.3f} mm"
        )
    print(f"   Fritz R_d = {mm(fritz):.3f} mm, the 2D contact-line balance {mm(planar):.3f} mm ({angle:g} deg)")
    if not tr.departures:
        print("   frames: no departure")
    for d in tr.departures:
        r = d.remnant
        rem = (
            "none on the wall"
            if r is None
            else f"track {r.ident}, R_eq {mm(r.radius):.3f} mm{' (necked off it)' if r.necked else ''}, "
            f"grows to {mm(r.max_radius):.3f} mm, seen to {mm(r.until):.1f} ms ({r.end})"
            + (", departs itself later" if r.departs else "")
        )
        print(
            f"   departure: track {d.ident} at t = {mm(d.time):.2f} ms, R_eq = {mm(d.radius):.3f} mm (Fritz "
            f"{d.radius / fritz - 1:+.1%}, 2D balance {d.radius / planar - 1:+.1%}), centroid y {mm(d.height):.2f} mm, "
            f"rise {d.rise_speed:.3f} m/s ({mm(d.rise):+.2f} mm to {mm(d.until):.1f} ms, "
            f"R_eq {mm(d.final_radius):.3f} mm there, {d.end}); remnant: {rem}"
        )
    wall_model = p.thermal_wall + (" wall, interface mirror" if p.interface_thermal_mirror else " wall")
    results.append((path, ra, tr, h, fritz, planar, angle, wall_model))

# ensembles: runs of the same wall temperature, angle and l0 (e.g. steps that differ in the last digits: the growth of
# the first 10-20 ms amplifies round-off, so one run's departure is a draw; docs/boiling.md, session 9)
groups = {}
for _path, ra, tr, h, fritz, planar, angle, thermal_wall in results:
    key = (ra.get("wall", float("nan")), angle, ra.get("spacing"), thermal_wall)
    groups.setdefault(key, []).append((tr, fritz, planar, h))
groups = {k: v for k, v in groups.items() if len(v) >= 2}
for (wall_c, angle, spacing, thermal_wall), runs in groups.items():
    first = [d for d in (first_departure(tr) for tr, *_ in runs) if d is not None]
    line = (
        f"== ensemble T_w = {wall_c:g} C, {angle:g} deg, l0 = {spacing}, {thermal_wall}: {len(first)} of "
        f"{len(runs)} runs depart"
    )
    if first:
        fritz, planar = runs[0][1], runs[0][2]
        td = np.array([mm(d.time) for d in first])
        rd = np.array([mm(d.radius) for d in first])
        sd = (lambda a, f: f" +- {a.std(ddof=1):{f}}") if len(first) > 1 else (lambda a, f: "")
        line += (
            f" (first departures: t {td.mean():.1f}{sd(td, '.1f')} ms, {td.min():.1f}-{td.max():.1f}; R_eq "
            f"{rd.mean():.3f}{sd(rd, '.3f')} mm, {rd.min():.3f}-{rd.max():.3f}: Fritz "
            f"{rd.mean() / mm(fritz) - 1:+.1%}, the 2D balance "
            f"{rd.mean() / mm(planar) - 1:+.1%})"
        )
    print(line)

if args.png:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(results), 1, figsize=(9, 1.2 + 2.2 * len(results)), sharex=True, squeeze=False)
    colours = plt.get_cmap("tab10")
    for ax, (path, ra, tr, h, fritz, planar, angle, _wall) in zip(axes[:, 0], results, strict=True):
        if "radius" in h:
            ax.plot(mm(h["times"]), mm(h["radius"]), color="0.75", lw=2.5, zorder=0, label="largest void, per step")
        for n, tk in enumerate(sorted(tr.tracks.values(), key=lambda tk: tk.times[0])):
            c = colours(n % 10)
            if len(tk.frames) >= args.plot_min_frames:
                ax.plot(mm(np.array(tk.times)), mm(np.array(tk.radius)), "o-", ms=2.5, lw=1.2, color=c)
            else:
                ax.plot(mm(np.array(tk.times)), mm(np.array(tk.radius)), ".", ms=3, color=c)
        for d in tr.departures:
            ax.plot(mm(d.time), mm(d.radius), "*", ms=13, color="k", mfc="gold", zorder=5)
            if d.remnant is not None:
                ax.plot(mm(d.time), mm(d.remnant.radius), "o", ms=8, mfc="none", mec="k", zorder=5)
        ax.axhline(mm(fritz), color="k", ls="--", lw=0.8, label=f"Fritz R_d ({angle:g} deg)")
        ax.axhline(mm(planar), color="k", ls=":", lw=0.8, label="2D contact-line balance")
        top = max([fritz, planar] + [max(tk.radius) for tk in tr.tracks.values()])
        ax.set_ylim(0.0, mm(1.1 * top))
        name = path.rsplit("/", 1)[-1]
        wall_c = ra.get("wall", float("nan"))
        ax.set_title(f"{name}: T_w = {wall_c:g} C, {angle:g} deg, {len(tr.departures)} departure(s)", fontsize=9)
        ax.set_ylabel("R_eq [mm]")
        ax.legend(fontsize=7, loc="upper left")
    axes[-1, 0].set_xlabel("t [ms]  (one colour per track; star: departure; open circle: remnant on the wall)")
    fig.tight_layout()
    fig.savefig(args.png, dpi=110)
    print(f"wrote {args.png}")

if args.ensemble_png and groups:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(groups), figsize=(5.4 * len(groups), 3.8), sharey=True, squeeze=False)
    for ax, ((wall_c, angle, spacing, thermal_wall), runs) in zip(axes[0], groups.items(), strict=True):
        fritz, planar = runs[0][1], runs[0][2]
        for tr, _, _, h in runs:
            d = first_departure(tr)
            departs = d is not None
            ax.plot(mm(h["times"]), mm(h["radius"]), lw=1.0, color="tab:blue" if departs else "0.6", zorder=2 * departs)
            if departs:
                ax.plot(mm(d.time), mm(d.radius), "*", ms=11, color="k", mfc="gold", zorder=5)
        ax.axhline(mm(fritz), color="k", ls="--", lw=0.8, label=f"Fritz R_d ({angle:g} deg)")
        ax.axhline(mm(planar), color="k", ls=":", lw=0.8, label="2D contact-line balance")
        n = sum(first_departure(tr) is not None for tr, *_ in runs)
        ax.set_title(
            f"T_w = {wall_c:g} C, l0 = {mm(spacing):g} mm, {thermal_wall}: {n} of {len(runs)} depart", fontsize=9
        )
        ax.set_xlabel("t [ms]  (blue: runs that depart, star: departure)")
        ax.legend(fontsize=7, loc="lower right")
    axes[0, 0].set_ylabel("R_eq of the largest void, per step [mm]")
    fig.tight_layout()
    fig.savefig(args.ensemble_png, dpi=110)
    print(f"wrote {args.ensemble_png}")
