"""MAFL convection (paper section 3, kernels/mafl.py): exactness on polynomial fields at irregular points,
and a pulse and a step through a uniform flow oblique to the lattice with Eulerian points (issue 7, item 2).

References: the exact solution is the initial field translated by u t; the 1D schemes' modified equations give
the numerical diffusion: first-order upwind D = (1 - C) |u| ds / 2 (ds = l0 here), QUICK's steady faces with one
explicit Euler step D = -C |u| ds / 2 (the Euler term alone: QUICK's own error is fourth order), QUICKEST 0
(third order; its leading error is dispersive).
"""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSParams
from warp_mps.mafl import MAFLConvection
from warp_mps.mafl_validation import run_oblique_advection
from warp_mps.thermal_validation import static_neighbors

COURANT = 0.25


@pytest.fixture(scope="module")
def advection():
    """Each (scheme, profile) run once for the module: 30 deg to the lattice, C = 0.25, 0.3 m = 30 l0."""
    cache = {}

    def get(scheme, profile, **kw):
        key = (scheme, profile, tuple(sorted(kw.items())))
        if key not in cache:
            cache[key] = run_oblique_advection(scheme, profile, device="cpu", courant=COURANT, **kw)
        return cache[key]

    return get


@pytest.mark.parametrize("scheme", ["upwind", "quickest"])
def test_one_step_is_exact_for_polynomial_fields_at_irregular_points(device, scheme):
    # The fit is quadratic (exact for quadratic fields), upwind's 1D update is exact for linear fields along the
    # grid, QUICKEST's for cubic ones (it is the cubic interpolation through UU, U, C, D). So one step must give
    # phi(r_i + d_i) for a linear field (upwind) / a quadratic field (QUICKEST), at jittered points and with a
    # different relocation direction at each point. Float32: values O(1), fit sums over ~15 points of
    # O(1) terms: 2e-5 absolute is a few hundred roundings.
    rng = np.random.default_rng(7)
    l0 = 0.01
    g = (np.arange(24) + 0.5) * l0
    gx, gy = np.meshgrid(g, g, indexing="ij")
    points = np.zeros((gx.size, 3))
    points[:, 0], points[:, 1] = gx.ravel(), gy.ravel()
    points[:, :2] += rng.uniform(-0.2, 0.2, (len(points), 2)) * l0
    angle = rng.uniform(0.0, 2.0 * np.pi, len(points))
    length = rng.uniform(0.05, 0.9, len(points)) * l0
    d = np.zeros_like(points)
    d[:, 0], d[:, 1] = length * np.cos(angle), length * np.sin(angle)

    def field(x):
        u, v = (x[:, 0] - 0.12) / 0.1, (x[:, 1] - 0.12) / 0.1
        linear = 0.3 + 0.8 * u - 0.5 * v
        return linear if scheme == "upwind" else linear + 0.4 * u * u - 0.7 * u * v + 0.25 * v * v

    p = MPSParams(particle_spacing=l0, mafl_scheme=scheme, mafl_limiter=False)  # the bare scheme: a limiter clips
    # the quadratic's extremum
    mafl = MAFLConvection(len(points), params=p, device=device)
    positions, neighbors, counts = static_neighbors(points, mafl.reach() + 0.5 * l0, 2, device, max_neighbors=128)
    phi = wp.array(field(points).astype(np.float32), dtype=float, device=device)
    kinds = wp.zeros(len(points), dtype=wp.int8, device=device)
    displacement = wp.array(d.astype(np.float32), dtype=wp.vec3, device=device)
    mafl.convect(positions, kinds, neighbors, counts, displacement=displacement, scalar=phi)
    # interior: every grid point's fit circle inside the point cloud (reach 4.1 l0 from the point)
    inside = np.all((points[:, :2] > 4.5 * l0) & (points[:, :2] < 24 * l0 - 4.5 * l0), axis=1)
    exact = field(points + d)
    np.testing.assert_allclose(phi.numpy()[inside], exact[inside], rtol=0, atol=2e-5)


@pytest.mark.parametrize("profile", ["pulse", "step"])
def test_upwind_diffusion_matches_its_modified_equation(advection, profile):
    # D = (1 - C) |u| l0 / 2 = 0.375 |u| l0 at C = 0.25 for the 1D upwind scheme; at 30 deg to the lattice every
    # grid point is interpolated, so an interpolation that smeared would add to it. Measured 0.372 (pulse), 0.370
    # (step): within 5 %.
    r = advection("upwind", profile)
    theory = 0.5 * (1.0 - COURANT)
    assert abs(r.diffusion - theory) <= 0.05 * theory, f"D / (|u| l0) = {r.diffusion:.4f}, theory {theory}"
    assert r.overshoot < 1e-3, r.overshoot  # monotone: no new extrema beyond float32 noise


def test_plain_quick_with_euler_is_anti_diffusive(advection):
    # Why the default is QUICKEST: QUICK's steady faces advanced by one explicit Euler step carry the Euler
    # anti-diffusion -C |u| l0 / 2 = -0.125 |u| l0 (measured -0.1247): the pulse peak grows instead of decaying.
    r = advection("quick", "pulse")
    theory = -0.5 * COURANT
    assert abs(r.diffusion - theory) <= 0.05 * abs(theory), f"D / (|u| l0) = {r.diffusion:.4f}, theory {theory}"
    assert r.peak > 1.0, r.peak


@pytest.mark.parametrize("limiter", [False, True])
@pytest.mark.parametrize("profile", ["pulse", "step"])
def test_quickest_beats_upwind(advection, profile, limiter):
    # Issue 7: QUICK must beat upwind. QUICKEST (QUICK with Leonard's time-accurate terms) against first-order
    # upwind, same points, flow and steps. Measured L2 error 0.0100 vs 0.0725 (pulse), 0.108 vs 0.184 (step);
    # numerical diffusion 0.0000 vs 0.372 and 0.016 vs 0.370 |u| l0; step overshoot 6.3 % (QUICK is not monotone).
    # With the ULTIMATE limiter (the solver's default): L2 0.0119 and 0.109, D 0.004 and 0.034, overshoot 0.2 %
    # and 1.4 % (not 0: the limiter bounds the 1D update, the fitted grid values can still overshoot a little).
    # Asserted: at most 0.6 of upwind's L2 error, |D| at most a tenth of upwind's, overshoot below 10 % (3 %
    # limited).
    q, u = advection("quickest", profile, limiter=limiter), advection("upwind", profile)
    assert q.l2_error <= 0.6 * u.l2_error, (q.l2_error, u.l2_error)
    assert abs(q.diffusion) <= 0.1 * u.diffusion, (q.diffusion, u.diffusion)
    assert q.overshoot < (0.03 if limiter else 0.1), q.overshoot
    if profile == "pulse":
        assert q.peak > 0.85 > 0.55 > u.peak, (q.peak, u.peak)  # exact peak 1 (measured 0.904 / 0.885 and 0.519)


def test_velocity_is_convected_like_a_scalar(advection):
    # Momentum: the vector path of the kernel convects each component with the scalar arithmetic, so component 0
    # of a vec3 field (velocity in the solver) must equal the scalar run bit for bit.
    s = advection("quickest", "pulse")
    v = advection("quickest", "pulse", vector=True)
    np.testing.assert_array_equal(v.phi, s.phi)
    assert v.l2_error == s.l2_error
