"""The grid-scale velocity filter (MPSParams.velocity_filter, kernels.correction.filter_laplacian; session 8,
docs/boiling.md "Where the still tank's motion is", docs/stability.md).

References:
* On a perfect lattice the filter's change is exact arithmetic on eq. 5's weights: u_i += EPS sum_j w (1/S_i +
  1/S_j)/2 (u_j - u_i), S the sum of w over the fluid neighbours (n0 two r_e deep inside a lattice). A uniform
  velocity is left alone (every difference is 0). A vertical velocity alternating from column to column, +-U,
  changes by -EPS 2 U S_odd / n0, with S_odd the weights of the neighbours in the odd columns
  ((+-1, 0): 2 x 1.1; (+-1, +-1): 4 x (2.1 / sqrt 2 - 1)) and n0 their sum with the even ones: a factor 1.266 EPS.
  The tolerance is float32's on sums of ~12 terms of order 1: 1e-5 relative.
* Still water stays still: u = 0 exactly. The scheme's own column-alternating mode grows ~3.7 % a step in a still
  tank (tools/projection_gain.py); the filter at EPS = 0.1 damps it by ~12.7 % a step, so a 10 x 30 l0 tank at
  dt = 2e-4 s keeps max |u| below 1e-3 m/s (0.13 % of sqrt(g h) = 0.77 m/s) over 750 steps. Without the filter
  the same tank reaches 0.079 m/s by 0.15 s: if that stops, docs/stability.md's finding needs updating.
"""

import math

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSParams, MPSSolver, ParameterError
from warp_mps.bubbles import rise_tank
from warp_mps.surface_tension import static_drop

wp.config.log_level = wp.LOG_WARNING

L0 = 1.0e-3


def _filtered(velocity_of, eps, device="cpu", order=1):
    """A lattice disc of fluid (zero gravity, no walls) with velocities velocity_of(x); one filter pass."""
    p = MPSParams(particle_spacing=L0, velocity_filter=eps, velocity_filter_order=order)
    solver = MPSSolver(static_drop(p, 12 * L0), p, device=device)
    x = solver.snapshot()["positions"]
    u0 = velocity_of(x).astype(np.float32)
    solver.velocities.assign(u0)
    solver._build_neighbors()
    solver._filter_grid_velocity()
    interior = np.hypot(x[:, 0], x[:, 1]) < 7 * L0  # full neighbourhoods two r_e = 2.1 l0 deep (S_i = S_j = n0)
    return x, u0, solver.velocities.numpy(), interior


@pytest.mark.parametrize("order", [1, 2])
def test_filter_leaves_a_uniform_flow_alone(device, order):
    x, u0, u, _ = _filtered(lambda x: np.tile([0.3, -0.2, 0.0], (len(x), 1)), 0.1, device, order)
    assert np.array_equal(u, u0)


def test_filter_damps_the_column_alternating_mode_by_its_lattice_factor(device):
    eps, amplitude = 0.1, 0.01
    column = lambda x: np.floor(x[:, 0] / L0).astype(int)  # noqa: E731
    x, u0, u, interior = _filtered(
        lambda x: np.stack([0 * x[:, 0], amplitude * (1 - 2 * (column(x) % 2)), 0 * x[:, 0]], axis=1), eps, device
    )
    odd = 2 * 1.1 + 4 * (2.1 / math.sqrt(2) - 1)
    n0 = odd + 2 * 0.05 + 2 * 0.05 + 2 * 1.1  # (+-2, 0) and (0, +-2) at 0.05, (0, +-1) at 1.1
    expected = u0[interior, 1] * (1.0 - eps * 2.0 * odd / n0)
    assert abs(2.0 * odd / n0 - 1.266) < 1e-3
    assert np.allclose(u[interior, 1], expected, rtol=1e-5, atol=1e-9), np.abs(u[interior, 1] - expected).max()
    assert np.all(u[:, 0] == 0.0)


def test_order2_filter_damps_the_column_alternating_mode_by_the_square_of_the_factor(device):
    # L applied twice: -1.266 twice where both passes see full neighbourhoods (4.8 l0 inside the 7 l0 of one pass)
    eps, amplitude = 0.1, 0.01
    column = lambda x: np.floor(x[:, 0] / L0).astype(int)  # noqa: E731
    x, u0, u, _ = _filtered(
        lambda x: np.stack([0 * x[:, 0], amplitude * (1 - 2 * (column(x) % 2)), 0 * x[:, 0]], axis=1),
        eps,
        device,
        order=2,
    )
    deep = np.hypot(x[:, 0], x[:, 1]) < 4.8 * L0
    odd = 2 * 1.1 + 4 * (2.1 / math.sqrt(2) - 1)
    factor = 2.0 * odd / (odd + 2 * 0.05 + 2 * 0.05 + 2 * 1.1)
    expected = u0[deep, 1] * (1.0 - eps * factor**2)
    assert np.allclose(u[deep, 1], expected, rtol=1e-5, atol=1e-9), np.abs(u[deep, 1] - expected).max()


def test_order2_filter_keeps_the_momentum_and_spares_a_smooth_flow(device):
    rng = np.random.default_rng(4)
    _, u0, u, _ = _filtered(lambda x: rng.normal(size=(len(x), 3)) * [1.0, 1.0, 0.0], 0.1, device, order=2)
    assert np.abs(u - u0).max() > 0.05
    assert np.allclose(u.sum(axis=0), u0.sum(axis=0), atol=1e-6 * np.abs(u0).sum()), (u.sum(axis=0), u0.sum(axis=0))
    # a shear flow u_x = U sin(k y), wavelength 16 l0, in the disc's deep interior: order 1 takes ~EPS c (k l0)^2,
    # order 2 ~EPS (c (k l0)^2)^2 of it, c (k l0)^2 = 1 - (sum_j w cos(k y_j)) / n0 = 0.0787 on this lattice: the
    # ratio of the two losses is that number, to the float32 rounding of the O(1e-3) changes (2 %)
    k = 2.0 * math.pi / (16 * L0)
    shear = lambda x: np.stack([np.sin(k * x[:, 1]), 0 * x[:, 0], 0 * x[:, 0]], axis=1)  # noqa: E731
    x, s0, s1, _ = _filtered(shear, 0.1, device, order=1)
    _, _, s2, _ = _filtered(shear, 0.1, device, order=2)
    deep = (np.hypot(x[:, 0], x[:, 1]) < 4.8 * L0) & (np.abs(s0[:, 0]) > 0.5)
    loss1, loss2 = 1.0 - s1[deep, 0] / s0[deep, 0], 1.0 - s2[deep, 0] / s0[deep, 0]
    cos_sum = 2 * 1.1 * math.cos(k * L0) + 2 * 0.05 * math.cos(2 * k * L0) + 2 * 0.05 + 2 * 1.1
    cos_sum += 4 * (2.1 / math.sqrt(2) - 1) * math.cos(k * L0)
    c = 1.0 - cos_sum / (odd_sum := 4 * 1.1 + 4 * (2.1 / math.sqrt(2) - 1) + 4 * 0.05)
    assert abs(odd_sum - 6.54) < 0.01
    assert np.allclose(loss1, 0.1 * c, rtol=0.02), (loss1.mean(), 0.1 * c)
    assert np.allclose(loss2, 0.1 * c * c, rtol=0.02), (loss2.mean(), 0.1 * c * c)


@pytest.mark.parametrize("order, eps", [(1, 0.1), (2, 0.3)])
def test_still_tank_stays_still_with_the_filter(device, order, eps):
    speeds = {}
    for strength in (0.0, eps):
        changes = {"velocity_filter": strength, "velocity_filter_order": order}
        scene, p = rise_tank(0.002, width=0.02, depth=0.06, time_step_max=2e-4, changes=changes)
        solver = MPSSolver(scene, p, device=device)
        speeds[strength] = []
        for t in (0.05, 0.1, 0.15):
            solver.advance_to(t)
            snap = solver.snapshot()
            speeds[strength].append(float(np.linalg.norm(snap["velocities"][snap["kinds"] == 0], axis=1).max()))
    assert max(speeds[eps]) < 1.0e-3, speeds
    assert speeds[0.0][-1] > 0.02, speeds  # the scheme's own growth, which the filter removes


def test_velocity_filter_is_validated():
    with pytest.raises(ParameterError, match="velocity_filter"):
        MPSParams(velocity_filter=-0.1)
    with pytest.raises(ParameterError, match="velocity_filter_order"):
        MPSParams(velocity_filter=0.1, velocity_filter_order=3)


def test_filter_keeps_the_momentum(device):
    # the pair coefficients are symmetric, so the pairs cancel in the sum over i: the total momentum is unchanged up
    # to float32 rounding of
    # ~450 velocities of order 1 (1e-6 relative), while the field itself changes by ~10 %
    rng = np.random.default_rng(3)
    _, u0, u, _ = _filtered(lambda x: rng.normal(size=(len(x), 3)) * [1.0, 1.0, 0.0], 0.1, device)
    assert np.abs(u - u0).max() > 0.05
    assert np.allclose(u.sum(axis=0), u0.sum(axis=0), atol=1e-6 * np.abs(u0).sum()), (u.sum(axis=0), u0.sum(axis=0))
