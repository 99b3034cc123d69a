"""The flat-surface pressure of the inter-particle potential, measured (issue 9, item 2): the reference a drop's
Laplace jump is read from.

Under the potential (surface_tension_model = "potential") a flat free surface's interior pressure is not 0 but the
bulk's cohesive tension T (the pull of the pairs across a lattice plane, carried by eq. 10's pressure); the lattice
sum gives T (warp_mps.potential_tension.cohesive_tension), this measures it. A layer of water, `--width` x
`--height` l0 on the square lattice, free at top and bottom, between two vertical walls of the same lattice (one
wall layer, three dummy layers, reaching 8 l0 beyond both surfaces) at a 90 deg contact angle (C_lw = C / 2: the
surfaces meet the walls flat), zero gravity, water's own viscosity, fixed steps. Every frame it prints the mean
eq. 10 pressure of the non-surface particles in the central window (half the width, the middle third of the
height: > 6 l0 from the surfaces and 10 l0 from the walls at the defaults), their virial tension from their own
configuration (warp_mps.potential_tension.virial_tension) and max|u|; at the end the means over t >= --settle
against the lattice's T.

    PYTHONPATH=$PWD python tools/flat_layer.py --set potential_calibration=stress      # ~1 min on a CPU
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import warp as wp

from warp_mps import MPSParams, MPSSolver
from warp_mps.cli import parse_param_options
from warp_mps.potential_tension import cohesive_tension, virial_tension
from warp_mps.scenes import Scene


def layer_scene(width: int, height: int, spacing: float, layers: int = 4, overhang: int = 8) -> Scene:
    """Fluid cells (i + 1/2, j + 1/2) l0 for 0 <= i < width, 0 <= j < height; wall (i = -1, width) and dummy
    columns beside them, from j = -overhang to height + overhang - 1."""
    pts, kinds = [], []
    for i in range(-layers, width + layers):
        side = i < 0 or i >= width
        rows = range(-overhang, height + overhang) if side else range(height)
        for j in rows:
            pts.append(((i + 0.5) * spacing, (j + 0.5) * spacing))
            if not side:
                kinds.append(0)
            else:
                kinds.append(1 if i in (-1, width) else 2)
    x = np.zeros((len(pts), 3), np.float32)
    x[:, :2] = pts
    lo = np.array([-(layers + 2) * spacing, -(overhang + 12) * spacing, -spacing])
    hi = np.array([(width + layers + 2) * spacing, (height + overhang + 12) * spacing, spacing])
    return Scene(
        name="flat_layer",
        dim=2,
        positions=x,
        velocities=np.zeros_like(x),
        kinds=np.array(kinds, np.int8),
        domain_lower=lo,
        domain_upper=hi,
        physics=frozenset({"viscosity"}),  # zero gravity
        options=None,
        info={},
    )


def run(args) -> dict:
    l0 = args.spacing
    p = MPSParams(
        particle_spacing=l0,
        density=args.density,
        kinematic_viscosity=args.viscosity,
        surface_tension=args.sigma,
        surface_tension_model="potential",
        contact_angle=90.0,
        fixed_time_step=args.dt,
        **parse_param_options(args.set),
    )
    scene = layer_scene(args.width, args.height, l0)
    solver = MPSSolver(scene, p, device=args.device)
    tension = cohesive_tension(p)
    w, h = args.width * l0, args.height * l0
    rows = []
    t0 = time.perf_counter()
    for k in range(1, int(round(args.end_time / args.frame_dt)) + 1):
        solver.advance_to(k * args.frame_dt)
        snap = solver.snapshot()
        x = snap["positions"][:, :2].astype(np.float64)
        fluid = snap["kinds"] == 0
        ymid = x[fluid, 1].mean()
        window = (
            fluid
            & ~snap["free_surface"].astype(bool)
            & (np.abs(x[:, 0] - 0.5 * w) < 0.25 * w)
            & (np.abs(x[:, 1] - ymid) < h / 6.0)
        )
        pressure = float(snap["pressure"][window].mean())
        virial = float(virial_tension(snap["positions"], snap["kinds"], p, window).mean())
        umax = float(np.linalg.norm(snap["velocities"][fluid], axis=1).max())
        rows.append((solver.time, pressure, virial, umax, int(window.sum())))
        print(
            f"t = {solver.time * 1e3:6.2f} ms  P_window = {pressure:8.2f} Pa  T_vir = {virial:8.2f} Pa  "
            f"max|u| = {umax:.3g} m/s  ({rows[-1][4]} particles)"
        )
    a = np.array(rows)
    late = a[:, 0] >= args.settle
    out = {
        "tension": tension,
        "pressure": float(a[late, 1].mean()),
        "pressure_std": float(a[late, 1].std()),
        "virial": float(a[late, 2].mean()),
        "umax": float(a[late, 3].max()),
        "wall": time.perf_counter() - t0,
    }
    frames = int(late.sum())
    print(
        f"{args.width} x {args.height} l0 layer, l0 = {l0:g} m, {p.potential_calibration} calibration, over t >= "
        f"{args.settle * 1e3:g} ms ({frames} frames): P_flat = {out['pressure']:.2f} Pa (frame std "
        f"{out['pressure_std']:.2f}, std/sqrt(frames) {out['pressure_std'] / np.sqrt(frames):.2f}), the lattice's T = "
        f"{tension:.2f} Pa: P_flat / T = {out['pressure'] / tension:.4f}; window virial T_vir = "
        f"{out['virial']:.2f} Pa; max|u| = {out['umax']:.3g} m/s; {out['wall']:.1f} s wall"
    )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--spacing", type=float, default=62.5e-6, help="l0 [m] (the Laplace drops' 1 mm / 16)")
    parser.add_argument("--width", type=int, default=40, help="[l0]")
    parser.add_argument("--height", type=int, default=20, help="[l0]")
    parser.add_argument("--sigma", type=float, default=0.0589, help="[N/m] (water, 100 C)")
    parser.add_argument("--density", type=float, default=958.0, help="[kg/m^3] (water, 100 C)")
    parser.add_argument("--viscosity", type=float, default=2.94e-7, help="nu [m^2/s] (water at 100 C)")
    parser.add_argument("--dt", type=float, default=1.0e-5, help="fixed time step [s]")
    parser.add_argument("--end-time", type=float, default=0.03, help="[s]")
    parser.add_argument("--frame-dt", type=float, default=1.0e-3, help="[s]")
    parser.add_argument("--settle", type=float, default=5.0e-3, help="start of the averaging window [s]")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="any other MPSParams field")
    args = parser.parse_args()
    wp.config.log_level = wp.LOG_WARNING
    run(args)


if __name__ == "__main__":
    main()
