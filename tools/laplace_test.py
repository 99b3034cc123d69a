"""Laplace test (issue 9, item 2): a 2D static drop in zero gravity holds P_in = sigma / R.

Prints, every frame, the mean pressure of the interior (non-surface particles within R/2 of the centre) over
sigma / R, the radius scatter std(r)/mean(r) of the outermost particles and the largest (spurious) speed; at the
end the means over t >= --settle and the capillary number mu max|u| / sigma. Writes docs/boiling/laplace_drop.png.

    python tools/laplace_test.py                      # R = 1 mm, R/l0 = 16, nu = 1e-5 m^2/s, 20 ms (~5 s on a CPU)
    python tools/laplace_test.py --viscosity 2.94e-7  # water's own viscosity: breaks up (docs/boiling.md)
    python tools/laplace_test.py --model potential --viscosity 2.94e-7 --dt 1e-5   # the pair potential

With --model potential the pressure also carries the potential's cohesive tension T (the pull of the pairs across a
plane of the lattice, which a flat surface's eq. 10 pressure carries): the capillary jump is P_in - T, printed.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import warp as wp

from warp_mps import MPSParams, MPSSolver, SimulationDiverged
from warp_mps.cli import parse_param_options
from warp_mps.surface_tension import static_drop


def run(args) -> dict:
    sigma, rho, radius = args.sigma, args.density, args.radius
    p = MPSParams(
        particle_spacing=radius / args.resolution,
        density=rho,
        kinematic_viscosity=args.viscosity,
        surface_tension=sigma,
        pressure_source=args.pressure_source,
        fixed_time_step=args.dt,
        particle_shifting=args.shifting,
        outermost_surface_rows=args.outermost_rows,
        interface_shifting=args.interface_shifting,
        surface_tension_model=args.model,
        **parse_param_options(args.set),
    )
    scene = static_drop(p, radius)
    solver = MPSSolver(scene, p, device=args.device)
    laplace = sigma / radius
    rows = []
    t0 = time.perf_counter()
    frames = int(round(args.end_time / args.frame_dt))
    failure = None
    for k in range(1, frames + 1):
        try:
            solver.advance_to(k * args.frame_dt)
        except SimulationDiverged as e:
            failure = str(e)
            break
        snap = solver.snapshot()
        x = snap["positions"][:, :2].astype(np.float64)
        centre = x.mean(axis=0)
        r = np.linalg.norm(x - centre, axis=1)
        surface = snap["free_surface"].astype(bool)
        inner = ~surface & (r < 0.5 * radius)
        outer = solver.surface_tension.outermost.numpy().astype(bool)  # the interface particles (cone test)
        if not outer.any():  # every particle left the interface test (a burst drop): no radius to measure
            outer = surface
        virial = np.nan  # the pair tension the interior carries, from its own configuration (potential model)
        if p.surface_tension_model == "potential" or p.potential_share > 0.0:  # (the hybrid too)
            from warp_mps.potential_tension import virial_tension

            virial = float(virial_tension(snap["positions"], snap["kinds"], p, inner).mean()) / laplace
        speed = np.linalg.norm(snap["velocities"], axis=1)
        drift = snap["velocities"][:, :2].mean(axis=0)  # the drop's centroid velocity (zero: momentum is zero)
        rows.append(
            (
                solver.time,
                float(snap["pressure"][inner].mean()) / laplace,
                float(r[outer].std() / r[outer].mean()),
                float(speed.max()),
                float(np.linalg.norm(drift)),
                float(np.linalg.norm(snap["velocities"][:, :2] - drift, axis=1).max()),
                virial,
            )
        )
        t, pr, scatter, umax, udrift, urel, vir = rows[-1]
        extra = "" if np.isnan(vir) else f"  (P_in - T_vir) / (sigma/R) = {pr - vir:.4f}"
        print(
            f"t = {t * 1e3:6.2f} ms  P_in / (sigma/R) = {pr:.4f}{extra}  radius scatter {scatter:.4f}  "
            f"max|u| = {umax:.4g} m/s  (centroid {udrift:.3g}, max|u - u_c| {urel:.3g})"
        )
    wall = time.perf_counter() - t0
    a = np.array(rows)
    late = a[:, 0] >= args.settle
    out = {"rows": a, "wall": wall, "failure": failure, "particles": scene.fluid_count, "params": p}
    if failure:
        print(f"diverged: {failure}")
    if late.any() and not failure:
        mu = rho * args.viscosity
        out.update(
            pressure=float(a[late, 1].mean()),
            pressure_std=float(a[late, 1].std()),
            scatter=float(a[late, 2].mean()),
            umax=float(a[late, 3].max()),
            drift=float(a[late, 4].max()),
            relative=float(a[late, 5].max()),
        )
        out["capillary"] = mu * out["umax"] / sigma
        out["pressure_pa"] = out["pressure"] * laplace
        oh = mu / math.sqrt(rho * sigma * radius)
        print(
            f"R/l0 = {args.resolution:g}, {scene.fluid_count} particles, Oh = {oh:.3g}: over t >= "
            f"{args.settle * 1e3:g} ms P_in / (sigma/R) = {out['pressure']:.4f} (std {out['pressure_std']:.4f}, "
            f"error {100 * (out['pressure'] - 1):+.2f} %), radius scatter {out['scatter']:.4f}, "
            f"max|u| = {out['umax']:.4g} m/s, Ca = mu max|u| / sigma = {out['capillary']:.3g}; {wall:.1f} s wall"
        )
        print(f"  of which the centroid's: max {out['drift']:.3g} m/s; max|u - u_centroid| = {out['relative']:.3g} m/s")
        if p.surface_tension_model == "potential" or p.potential_share > 0.0:  # (the hybrid too)
            # the pressure also carries the potential's cohesive tension T (docs/boiling.md, "Inter-particle
            # potential"): the jump sigma / R is P_in - P_flat, measured from two drops of the same l0
            # and, frame by frame, the virial tension T_vir of the interior's own configuration
            from warp_mps.potential_tension import cohesive_tension

            tension = cohesive_tension(p)
            out["tension"] = tension
            out["jump"] = (out["pressure_pa"] - tension) / laplace
            excess = a[late, 1] - a[late, 6]
            out["virial"] = float(a[late, 6].mean()) * laplace
            out["jump_virial"] = float(excess.mean())
            out["jump_virial_std"] = float(excess.std())
            print(
                f"potential ({p.potential_calibration} calibration): P_in = {out['pressure_pa']:.2f} Pa (std "
                f"{out['pressure_std'] * laplace:.2f}), sigma/R = {laplace:.2f} Pa, the lattice's cohesive tension "
                f"T = {tension:.2f} Pa: (P_in - T) / (sigma/R) = {out['jump']:.4f}"
            )
            print(
                f"  interior virial tension T_vir = {out['virial']:.2f} Pa (lattice T {tension:.2f}): "
                f"(P_in - T_vir) / (sigma/R) = {out['jump_virial']:.4f} (frame std {out['jump_virial_std']:.4f})"
            )
    return out


def plot(out, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a = out["rows"]
    fig, ax = plt.subplots(2, 1, figsize=(6.4, 5.2), sharex=True)
    jump, label = a[:, 1], "P_in / (sigma / R)"
    if out.get("tension") is not None:  # the potential model: the jump over the flat surface's cohesive tension T
        laplace = out["pressure_pa"] / out["pressure"]
        jump, label = a[:, 1] - out["tension"] / laplace, "(P_in - T) / (sigma / R)"
    ax[0].plot(a[:, 0] * 1e3, jump, "o-", ms=3)
    ax[0].axhline(1.0, color="k", lw=0.8)
    ax[0].axhspan(0.95, 1.05, color="0.9", zorder=0)
    ax[0].set_ylabel(label)
    ax[1].semilogy(a[:, 0] * 1e3, a[:, 3], "o-", ms=3, label="max |u| [m/s]")
    ax[1].semilogy(a[:, 0] * 1e3, a[:, 2], "s-", ms=3, label="radius scatter std(r)/mean(r), outermost")
    ax[1].set_xlabel("t [ms]")
    ax[1].legend()
    fig.suptitle("2D static drop, zero gravity (tools/laplace_test.py)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--radius", type=float, default=1.0e-3, help="R [m]")
    parser.add_argument("--resolution", type=float, default=16.0, help="R / l0")
    parser.add_argument("--sigma", type=float, default=0.0589, help="[N/m] (water, 100 C)")
    parser.add_argument("--density", type=float, default=958.0, help="[kg/m^3] (water, 100 C)")
    parser.add_argument("--viscosity", type=float, default=1.0e-5, help="nu [m^2/s] (water at 100 C: 2.94e-7)")
    parser.add_argument("--pressure-source", default="density")
    parser.add_argument("--shifting", type=float, default=0.0, help="particle_shifting A (issue 8; 0 = off)")
    parser.add_argument("--dt", type=float, default=0.0, help="fixed time step [s] (0: Courant and capillary limits)")
    parser.add_argument("--end-time", type=float, default=0.02, help="[s]")
    parser.add_argument("--frame-dt", type=float, default=0.5e-3, help="[s]")
    parser.add_argument("--settle", type=float, default=5.0e-3, help="start of the averaging window [s]")
    parser.add_argument("--outermost-rows", action="store_true", help="MPSParams.outermost_surface_rows")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="any other MPSParams field")
    parser.add_argument(
        "--interface-shifting", type=float, default=0.0, help="MPSParams.interface_shifting A (issue 9, session 4)"
    )
    parser.add_argument("--model", default="curvature", help="MPSParams.surface_tension_model (curvature, potential)")
    parser.add_argument("--plot", default="docs/boiling/laplace_drop.png", help="PNG path, or None")
    args = parser.parse_known_args()[0]
    wp.config.log_level = wp.LOG_WARNING
    out = run(args)
    if args.plot != "None" and len(out["rows"]):
        plot(out, args.plot)


if __name__ == "__main__":
    main()
