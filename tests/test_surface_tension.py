"""Surface tension and contact angle (issue 9, items 2 and 3; kernels.surface_tension, warp_mps.surface_tension).

References:
* Curvature on lattices: a disc of radius R has kappa = 1/R, the void disc (a bubble in the liquid) -1/R, a flat
  surface 0 (kappa > 0 where the liquid is convex).
* Laplace test: a static 2D drop in zero gravity has the inside pressure sigma / R (Young-Laplace).
* Contact angle: at rest on a flat wall in zero gravity a drop is a circular cap meeting the wall at the set angle.

Tolerances:
* Mean curvature of a lattice disc: the interface of a lattice set is defined only to within a fraction of a
  spacing (its outermost centres lie 0 to l0 below the circle; the curvature is taken l0/2 beyond them), so the
  radius is uncertain by up to one spacing: |mean kappa R - 1| <= l0 / R.
* Pointwise: the turning-angle fit sees the normal turn over the fit radius (4 l0, about 8 surface neighbours,
  rms arc length 2.3 l0) and the average over as many again; a colour normal on a lattice staircase errs by up
  to the step's 1/4 rad, so the rms error is at most 0.25 / (sqrt(8) 2.3 sqrt(8)) = 0.014 / l0.
* Flat lattice surface (0 or 26.57 deg = slope 1/2, periodic steps): the normals of a straight staircase are
  all alike by translation symmetry, so kappa = 0 to float32 rounding of the angles (atan2 of unit vectors,
  ~1e-6 rad over an arc of l0): |kappa| <= 1e-4 / l0.
* Laplace test: the issue's 5 % on sigma / R.
* Contact angle: the issue's 5 degrees.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSParams, MPSSolver, ParameterError, build_scene
from warp_mps.checks import capillary_time_step_limit
from warp_mps.surface_tension import interface_curvature, sessile_drop, static_drop

wp.config.log_level = wp.LOG_WARNING

L0 = 1.0e-4  # [m]
SIGMA, RHO = 0.0589, 958.0  # water at 100 C [N/m, kg/m^3]


def lattice_disc(radius_cells: float, *, void: bool) -> np.ndarray:
    """Cell centres (k + 1/2) l0 inside (or, void, outside within 8 l0 of) a circle of radius_cells l0 [m]."""
    m = int(math.ceil(radius_cells)) + 8
    ix = (np.arange(-m, m) + 0.5) * L0
    gx, gy = np.meshgrid(ix, ix, indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    r = np.hypot(xy[:, 0], xy[:, 1])
    xy = xy[r >= radius_cells * L0] if void else xy[r < radius_cells * L0]
    x = np.zeros((len(xy), 3))
    x[:, :2] = xy
    return x


@pytest.mark.parametrize("radius_cells", [8, 16, 32])
@pytest.mark.parametrize("void", [False, True], ids=["drop", "bubble"])
def test_lattice_disc_curvature(device, radius_cells, void):
    x = lattice_disc(radius_cells, void=void)
    out = interface_curvature(x, np.zeros(len(x), np.int8), MPSParams(particle_spacing=L0), device=device)
    r = np.hypot(x[:, 0], x[:, 1]) / L0
    surface = out["free_surface"] & (r < radius_cells + 4)  # the void's inner surface, not the block's edge
    exact = (-1.0 if void else 1.0) / (radius_cells * L0)
    kappa = out["smoothed"][surface]
    mean_error = abs(kappa.mean() / exact - 1.0)
    assert mean_error <= 1.0 / radius_cells, (
        f"mean kappa R = {kappa.mean() / exact:.4f}, bound 1 +- {1 / radius_cells:.4f}"
    )
    rms = math.sqrt(np.mean((kappa - exact) ** 2)) * L0
    assert rms <= 0.014, f"rms |kappa - 1/R| l0 = {rms:.4f} > 0.014"


def test_curvature_average_narrows_with_its_own_radius():
    """The surface average of kappa (curvature_smoothing_radius) acts at its own radius, also below the fit radius
    (4 l0): on the R = 16 l0 lattice disc the scatter of the imposed kappa about 1/R falls as the average widens
    (more neighbours in a mean of the same lattice-periodic error), with 0 imposing each particle's own fit. Before
    the fix every radius below 4 l0 gave the 4 l0 result."""
    radius_cells = 16
    x = lattice_disc(radius_cells, void=False)
    exact = 1.0 / (radius_cells * L0)
    rms = []
    for smoothing in (0.0, 2.1, 3.0, 4.0):
        p = MPSParams(particle_spacing=L0, curvature_smoothing_radius=smoothing)
        out = interface_curvature(x, np.zeros(len(x), np.int8), p, device="cpu")
        surface = out["free_surface"]
        kappa = out["smoothed"][surface]
        if smoothing == 0.0:
            assert out["fitted"][surface].all()
            np.testing.assert_array_equal(kappa, out["curvature"][surface])
        assert abs(kappa.mean() / exact - 1.0) <= 1.0 / radius_cells
        rms.append(math.sqrt(np.mean((kappa - exact) ** 2)) * L0)
    narrower = all(rms[k] > 1.05 * rms[k + 1] for k in range(len(rms) - 1))
    assert narrower, f"rms |kappa - 1/R| l0 by radius 0 / 2.1 / 3 / 4 l0: {rms}"


@pytest.mark.parametrize("angle", [0.0, math.degrees(math.atan(0.5))])
def test_flat_lattice_surface_has_no_curvature(device, angle):
    ix = (np.arange(-40, 40) + 0.5) * L0
    gx, gy = np.meshgrid(ix, ix, indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    n = np.array([math.sin(math.radians(angle)), math.cos(math.radians(angle))])
    keep = (xy @ n < 0.3 * L0) & (xy @ n > -12 * L0) & (np.abs(xy) < 30 * L0).all(axis=1)
    x = np.zeros((keep.sum(), 3))
    x[:, :2] = xy[keep]
    out = interface_curvature(x, np.zeros(len(x), np.int8), MPSParams(particle_spacing=L0), device=device)
    along = x[:, :2] @ np.array([n[1], -n[0]])
    sel = out["free_surface"] & (np.abs(along) < 15 * L0) & (x[:, :2] @ n > -3 * L0)  # away from the block's ends
    assert sel.sum() >= 25
    worst = float(np.abs(out["smoothed"][sel]).max()) * L0
    assert worst <= 1.0e-4, f"max |kappa| l0 = {worst:.3g} on a flat surface at {angle:.2f} deg"


def test_parameters_are_validated():
    with pytest.raises(ParameterError, match="surface_tension"):
        MPSParams(surface_tension=-0.1)
    with pytest.raises(ParameterError, match="surface_tension"):
        MPSParams(dim=3, surface_tension=0.07)
    for bad in (0.0, 180.0, 200.0):
        with pytest.raises(ParameterError, match="contact_angle"):
            MPSParams(contact_angle=bad)
    with pytest.raises(ParameterError, match="curvature_fit_radius = 4.4: must be <= 4.3"):
        MPSParams(surface_tension=0.07, curvature_fit_radius=4.4)  # beyond the neighbour list's reach at r*
    MPSParams(curvature_fit_radius=4.4)  # off: not checked against the list


def test_capillary_time_step_limit():
    # Brackbill, Kothe & Zemach 1992: dt <= sqrt(rho l0^3 / (2 pi sigma))
    p = MPSParams(particle_spacing=L0, density=RHO, surface_tension=SIGMA, kinematic_viscosity=1e-5)
    limit = math.sqrt(RHO * L0**3 / (2.0 * math.pi * SIGMA))
    assert capillary_time_step_limit(p) == pytest.approx(limit, rel=1e-12)
    assert capillary_time_step_limit(MPSParams()) == math.inf
    solver = MPSSolver(static_drop(p, 8 * L0), p, device="cpu")
    assert solver.next_time_step() <= limit
    with pytest.raises(ParameterError, match="capillary"):
        q = p.replace(fixed_time_step=1.01 * limit)
        MPSSolver(static_drop(q, 8 * L0), q, device="cpu")


def test_off_by_default_allocates_nothing():
    p = MPSParams(particle_spacing=0.146 / 5)
    solver = MPSSolver(build_scene("dam_break", p, column_height=0.146), p, device="cpu")
    assert solver.surface_tension is None and solver.surface_pressure is None


def drop_run(device, *, stage_graphs=True, radius_cells=8, end_time=0.01):
    """Static drop R = 8 l0 (R = 0.8 mm), nu = 1e-5 m^2/s (Oh = 0.04), to `end_time` [s]."""
    p = MPSParams(
        particle_spacing=L0,
        density=RHO,
        kinematic_viscosity=1e-5,
        surface_tension=SIGMA,
        stage_graphs=stage_graphs,
    )
    solver = MPSSolver(static_drop(p, radius_cells * L0), p, device=device)
    pressures = []
    while solver.time < end_time - 1e-12:
        solver.advance_to(min(solver.time + 1.0e-3, end_time))
        snap = solver.snapshot()
        x = snap["positions"][:, :2]
        r = np.linalg.norm(x - x.mean(axis=0), axis=1)
        inner = (snap["free_surface"] == 0) & (r < 0.5 * radius_cells * L0)
        pressures.append(float(snap["pressure"][inner].mean()))
    return solver, np.array(pressures), snap


def test_static_drop_holds_the_laplace_pressure(device):
    solver, pressures, snap = drop_run(device)
    laplace = SIGMA / (8 * L0)
    late = pressures[3:] / laplace  # after the start-up transient: 3 ms, one capillary time sqrt(rho R^3 / sigma)
    assert np.all(np.abs(late - 1.0) <= 0.05), f"P_in / (sigma/R) = {np.round(late, 4).tolist()}, allowed 1 +- 0.05"
    x = snap["positions"][:, :2]
    r = np.linalg.norm(x - x.mean(axis=0), axis=1)
    outer = solver.surface_tension.outermost.numpy().astype(bool)
    # round: the outermost centres within one spacing of their mean radius (a lattice disc's own scatter)
    assert np.abs(r[outer] - r[outer].mean()).max() <= L0, f"radius scatter {np.ptp(r[outer]) / L0:.2f} l0"
    speed = float(np.linalg.norm(snap["velocities"], axis=1).max())
    # spurious currents: capillary number mu |u| / sigma well below the 1e-2 of a drop visibly deforming in 10 ms
    assert RHO * 1e-5 * speed / SIGMA < 1e-3, f"max|u| = {speed:.3g} m/s"


def test_stage_graphs_change_nothing_with_surface_tension(device):
    a, _, sa = drop_run(device, stage_graphs=True, end_time=2.0e-3)
    b, _, sb = drop_run(device, stage_graphs=False, end_time=2.0e-3)
    for key in ("positions", "velocities", "pressure"):
        np.testing.assert_array_equal(sa[key], sb[key])


def sessile_angle(solver) -> tuple[float, float]:
    """(cap angle 2 atan(h/b), area angle) [deg] of the attached particles (interface l0/2 beyond the centres)."""
    from scipy.optimize import brentq
    from scipy.spatial import cKDTree

    l0 = solver.params.particle_spacing
    snap = solver.snapshot()
    x = snap["positions"][snap["kinds"] == 0, :2].astype(np.float64)
    counts = np.array([len(c) for c in cKDTree(x).query_ball_point(x, 2.1 * l0)]) - 1
    x = x[counts >= 3]
    h = x[:, 1].max() + 0.5 * l0
    bottom = x[x[:, 1] < l0]
    b = 0.5 * np.ptp(bottom[:, 0]) + 0.5 * l0
    target = len(x) * l0 * l0 / (b * b)
    area = brentq(lambda t: (t - math.sin(t) * math.cos(t)) / math.sin(t) ** 2 - target, 1e-3, math.pi - 1e-3)
    return math.degrees(2.0 * math.atan2(h, b)), math.degrees(area)


def test_sessile_drop_relaxes_to_the_contact_angle(device):
    # R0 = 1 mm half-disc (90 deg) on a wall, R0 / l0 = 12, set 45 deg; nu = 3e-5 m^2/s (Oh = 0.12) damps the
    # spreading within a few capillary times sqrt(rho R0^3 / sigma) = 4 ms; mean over 20-40 ms as
    # tools/contact_angle.py (docs/boiling.md)
    radius = 1.0e-3
    p = MPSParams(
        particle_spacing=radius / 12,
        density=RHO,
        kinematic_viscosity=3e-5,
        surface_tension=SIGMA,
        contact_angle=45.0,
        clamp_negative_pressure=False,
    )
    solver = MPSSolver(sessile_drop(p, radius), p, device=device)
    solver.advance_to(0.005)
    assert sessile_angle(solver)[0] < 70.0, "the drop must spread from 90 deg"
    angles = []
    for k in range(5):
        solver.advance_to(0.02 + 0.005 * k)
        angles.append(sessile_angle(solver))
    cap, area = np.mean(angles, axis=0)
    assert abs(cap - 45.0) <= 5.0 and abs(area - 45.0) <= 5.0, f"cap {cap:.2f}, area {area:.2f} deg, set 45 +- 5"


# -- long runs (pytest -m slow; figures and commands in docs/boiling.md) -------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("resolution", [16, 32])
def test_laplace_pressure_at_resolution(resolution):
    """tools/laplace_test.py --resolution 16 / 32: R = 1 mm, nu = 1e-5 m^2/s, P_in within 5 % over 5-20 ms."""
    radius = 1.0e-3
    p = MPSParams(particle_spacing=radius / resolution, density=RHO, kinematic_viscosity=1e-5, surface_tension=SIGMA)
    solver = MPSSolver(static_drop(p, radius), p, device="cpu")
    laplace, means = SIGMA / radius, []
    for k in range(1, 41):
        solver.advance_to(k * 0.5e-3)
        if solver.time < 5e-3:
            continue
        snap = solver.snapshot()
        x = snap["positions"][:, :2]
        r = np.linalg.norm(x - x.mean(axis=0), axis=1)
        inner = (snap["free_surface"] == 0) & (r < 0.5 * radius)
        means.append(float(snap["pressure"][inner].mean()) / laplace)
    assert abs(np.mean(means) - 1.0) <= 0.05, f"P_in / (sigma/R) = {np.mean(means):.4f}"


@pytest.mark.slow
@pytest.mark.parametrize(("angle", "resolution"), [(45.0, 16), (60.0, 12)])
def test_contact_angle_at_resolution(angle, resolution):
    """tools/contact_angle.py: cap angle within 5 deg of the set one, mean over 20-40 ms."""
    radius = 1.0e-3
    p = MPSParams(
        particle_spacing=radius / resolution,
        density=RHO,
        kinematic_viscosity=3e-5,
        surface_tension=SIGMA,
        contact_angle=angle,
        clamp_negative_pressure=False,
    )
    solver = MPSSolver(sessile_drop(p, radius), p, device="cpu")
    caps = []
    for k in range(1, 41):  # the tool's frames (1 ms): the same steps, so the same run as docs/boiling.md's
        solver.advance_to(k * 1e-3)
        if k >= 20:
            caps.append(sessile_angle(solver)[0])
    assert abs(np.mean(caps) - angle) <= 5.0, f"cap angle {np.mean(caps):.2f} deg, set {angle}"
