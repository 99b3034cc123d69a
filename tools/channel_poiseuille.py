"""Plane Poiseuille flow with inflow and outflow (issue 7, item 4; docs/mafl.md).

    OPENBLAS_NUM_THREADS=1 python tools/channel_poiseuille.py [--device cpu] [--out docs/mafl/poiseuille.png]

H = 10 l0 (l0 = 1 mm), U = 0.05 m/s, nu = 1e-4 m^2/s, 1 s, averages over 0.2-1 s; the textbook radii with the
paper's mirror wall and with the linear (Morris) wall, and the default radii with the linear wall.
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import warp as wp  # noqa: E402

from warp_mps import PRESETS, MPSParams, MPSSolver, build_scene  # noqa: E402
from warp_mps.inflow import poiseuille_profile  # noqa: E402

L0, U = 0.001, 0.05


def run(device, **changes):
    p = MPSParams(particle_spacing=L0, kinematic_viscosity=1e-4, **changes)
    scene = build_scene("channel", p, mean_velocity=U)
    s = MPSSolver(scene, p, device=device)
    rows = scene.info["rows"]
    total, count, flux = np.zeros(rows), np.zeros(rows), {0.01: [], 0.03: [], 0.0525: []}
    created0 = None
    while s.time < 1.0 - 1e-9:
        s.step()
        if s.time > 0.2 and s.step_index % 2 == 0:
            f = s.snapshot()
            x, v, fl = f["positions"], f["velocities"], f["kinds"] == 0
            if created0 is None:
                created0 = (f["ids"].max(), s.time)
            m = fl & (x[:, 0] > 0.03) & (x[:, 0] < 0.05)
            r = np.clip(np.round(x[m, 1] / L0 - 0.5).astype(int), 0, rows - 1)
            np.add.at(total, r, v[m, 0])
            np.add.at(count, r, 1)
            for station in flux:
                sel = fl & (np.abs(x[:, 0] - station) < 2.5 * L0)
                flux[station].append(v[sel, 0].sum() * L0 / 5)
    f = s.snapshot()
    created = (f["ids"].max() - created0[0]) / (s.time - created0[1])  # particles per second
    y = (np.arange(rows) + 0.5) * L0
    exact = poiseuille_profile(y, scene.info["height"], U)
    u = total / count
    inflow = scene.info["inflow_flux"]
    return {
        "y": y,
        "u": u,
        "exact": exact,
        "error": float(np.abs(u - exact).max() / exact.max()),
        "flux": {k: float(np.mean(v) / inflow) for k, v in flux.items()},
        "creation": float(created * L0 * L0 / inflow),
        "steps": s.step_index,
    }


def main() -> None:
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--out", default="docs/mafl/poiseuille.png")
    args = parser.parse_args()
    wp.config.log_level = wp.LOG_WARNING
    textbook = PRESETS["textbook"]
    cases = {
        "textbook radii, linear wall": dict(**textbook, no_slip_wall="linear"),
        "textbook radii, mirror wall": dict(**textbook),
        "default radii, linear wall": dict(no_slip_wall="linear"),
    }
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    first = True
    for name, changes in cases.items():
        r = run(args.device, **changes)
        fl = ", ".join(f"x = {k * 1e3:g} mm: {v:.4f}" for k, v in r["flux"].items())
        print(
            f"{name}: max |u - u_exact| / u_max = {r['error']:.4f}; flux / inflow {fl}; creation rate / inflow "
            f"{r['creation']:.4f}; {r['steps']} steps"
        )
        if first:
            yy = np.linspace(0, 10 * L0, 101)
            ax.plot(poiseuille_profile(yy, 10 * L0, U), yy * 1e3, "k-", label="exact")
            first = False
        ax.plot(r["u"], r["y"] * 1e3, "o--", ms=4, label=f"{name} ({100 * r['error']:.1f} %)")
    ax.set_xlabel("u [m/s]")
    ax.set_ylabel("y [mm]")
    ax.set_title("plane Poiseuille, inflow/outflow, x = 3H-5H, 0.2-1 s mean")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
