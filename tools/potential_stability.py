"""Linear stability of the square lattice under Kondo et al.'s pair potential alone (issue 9, the potential
surface tension): the smallest eigenvalue of the dynamical matrix D(k) over the Brillouin zone
(warp_mps.potential_tension.lattice_stiffness), split into the longitudinal (compression, which eq. 10's pressure
acts against) and transverse (shear, which it does not) branches, with the growth rate gamma = sqrt(-lambda C l0 / m)
of the fastest mode and the viscosity nu* = gamma / k^2 that damps it (viscous rate nu k^2).

    PYTHONPATH=$PWD python tools/potential_stability.py [--spacing 1.25e-4] [--sigma 0.0589] [--density 958]
    PYTHONPATH=$PWD python tools/potential_stability.py --box     # and the closed-box runs (~1 min)

--box also runs the bulk alone in the solver: a 16 x 16 l0 block of water (nu 2.94e-7 m^2/s, zero gravity) filling
a closed box of wall and dummy layers on the same lattice, contact angle ~0 (C_lw = C: the wall continues the
liquid, so no particle feels a net pull at rest), at each r_e; it prints max|u| every ms (at rest exactly: any
speed is the growth of round-off).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from warp_mps.potential_tension import (
    balanced_zero,
    cohesive_pressure_per_coefficient,
    lattice_stiffness,
    surface_energy_per_coefficient,
)


def scan(radius: float, zero: float, points: int = 41):
    """(lambda, |k| l0, branch) of the most negative longitudinal and transverse eigenvalues over the zone."""
    ks = np.linspace(-math.pi, math.pi, points)
    best = {"longitudinal": (math.inf, 0.0), "transverse": (math.inf, 0.0)}
    for kx in ks:
        for ky in ks:
            k = np.array([kx, ky])
            kn = float(np.hypot(kx, ky))
            if kn == 0.0:
                continue
            w, vec = np.linalg.eigh(lattice_stiffness(k, radius, zero))
            for m in range(2):
                branch = "longitudinal" if abs(vec[:, m] @ k) / kn > 0.5**0.5 else "transverse"
                if w[m] < best[branch][0]:
                    best[branch] = (float(w[m]), kn)
    return best


def box_run(radius: float, zero: float, spacing: float, sigma: float, density: float, end_time: float = 0.01) -> list:
    """max|u| [m/s] every ms of the closed box (module docstring) at r_e = radius l0; stops at divergence."""
    import warp as wp

    from warp_mps import MPSParams, MPSSolver, SimulationDiverged
    from warp_mps.scenes import Scene

    wp.config.log_level = wp.LOG_WARNING
    n, layers = 16, 4
    pts, kinds = [], []
    for i in range(-layers, n + layers):
        for j in range(-layers, n + layers):
            depth = max(-i - 1 if i < 0 else i - n, -j - 1 if j < 0 else j - n)  # layer index outside the block
            pts.append(((i + 0.5) * spacing, (j + 0.5) * spacing))
            kinds.append(0 if (0 <= i < n and 0 <= j < n) else (1 if depth == 0 else 2))
    x = np.zeros((len(pts), 3), np.float32)
    x[:, :2] = pts
    lo = np.array([-10 * spacing, -10 * spacing, -spacing])
    hi = np.array([(n + 10) * spacing, (n + 10) * spacing, spacing])
    scene = Scene(
        name="box",
        dim=2,
        positions=x,
        velocities=np.zeros_like(x),
        kinds=np.array(kinds, np.int8),
        domain_lower=lo,
        domain_upper=hi,
        physics=frozenset({"viscosity"}),
        options=None,
        info={},
    )
    p = MPSParams(
        particle_spacing=spacing,
        density=density,
        kinematic_viscosity=2.94e-7,
        surface_tension=sigma,
        surface_tension_model="potential",
        potential_radius=radius,
        potential_zero=zero,
        contact_angle=1e-3,
    )
    solver = MPSSolver(scene, p, device="cpu")
    speeds = []
    for k in range(1, int(round(end_time / 1e-3)) + 1):
        try:
            solver.advance_to(k * 1e-3)
        except SimulationDiverged:
            speeds.append(math.inf)
            break
        v = solver.velocities.numpy()[np.asarray(kinds) == 0]
        speeds.append(float(np.linalg.norm(v, axis=1).max()))
    return speeds


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--spacing", type=float, default=1.25e-4, help="l0 [m]")
    parser.add_argument("--sigma", type=float, default=0.0589, help="[N/m]")
    parser.add_argument("--density", type=float, default=958.0, help="[kg/m^3]")
    parser.add_argument("--radii", default="2.1,3.1,4.0", help="r_e / l0 values")
    parser.add_argument("--zeros", default="1.0,2.2,balanced", help="r_0 / l0 values ('balanced': zero virial)")
    parser.add_argument("--box", action="store_true", help="also the closed-box runs in the solver")
    args = parser.parse_args()
    l0 = args.spacing
    print(f"l0 = {l0:g} m, sigma = {args.sigma:g} N/m, rho = {args.density:g} kg/m^3 (water's nu: 2.94e-7 m^2/s)")
    print(" r_e/l0  r_0/l0  T/(sigma/l0)  branch  lambda_min [C l0]  |k| l0  gamma [1/s]  nu* = gamma/k^2 [m^2/s]")
    for re in (float(x) for x in args.radii.split(",")):
        for z in args.zeros.split(","):
            zero = balanced_zero(2, re) if z == "balanced" else float(z)
            if zero >= re:
                continue
            energy = surface_energy_per_coefficient(2, re, 1.0, zero=zero)
            if energy <= 0.0:
                print(f"  {re:4.1f}   {zero:5.3f}  no surface energy (sigma / C = {energy:.3g} <= 0)")
                continue
            tension = cohesive_pressure_per_coefficient(2, re, 1.0, zero=zero) / energy  # T / (sigma / l0)
            c = args.sigma / energy / l0**2  # C [N/m^3]
            for branch, (lam, kn) in scan(re, zero).items():
                head = f"  {re:4.1f}   {zero:5.3f}  {tension:+6.3f}  {branch:12s}  {lam:+9.3f}"
                if lam >= 0.0:
                    print(f"{head}          stable")
                    continue
                gamma = math.sqrt(-lam * c * l0 / (args.density * l0 * l0))
                nu = gamma / (kn / l0) ** 2
                print(f"{head}   {kn:6.2f}   {gamma:9.0f}   {nu:.3g}")
    if args.box:
        print("closed box, water's viscosity: max|u| [m/s] at 1, 2, ... ms (inf: diverged)")
        for re in (float(x) for x in args.radii.split(",")):
            for z in args.zeros.split(","):
                zero = balanced_zero(2, re) if z == "balanced" else float(z)
                if zero >= re or surface_energy_per_coefficient(2, re, 1.0, zero=zero) <= 0.0:
                    continue
                speeds = box_run(re, zero, l0, args.sigma, args.density)
                print(f"  r_e = {re:.1f} l0, r_0 = {zero:.3f} l0: " + " ".join(f"{u:.2g}" for u in speeds))


if __name__ == "__main__":
    main()
