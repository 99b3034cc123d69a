"""Why the surface-tension drop breaks up at water's own viscosity (issue 9, session 4; docs/boiling.md,
"Water's own viscosity").

Prints, and plots to docs/boiling/water_viscosity.png:
1. the transfer function of the curvature estimate (kernels.surface_tension, the value sigma kappa the solver imposes):
   a lattice disc of R = 16 l0 deformed by the divergence-free displacement a (r/R)^(m-1) (cos m theta e_r -
   sin m theta e_theta) (so eq. 11's flags stay those of the disc), whose boundary r = R + a cos m theta has
   kappa = 1/R + (m^2 - 1) a cos(m theta) / R^2: the measured cos(m theta) part of kappa over the exact one;
2. the noise: kappa R - 1 on the lattice disc with every particle moved by a random delta (per component), at the
   edge rows and at the interior particles eq. 11 flags once disordered;
3. with --lifetimes, the Laplace test at water viscosity (R/l0 = 16, 80 ms) for the defaults, each of the three
   WATER_VISCOSITY_SETTINGS alone, all three, and the defaults at 10x water's viscosity: max|u| against time.

    python tools/water_viscosity.py               # 1 and 2, ~20 s
    python tools/water_viscosity.py --lifetimes   # and 3, ~7 min on one core
"""

from __future__ import annotations

import argparse
import math
import types

import numpy as np
import warp as wp

from warp_mps import MPSParams
from warp_mps.surface_tension import WATER_VISCOSITY_SETTINGS, interface_curvature

wp.config.log_level = wp.LOG_WARNING
L0 = 1.0e-4


def lattice_disc(radius_cells: float) -> np.ndarray:
    m = int(radius_cells) + 3
    ix = (np.arange(-m, m) + 0.5) * L0
    gx, gy = np.meshgrid(ix, ix, indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    return xy[np.hypot(xy[:, 0], xy[:, 1]) < radius_cells * L0]


def curvature(xy: np.ndarray, params: MPSParams) -> dict:
    x = np.zeros((len(xy), 3))
    x[:, :2] = xy
    return interface_curvature(x, np.zeros(len(x), np.int8), params, device="cpu")


def transfer(radius_cells: float, params: MPSParams, modes, amplitude: float = 0.25) -> list[float]:
    """Measured / exact cos(m theta) part of kappa, averaged over two phases (module docstring)."""
    xy = lattice_disc(radius_cells)
    radius, a = radius_cells * L0, amplitude * L0
    r0 = np.hypot(xy[:, 0], xy[:, 1])
    th0 = np.arctan2(xy[:, 1], xy[:, 0])
    er = xy / r0[:, None]
    et = np.stack([-er[:, 1], er[:, 0]], axis=1)
    out = []
    for m in modes:
        ratios = []
        for phase in (0.0, 0.5 * math.pi / m):
            g = a * (r0 / radius) ** (m - 1)
            moved = xy + (g * np.cos(m * (th0 - phase)))[:, None] * er - (g * np.sin(m * (th0 - phase)))[:, None] * et
            o = curvature(moved, params)
            f = o["free_surface"]
            th = np.arctan2(moved[f, 1], moved[f, 0])
            part = 2.0 * np.mean((o["smoothed"][f] - 1.0 / radius) * np.cos(m * (th - phase)))
            ratios.append(part / ((m * m - 1) * a / radius**2))
        out.append(float(np.mean(ratios)))
    return out


def noise_gain(radius_cells: float, params: MPSParams, deltas, trials: int = 4) -> list[tuple[float, float, float]]:
    """(rms of kappa R - 1 over the eq. 11 rows within 2 l0 of the edge, eq. 11 rows deeper than 4 l0, largest
    |kappa R - 1| of all rows) on the lattice disc with every particle moved by delta (per component), mean of
    `trials` draws."""
    xy = lattice_disc(radius_cells)
    rng = np.random.default_rng(1)
    out = []
    for d in deltas:
        rows = []
        for _ in range(trials):
            moved = xy + d * L0 * rng.standard_normal(xy.shape)
            o = curvature(moved, params)
            f = o["free_surface"]
            err = o["smoothed"][f] * radius_cells * L0 - 1.0
            r = np.hypot(xy[f, 0], xy[f, 1]) / L0
            edge = r >= radius_cells - 2.0
            rows.append((math.sqrt(np.mean(err[edge] ** 2)), float((r < radius_cells - 4.0).sum()), np.abs(err).max()))
        out.append(tuple(float(v) for v in np.mean(rows, axis=0)))
    return out


LIFETIME_CASES = [
    ("defaults", 2.94e-7, {}),
    ("outermost rows", 2.94e-7, {"outermost_surface_rows": True}),
    ("interface shift 0.01", 2.94e-7, {"interface_shifting": 0.01}),
    ("relaxation 0.05", 2.94e-7, {"relaxation": 0.05}),
    ("all three (WATER_VISCOSITY_SETTINGS)", 2.94e-7, dict(WATER_VISCOSITY_SETTINGS)),
    ("defaults, 10x water viscosity", 2.94e-6, {}),
]


def lifetimes():
    """The Laplace test (tools/laplace_test.py's run) for each case: (label, times [s], max|u| [m/s])."""
    import importlib.util
    import pathlib

    spec = importlib.util.spec_from_file_location("laplace_test", pathlib.Path(__file__).with_name("laplace_test.py"))
    lt = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(lt)
    rows = []
    for label, nu, changes in LIFETIME_CASES:
        args = types.SimpleNamespace(
            sigma=0.0589,
            density=958.0,
            radius=1.0e-3,
            resolution=16.0,
            viscosity=nu,
            pressure_source="density",
            dt=0.0,
            shifting=0.0,
            outermost_rows=changes.get("outermost_surface_rows", False),
            interface_shifting=changes.get("interface_shifting", 0.0),
            set=[f"{k}={v}" for k, v in changes.items() if k not in ("outermost_surface_rows", "interface_shifting")],
            device="cpu",
            end_time=0.08,
            frame_dt=1.0e-3,
            settle=5.0e-3,
        )
        out = lt.run(args)
        a = out["rows"]
        first = a[a[:, 3] > 0.05, 0]
        print(f"{label}: max|u| first above 0.05 m/s at t = {first[0] * 1e3 if len(first) else float('nan'):.0f} ms")
        rows.append((label, a[:, 0], a[:, 3]))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--lifetimes", action="store_true", help="also run the Laplace tests (~7 min)")
    parser.add_argument("--plot", default="docs/boiling/water_viscosity.png")
    args = parser.parse_args()
    p = MPSParams(particle_spacing=L0)
    modes = [2, 3, 4, 5, 6, 8, 10, 12, 14, 16, 18, 20, 24, 28, 32, 40, 50]
    response = transfer(16, p, modes)
    print("curvature transfer at R = 16 l0 (measured / exact kappa of r = R + a cos m theta, a = 0.25 l0):")
    for m, v in zip(modes, response, strict=True):
        print(f"  m = {m:2d}  wavelength {2 * math.pi * 16 / m:5.1f} l0  response {v:+.3f}")
    deltas = [0.0, 0.01, 0.02, 0.05]
    gain = noise_gain(16, p, deltas)
    print("noise gain at R = 16 l0 (every particle moved by delta per component, 4 draws):")
    for d, (rms, deep, worst) in zip(deltas, gain, strict=True):
        print(
            f"  delta = {d:.2f} l0  rms(kappa R - 1) at the edge {rms:.3f}, eq. 11 rows deeper than 4 l0: {deep:.1f}, "
            f"largest |kappa R - 1| {worst:.2f}"
        )
    rows = lifetimes() if args.lifetimes else []
    if args.plot == "None":
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    ncol = 3 if rows else 2
    fig, ax = plt.subplots(1, ncol, figsize=(4.6 * ncol, 3.8))
    ax[0].plot([2 * math.pi * 16 / m for m in modes], response, "o-", ms=3)
    ax[0].axhline(1.0, color="k", lw=0.8)
    ax[0].axhline(0.0, color="0.5", lw=0.6)
    ax[0].set_xscale("log")
    ax[0].set_xticks([2, 3, 5, 10, 20, 50])
    ax[0].xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax[0].xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax[0].set_xlabel("wavelength / l0 (R = 16 l0)")
    ax[0].set_ylabel("kappa response (measured / exact)")
    ax[0].set_title("curvature transfer function", fontsize=9)
    ax[1].plot(deltas, [g[0] for g in gain], "s-", label="rms(kappa R - 1), edge rows")
    ax[1].plot(deltas, [g[2] for g in gain], "^-", label="largest |kappa R - 1|, all rows")
    ax[1].plot(deltas, [g[1] for g in gain], "o:", label="eq. 11 rows deeper than 4 l0 (count)")
    ax[1].set_yscale("symlog", linthresh=0.1)
    ax[1].legend(fontsize=6)
    ax[1].set_xlabel("random displacement delta / l0")
    ax[1].set_title("noise of kappa on a disordered disc", fontsize=9)
    for label, t, u in rows:
        ax[2].semilogy(t * 1e3, u, label=label)
    if rows:
        ax[2].set_xlabel("t [ms]")
        ax[2].set_ylabel("max |u| [m/s]")
        ax[2].set_title("Laplace test, R/l0 = 16, nu = 2.94e-7", fontsize=9)
        ax[2].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=110)


if __name__ == "__main__":
    main()
