"""Issue 9, item 1: the thermal band, MPS-MAFL computing points concentrated in the heated wall's boundary layer
(warp_mps.thermal_band, kernels.thermal_band; docs/boiling.md, "Computing points concentrated in the boundary
layer")."""

import dataclasses

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSSolver, build_scene
from warp_mps import kernels as K
from warp_mps.boiling import boiling_params, scene_params
from warp_mps.params import ParameterError
from warp_mps.thermal_band import (
    FIT_RATIO,
    ThermalBand,
    band_layout,
    band_neighbors,
    band_pool_conduction,
    with_band_temperature,
)

wp.config.log_level = wp.LOG_WARNING

L0 = 1.0e-4


def _layout(refinement=4.0, height=8.0e-4, width=2.0e-3, growth=1.1):
    p = boiling_params(L0)
    return band_layout(
        p,
        x_range=(0.0, width),
        wall_y=0.0,
        wall_temperature=383.15,
        refinement=refinement,
        height=height,
        growth=growth,
    )


def test_band_rows_refine_towards_the_wall_and_mirror_across_it():
    b = _layout(refinement=4.0, growth=1.1, height=1.2e-3)
    core = b.role == 0
    points = b.role != 2
    # the ends within 2.1 l0 of a side wall follow the particles (halo), as the top rows do
    x = b.positions[:, 0]
    assert np.all(b.role[points & ((x < 2.1 * L0) | (x > 2.0e-3 - 2.1 * L0))] == 1)
    rows = np.unique(np.round(b.positions[core, 1], 12))
    spacing = np.array([b.spacing[core][np.isclose(b.positions[core, 1], y)][0] for y in rows])
    assert spacing[0] == pytest.approx(L0 / 4) and rows[0] == pytest.approx(L0 / 8)
    ratios = spacing[1:] / spacing[:-1]
    assert np.all((ratios > 0.999) & (ratios < 1.1 + 1e-9)) and spacing[-1] == pytest.approx(L0)
    gaps = np.diff(rows)  # row centres half a spacing from each row's edge
    np.testing.assert_allclose(gaps, 0.5 * (spacing[1:] + spacing[:-1]), rtol=1e-6)
    assert rows[-1] < 1.2e-3 <= rows[-1] + spacing[-1] + 1e-12
    # each row's points tile the width at (about) its spacing
    for y, h in zip(rows, spacing, strict=True):
        n = np.isclose(b.positions[points, 1], y).sum()
        assert n == round(2.0e-3 / h)
    # ghosts: odd ones at -y of their source (the heated wall), even ones mirrored across a side wall
    g, s = b.ghosts, b.sources
    odd = b.odd == 1
    np.testing.assert_allclose(b.positions[g[odd], 1], -b.positions[s[odd], 1])
    even = ~odd
    x_g, x_s = b.positions[g[even], 0], b.positions[s[even], 0]
    assert np.all(np.isclose(x_g, -x_s) | np.isclose(x_g, 4.0e-3 - x_s))
    np.testing.assert_allclose(b.positions[g[even], 1], b.positions[s[even], 1])
    # every core point has a full fit neighbourhood (ghosts complete those at the walls, the halo those at the top)
    table, counts = band_neighbors(b.positions, b.spacing, b.role)
    assert counts[core].min() >= 11


@pytest.mark.parametrize("bad", [dict(refinement=1.0), dict(refinement=20.0), dict(growth=1.0), dict(height=1.0e-4)])
def test_band_layout_refuses_bad_input(bad):
    with pytest.raises(ParameterError):
        _layout(**bad)


def test_scene_options_and_solver_refuse_a_band_they_cannot_run():
    p = scene_params()
    with pytest.raises(ParameterError, match="band_refinement"):
        build_scene("nucleate_boiling", p, band_refinement=0.5)
    with pytest.raises(ParameterError, match="band_height"):
        build_scene("nucleate_boiling", p, band_refinement=4.0, band_height=1.0)
    tank = build_scene("still_water", boiling_params(L0), water_depth=2.0e-3, tank_width=2.0e-3)
    no_temperature = dataclasses.replace(tank, thermal_band=_layout())
    with pytest.raises(ParameterError, match="temperature"):
        MPSSolver(no_temperature, boiling_params(L0), device="cpu")
    with pytest.raises(ParameterError, match="band temperature"):
        with_band_temperature(_layout(), np.zeros(3))


def test_band_step_is_exact_for_a_quadratic_field_in_a_uniform_flow(device):
    # Reference: for T_0(x) = a + b . x + x^T C x, dT/dt = alpha lap T - u . grad T with u uniform has the exact
    # solution T(x, t) = T_0(x - u t) + 2 alpha tr(C) t. The band's update T_i - dt u . g + dt^2/2 u^T H u +
    # dt alpha lap T (kernels.thermal_band.advance_band) is its Taylor series to the end for a quadratic, and the
    # least-squares fit is exact for quadratics, so every core point (its fit completed by ghosts and halo holding
    # the same field) must match to float32 rounding. Tolerance: the fit's round-off, 1e-6 of the field's range
    # (|T| <= 6.6 K here, ulp 4.8e-7 K; the normal matrix in fit units is O(1)) plus 2 ulp, 7.6e-6 K, against a median
    # increment of 0.017 K; measured 5.6e-7 K. A first-order scheme's error, u^2 dt^2 C ~ 1e-4 K, would fail by 13x.
    b = _layout(refinement=4.0)
    x = b.positions[:, 0] - 1.0e-3
    y = b.positions[:, 1] - 4.0e-4
    grad = np.array([1.5e3, -2.0e3])
    cxx, cxy, cyy = 2.0e6, -1.0e6, 3.0e6

    def field(px, py):
        return 1.0 + grad[0] * px + grad[1] * py + cxx * px * px + cxy * px * py + cyy * py * py

    u = np.array([0.5, -0.3])
    dt = 1.0e-5
    alpha = 1.0e-5  # large, so that the diffusion increment is of the convection's order
    table, counts = band_neighbors(b.positions, b.spacing, b.role)
    c = K.BandConstants()
    c.dim = 2
    c.diffusivity = alpha
    c.fit_ratio = FIT_RATIO
    m = b.count
    t0 = field(x, y)
    out = wp.zeros(m, dtype=float, device=device)
    wp.launch(
        K.advance_band,
        dim=m,
        inputs=[
            c,
            wp.array(b.positions.astype(np.float32), dtype=wp.vec3, device=device),
            wp.array(b.spacing.astype(np.float32), dtype=float, device=device),
            wp.array(b.role, dtype=wp.int8, device=device),
            wp.array(np.ones(m, np.int8), dtype=wp.int8, device=device),
            wp.array(np.tile(np.r_[u, 0.0], (m, 1)).astype(np.float32), dtype=wp.vec3, device=device),
            wp.array(t0.astype(np.float32), dtype=float, device=device),
            wp.array(table, dtype=wp.int32, device=device),
            wp.array(counts, dtype=wp.int32, device=device),
            dt,
        ],
        outputs=[out],
        device=device,
    )
    exact = field(x - u[0] * dt, y - u[1] * dt) + 2.0 * alpha * (cxx + cyy) * dt
    core = b.role == 0
    got = out.numpy().astype(np.float64)
    increment = np.abs(exact - t0)[core]
    assert np.median(increment) > 2.0e-3  # the step moves the points by much more than the tolerance
    error = np.abs(got - exact)[core]
    assert error.max() < 1.0e-6 * np.abs(t0).max() + 2.0 * 4.8e-7, (error.max(), np.abs(t0).max())
    # the halo and the ghosts are left as they were
    np.testing.assert_array_equal(got[~core], t0.astype(np.float32)[~core])


def test_band_resolves_a_boundary_layer_thinner_than_two_particle_spacings(device):
    # Reference: a still pool on a wall raised by 14 K at t = 0, the half space (Carslaw & Jaeger 1959, 2.4), at
    # t = 0.05 s, when the layer 2 sqrt(alpha t) = 0.18 mm is 1.8 l0 thick. Measured against the exact T at the
    # particles' own positions (the heat they would hold: sampled_ratio), so the particle sum's own quadrature error
    # (l0^2 / (12 delta^2) = 2.5 %) is not charged to either. The particles alone (mirror wall, the scene's) hold
    # 0.77 of it, off by 25 % of dT; the band at h_0 = l0 / 4 (the layer 7 rows thick): 1.010, 0.50 % of dT
    # (warp_mps.thermal_band.band_pool_conduction, docs/boiling.md). Tolerances: 3 % on the heat and 2 % of dT on
    # T, about twice the band's errors (h_0 / 2 and h_0 / 8: 1.004 / 1.009, 0.87 / 0.36 %: it converges in T, the
    # heat's 1 % is the overlap's and the explicit start's), and the particles' must stay 10x worse.
    alone = band_pool_conduction(1.0, device=device)
    band = band_pool_conduction(4.0, device=device)
    assert alone.sampled_ratio < 0.85 and alone.max_error > 0.15, alone
    assert abs(band.sampled_ratio - 1.0) < 0.03, band
    assert band.max_error < 0.02 and band.band_max_error < 0.02, band
    assert band.max_error < 0.1 * alone.max_error


def test_band_follows_the_particles_at_an_interface_and_keeps_them_near_it(device):
    # At a bubble the band's points within the sampling radius of a free-surface particle, and those in the void,
    # take the particles' temperature (kernels.thermal_band.prepare_band), and the particles whose fit reaches them
    # keep their own eq. 3 value: the phase-change rule at the interface sees its own conduction. In the scene's
    # first step: the band's inactive points are those near the placed bubble, and no free-surface particle is
    # overwritten.
    p = scene_params()
    scene = build_scene("nucleate_boiling", p, band_refinement=4.0)
    s = MPSSolver(scene, p, device=device)
    s.step()
    band: ThermalBand = s.thermal_band
    b = band.numpy()
    active = b["active"] == 1
    core = b["role"] == 0
    centre = np.array(scene.info["bubble_centre"])
    r = np.hypot(*(b["positions"][:, :2] - centre).T)
    radius = scene.options.bubble_radius
    assert np.all(~active[core & (r < radius)])  # in the void
    assert np.all(active[core & (r > radius + 4 * L0)])  # away from it
    coupled = band.coupled.numpy()
    surface = s.free_surface.numpy() != 0
    assert np.all(coupled[surface] == 0.0)
    x = s.global_positions()
    near = np.hypot(*(x[:, :2] - centre).T) < radius + L0
    assert np.all(coupled[near] == 0.0) and np.any(coupled != 0.0)


def test_band_keeps_to_the_maximum_principle_in_the_scenes_flow():
    # Reference: eq. 3 with convection makes no new extrema, so every temperature stays within [T_b, T_w] (the
    # interface's T_sat lies inside). Run: the scene's first 12.5 ms at the step size (courant 0.098) where an earlier
    # build of the band (the predictor's u*, unclamped fits, no Peclet bound, no limiter) grew a grid-scale wiggle at a
    # side wall, 15 K off its row by 12.5 ms on the CPU and -3000 C by 12 ms in a GPU run (docs/boiling.md, "Computing
    # points concentrated in the boundary layer"). The present band keeps to it with its side ends active as well,
    # with or without the limiter. Tolerance 0.01 K: float32 rounding of T ~ 380 K is 3e-5 K a step.
    from warp_mps.boiling_analysis import run_boiling

    p = scene_params(courant=0.098)
    scene = build_scene("nucleate_boiling", p, band_refinement=4.0)
    s = MPSSolver(scene, p, device="cpu")
    run_boiling(s, end_time=0.0125)
    t_b, t_w = scene.options.bulk_temperature, scene.options.wall_temperature
    band = s.thermal_band.numpy()
    t = band["temperature"][band["role"] != 2]
    assert t.min() > t_b - 0.01 and t.max() < t_w + 0.01, (t.min(), t.max())
    tp = s.thermal.numpy()[s.kinds.numpy() == 0]
    assert tp.min() > t_b - 0.01 and tp.max() < t_w + 0.01, (tp.min(), tp.max())
