"""Surface tension at water's own viscosity (issue 9, session 4): the surface-aware interface shift
(kernels.surface_tension.compute_interface_shift, MPSParams.interface_shifting) and the static drop at Oh = 0.0012.

References:
* The shift is Lind et al. 2012's Fickian shift dr_i = -D grad(n)_i (D = A l0^2 / n0, grad n of eq. 5's weight),
  with its normal part removed at the interface: (I - n n) dr. A numpy evaluation of the same formula on the same
  particles and flags is the exact reference; on a perfect lattice grad n = 0 by symmetry.
* Laplace test: a static 2D drop in zero gravity has the inside pressure sigma / R (Young-Laplace); at rest the
  velocity is zero, so any speed is spurious.

Tolerances:
* Shift against numpy: float32 sums of ~20 terms of size D re / l0^2 ~ 0.02 l0: 1e-5 l0 absolute.
* Lattice interior: the terms cancel in pairs to float32 rounding: 1e-5 l0.
* Laplace: the issue's 5 % on sigma / R; spurious speed below 0.05 m/s, a capillary number mu |u| / sigma of
  2.4e-4 (the drop without the session-4 settings reaches 0.39 m/s at R/l0 = 8 and 0.92 m/s at 16 within 20-40 ms).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSParams, MPSSolver, ParameterError
from warp_mps.params import lattice_constants
from warp_mps.surface_tension import WATER_VISCOSITY_SETTINGS, interface_curvature, static_drop

wp.config.log_level = wp.LOG_WARNING

L0 = 1.0e-4  # [m]
SIGMA, RHO, NU_WATER = 0.0589, 958.0, 2.94e-7  # water at 100 C [N/m, kg/m^3, m^2/s]


def lattice_block(half_width: int, depth: int) -> np.ndarray:
    """Cell centres (k + 1/2) l0 of a block |x| < half_width l0, -depth l0 < y < 0 (its free surface at y = 0)."""
    ix = (np.arange(-half_width, half_width) + 0.5) * L0
    iy = -(np.arange(depth) + 0.5) * L0
    gx, gy = np.meshgrid(ix, iy, indexing="ij")
    x = np.zeros((gx.size, 3))
    x[:, 0], x[:, 1] = gx.ravel(), gy.ravel()
    return x


def reference_shift(x: np.ndarray, out: dict, params: MPSParams) -> np.ndarray:
    """Lind et al. 2012's shift in numpy: -D grad n over the neighbours within r_e, tangential where the particle is
    on the interface (eq. 11 flag or outermost) or has an outermost neighbour within r_e, capped at 0.2 l0."""
    re = params.radius_number_density * L0
    d_coef = params.interface_shifting * L0 * L0 / lattice_constants(params).n0_number_density
    xy = x[:, :2]
    shift = np.zeros_like(xy)
    for i in range(len(xy)):
        d = xy - xy[i]
        r = np.hypot(d[:, 0], d[:, 1])
        near_j = (r < re) & (r > 0)
        g = (d[near_j] * (re / r[near_j] ** 3)[:, None]).sum(axis=0)
        dr = -d_coef * g
        near = out["free_surface"][i] or out["outermost"][i] or bool(out["outermost"][near_j].any())
        n = out["normals"][i, :2]
        if near and np.hypot(*n) > 0:
            dr = dr - n * (n @ dr)
        length = np.hypot(*dr)
        if length > 0.2 * L0:
            dr *= 0.2 * L0 / length
        shift[i] = dr
    return shift


def test_interface_shift_matches_lind_and_is_tangential(device):
    rng = np.random.default_rng(3)
    x = lattice_block(10, 8)
    x[:, :2] += 0.05 * L0 * rng.standard_normal((len(x), 2))
    p = MPSParams(particle_spacing=L0, surface_tension=SIGMA, interface_shifting=0.05)
    out = interface_curvature(x, np.zeros(len(x), np.int8), p, device=device)
    shift = out["shift"][:, :2].astype(np.float64)
    expected = reference_shift(x, out, p)
    assert np.abs(shift - expected).max() <= 1e-5 * L0, f"max |shift - numpy| = {np.abs(shift - expected).max():.3g} m"
    surface = out["free_surface"] | out["outermost"]
    normal_part = np.abs(np.einsum("ij,ij->i", shift[surface], out["normals"][surface, :2]))
    assert normal_part.max() <= 1e-5 * L0, "the shift moves an interface particle across the interface"
    assert np.abs(shift[surface]).max() > 1e-3 * L0  # the disorder is shifted along the surface


def test_interface_shift_vanishes_on_a_perfect_lattice_and_evens_out_a_gap(device):
    x = lattice_block(12, 8)
    p = MPSParams(particle_spacing=L0, surface_tension=SIGMA, interface_shifting=0.05)
    out = interface_curvature(x, np.zeros(len(x), np.int8), p, device=device)
    shift = out["shift"][:, :2]
    middle = np.abs(x[:, 0]) < 7 * L0  # away from the block's side faces (a perfect flat surface above)
    assert np.abs(shift[middle]).max() <= 1e-5 * L0, "the shift moves particles of a perfect lattice"
    # one top particle moved 0.3 l0 towards its right neighbour: it is shifted back to the left, along the surface
    top = np.flatnonzero(middle & np.isclose(x[:, 1], -0.5 * L0) & np.isclose(x[:, 0], 0.5 * L0))[0]
    x2 = x.copy()
    x2[top, 0] += 0.3 * L0
    out2 = interface_curvature(x2, np.zeros(len(x2), np.int8), p, device=device)
    dr = out2["shift"][top, :2].astype(np.float64)
    assert dr[0] < -1e-3 * L0, f"shift {dr[0] / L0:.4f} l0 does not close the gap"
    assert abs(dr @ out2["normals"][top, :2]) <= 1e-5 * L0, "the surface particle is moved off the surface"


def test_interface_shifting_is_validated():
    with pytest.raises(ParameterError, match="interface_shifting"):
        MPSParams(interface_shifting=-0.1, surface_tension=SIGMA)
    with pytest.raises(ParameterError, match="surface_tension"):
        MPSParams(interface_shifting=0.01)
    with pytest.raises(ParameterError, match="choose one shift"):
        MPSParams(interface_shifting=0.01, surface_tension=SIGMA, particle_shifting=0.01)


def laplace_run(resolution: float, end_time: float, device: str, settings: dict, radius: float = 1.0e-3) -> dict:
    """The Laplace test of tools/laplace_test.py: mean interior pressure / (sigma / R) over frames every 0.5 ms
    from 5 ms on, and the largest speed over them."""
    p = MPSParams(
        particle_spacing=radius / resolution,
        density=RHO,
        kinematic_viscosity=NU_WATER,
        surface_tension=SIGMA,
        **settings,
    )
    solver = MPSSolver(static_drop(p, radius), p, device=device)
    pressures, speeds = [], []
    for k in range(1, int(round(end_time / 0.5e-3)) + 1):
        solver.advance_to(k * 0.5e-3)
        if solver.time < 5.0e-3 - 1e-9:
            continue
        snap = solver.snapshot()
        xy = snap["positions"][:, :2].astype(np.float64)
        r = np.hypot(*(xy - xy.mean(axis=0)).T)
        inner = ~snap["free_surface"].astype(bool) & (r < 0.5 * radius)
        pressures.append(float(snap["pressure"][inner].mean()) / (SIGMA / radius))
        speeds.append(float(np.linalg.norm(snap["velocities"], axis=1).max()))
    return {"pressure": float(np.mean(pressures)), "umax": max(speeds)}


def test_static_drop_holds_at_water_viscosity(device):
    # R/l0 = 8, 40 ms (10 capillary times sqrt(rho R^3 / sigma) = 4.0 ms), ~3 s on a CPU
    out = laplace_run(8, 0.04, device, WATER_VISCOSITY_SETTINGS)
    assert abs(out["pressure"] - 1.0) <= 0.05, f"P_in / (sigma/R) = {out['pressure']:.4f}"
    assert out["umax"] < 0.05, f"spurious speed {out['umax']:.3g} m/s (Ca = {RHO * NU_WATER * out['umax'] / SIGMA:.2g})"


@pytest.mark.slow
def test_static_drop_holds_at_water_viscosity_resolved():
    # R/l0 = 16, 40 ms, ~25 s (docs/boiling.md, "Water's own viscosity")
    out = laplace_run(16, 0.04, "cpu", WATER_VISCOSITY_SETTINGS)
    assert abs(out["pressure"] - 1.0) <= 0.05, f"P_in / (sigma/R) = {out['pressure']:.4f}"
    assert out["umax"] < 0.05, f"spurious speed {out['umax']:.3g} m/s"
    assert math.isfinite(out["pressure"])
