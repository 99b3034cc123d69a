"""Contact angle (issue 9, item 3): a 2D sessile drop on a flat wall in zero gravity, started as a half-disc
(90 degrees), relaxes to the set angle (MPSParams.contact_angle).

The angle is measured three ways from the particles (the interface half a spacing beyond the outermost centres,
the wall surface at y = 0):
  * cap:   tan(theta / 2) = h / b, h the drop height and b the half base (a circular cap);
  * area:  A / b^2 = (theta - sin theta cos theta) / sin^2 theta, A = N l0^2 (the cap's area for base b);
  * fit:   a circle fitted to the outermost surface particles above 2 l0 (moved out by l0/2): cos theta = -y_c / R_c.
Writes docs/boiling/contact_angle.png (the final drop and the angle against time).

    python tools/contact_angle.py                        # 45 deg, R0 = 1 mm, R0/l0 = 12, nu = 1e-5 m^2/s
    python tools/contact_angle.py --angle 60 --plot None
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import warp as wp
from scipy.optimize import brentq

from warp_mps import MPSParams, MPSSolver, SimulationDiverged
from warp_mps.cli import parse_param_options
from warp_mps.surface_tension import sessile_drop


def cap_angle(h: float, b: float) -> float:
    """theta [deg] of a circular cap of height h and half base b."""
    return math.degrees(2.0 * math.atan2(h, b))


def area_angle(area: float, b: float) -> float:
    """theta [deg] of the circular cap of half base b holding `area` (2D)."""
    target = area / (b * b)
    f = lambda t: (t - math.sin(t) * math.cos(t)) / math.sin(t) ** 2 - target  # noqa: E731
    return math.degrees(brentq(f, 1e-3, math.pi - 1e-3))


def fit_angle(points: np.ndarray) -> float:
    """theta [deg] where the least-squares circle (Kasa fit) through `points` (M, 2) meets y = 0."""
    x, y = points[:, 0], points[:, 1]
    a = np.stack([x, y, np.ones_like(x)], axis=1)
    sol, *_ = np.linalg.lstsq(a, x * x + y * y, rcond=None)
    xc, yc = sol[0] / 2, sol[1] / 2
    rc = math.sqrt(sol[2] + xc * xc + yc * yc)
    return math.degrees(math.acos(max(-1.0, min(1.0, -yc / rc))))


def measure(solver) -> dict:
    l0 = solver.params.particle_spacing
    snap = solver.snapshot()
    fluid = snap["kinds"] == 0
    x_all = snap["positions"][:, :2].astype(np.float64)
    from scipy.spatial import cKDTree

    counts = np.array([len(c) for c in cKDTree(x_all[fluid]).query_ball_point(x_all[fluid], 2.1 * l0)]) - 1
    attached = np.zeros(len(fluid), bool)
    attached[np.flatnonzero(fluid)] = counts >= 3  # a particle with < 3 fluid neighbours has left the drop
    strays = int(fluid.sum() - attached.sum())
    fluid = attached
    x = x_all[fluid]
    bottom = x[x[:, 1] < l0]
    umax = float(np.linalg.norm(snap["velocities"][fluid], axis=1).max(initial=0.0))
    if len(bottom) == 0:  # every particle has left the drop, or the drop the wall: no angle to measure
        nan = float("nan")
        return {
            "time": solver.time,
            "h": nan,
            "b": nan,
            "cap": nan,
            "area": nan,
            "fit": nan,
            "umax": umax,
            "strays": strays,
            "x": x,
        }
    h = float(x[:, 1].max()) + 0.5 * l0
    b = 0.5 * float(bottom[:, 0].max() - bottom[:, 0].min()) + 0.5 * l0
    area = len(x) * l0 * l0  # the attached particles' area
    outermost, normals = solver.surface_tension.interface()  # one detection for both (the potential's runs one)
    outer = outermost.numpy()[fluid].astype(bool)
    normals = normals.numpy()[fluid, :2]
    band = outer & (x[:, 1] > 2.0 * l0)
    pts = x[band] + 0.5 * l0 * normals[band]
    return {
        "time": solver.time,
        "h": h,
        "b": b,
        "cap": cap_angle(h, b),
        "area": area_angle(area, b),
        "fit": fit_angle(pts) if len(pts) >= 5 else float("nan"),
        "umax": umax,
        "strays": strays,
        "x": x,
    }


def run(args) -> dict:
    p = MPSParams(
        particle_spacing=args.radius / args.resolution,
        density=args.density,
        kinematic_viscosity=args.viscosity,
        surface_tension=args.sigma,
        contact_angle=args.angle,
        clamp_negative_pressure=False,  # a concave surface holds a negative gauge pressure sigma kappa
        contact_line_band=args.band,
        outermost_surface_rows=args.outermost_rows,
        interface_shifting=args.interface_shifting,
        surface_tension_model=args.model,
        **parse_param_options(args.set),
    )
    scene = sessile_drop(p, args.radius, initial_angle=args.initial_angle)
    solver = MPSSolver(scene, p, device=args.device)
    rows, failure = [], None
    t0 = time.perf_counter()
    for k in range(1, int(round(args.end_time / args.frame_dt)) + 1):
        try:
            solver.advance_to(k * args.frame_dt)
        except SimulationDiverged as e:
            failure = str(e)
            break
        m = measure(solver)
        rows.append(m)
        print(
            f"t = {m['time'] * 1e3:6.2f} ms  h = {m['h'] / p.particle_spacing:5.2f} l0  "
            f"b = {m['b'] / p.particle_spacing:5.2f} l0"
            f"  theta: cap {m['cap']:6.2f}  area {m['area']:6.2f}  fit {m['fit']:6.2f} deg  max|u| {m['umax']:.3g} m/s"
            f"  strays {m['strays']}"
        )
    wall = time.perf_counter() - t0
    out = {"rows": rows, "failure": failure, "wall": wall, "params": p, "particles": scene.fluid_count}
    if failure:
        print(f"diverged: {failure}")
    late = [m for m in rows if m["time"] >= args.settle]
    if late and not failure:
        for key in ("cap", "area", "fit"):
            out[key] = float(np.nanmean([m[key] for m in late]))
        print(
            f"set {args.angle:g} deg, R0/l0 = {args.resolution:g}, {scene.fluid_count} particles: mean over t >= "
            f"{args.settle * 1e3:g} ms theta cap {out['cap']:.2f}, area {out['area']:.2f}, fit {out['fit']:.2f} deg "
            f"(cap error {out['cap'] - args.angle:+.2f} deg); {wall:.1f} s wall"
        )
    return out


def plot(out, args) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = out["rows"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    x = rows[-1]["x"] * 1e3
    ax[0].plot(x[:, 0], x[:, 1], ".", ms=4)
    b = rows[-1]["b"] * 1e3
    th = math.radians(args.angle)
    area = len(x) * (out["params"].particle_spacing * 1e3) ** 2
    rc = math.sqrt(area / (th - math.sin(th) * math.cos(th)))  # the cap of the set angle holding the drop's area
    phi = np.linspace(-th, th, 200)
    ax[0].plot(rc * np.sin(phi), rc * (np.cos(phi) - math.cos(th)), "k-", lw=1, label=f"cap at {args.angle:g} deg")
    ax[0].axhline(0.0, color="0.4", lw=2)
    ax[0].set_aspect("equal")
    ax[0].set_xlabel("x [mm]")
    ax[0].set_ylabel("y [mm]")
    ax[0].set_title(f"t = {rows[-1]['time'] * 1e3:.1f} ms (half base {b:.2f} mm)")
    ax[0].legend(loc="upper right", fontsize=8)
    t = [m["time"] * 1e3 for m in rows]
    for key, style in (("cap", "o-"), ("area", "s-"), ("fit", "^-")):
        ax[1].plot(t, [m[key] for m in rows], style, ms=3, label=key)
    ax[1].axhspan(args.angle - 5, args.angle + 5, color="0.9", zorder=0)
    ax[1].axhline(args.angle, color="k", lw=0.8)
    ax[1].set_xlabel("t [ms]")
    ax[1].set_ylabel("contact angle [deg]")
    ax[1].legend()
    fig.suptitle("2D sessile drop, zero gravity, from 90 degrees (tools/contact_angle.py)")
    fig.tight_layout()
    fig.savefig(args.plot, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--angle", type=float, default=45.0, help="set contact angle [deg]")
    parser.add_argument("--initial-angle", type=float, default=90.0, help="angle of the starting cap [deg]")
    parser.add_argument("--radius", type=float, default=1.0e-3, help="R0 of the initial half-disc [m]")
    parser.add_argument("--resolution", type=float, default=12.0, help="R0 / l0")
    parser.add_argument("--sigma", type=float, default=0.0589, help="[N/m]")
    parser.add_argument("--density", type=float, default=958.0, help="[kg/m^3]")
    parser.add_argument("--viscosity", type=float, default=1.0e-5, help="nu [m^2/s]")
    parser.add_argument("--band", type=float, default=2.0, help="contact_line_band [l0]")
    parser.add_argument("--end-time", type=float, default=0.04, help="[s]")
    parser.add_argument("--frame-dt", type=float, default=1.0e-3, help="[s]")
    parser.add_argument("--settle", type=float, default=0.02, help="start of the averaging window [s]")
    parser.add_argument("--outermost-rows", action="store_true", help="MPSParams.outermost_surface_rows")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="any other MPSParams field")
    parser.add_argument(
        "--interface-shifting", type=float, default=0.0, help="MPSParams.interface_shifting A (issue 9, session 4)"
    )
    parser.add_argument("--model", default="curvature", help="MPSParams.surface_tension_model (curvature, potential)")
    parser.add_argument("--plot", default="docs/boiling/contact_angle.png", help="PNG path, or None")
    args = parser.parse_known_args()[0]
    wp.config.log_level = wp.LOG_WARNING
    out = run(args)
    if args.plot != "None" and out["rows"]:
        plot(out, args)


if __name__ == "__main__":
    main()
