"""Energy equation (paper eq. 3, Laplacian model eq. 8): conduction against exact solutions, heat balance,
wall conditions, and the temperature field in the solver and its frames (issue 7, item 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSParams, MPSSolver, ParameterError, build_scene
from warp_mps.h5part import H5PartWriter, read_frame
from warp_mps.thermal import thermal_diffusivity, with_temperature
from warp_mps.thermal_validation import observed_orders, run_half_space, run_steady_plate


def test_half_space_conduction_converges_at_first_order(device):
    # Reference: T = T_w + (T_0 - T_w) erf(y / (2 sqrt(alpha t))), y from the wall surface (half a spacing below
    # the first fluid row). The wall and dummy particles all hold T_w, so the discrete Dirichlet condition
    # acts on a layer of particles, not on the surface: the effective boundary sits a fixed fraction of l0
    # below it (0.85 l0 fitted, docs/mafl.md), an O(l0) shift d of the erf profile, so the L2 error falls at
    # first order: e(y) = d |dT/dy| / dT = d / (sqrt(pi) L) exp(-y^2 / 4 L^2), whose RMS over the 6 L deep
    # column is 0.457 d / (sqrt(pi) L) = 0.258 (d / l0) / resolution. Measured 0.0516, 0.0261, 0.0131 at 4, 8, 16
    # points per diffusion length L (d = 0.80-0.85 l0); asserted: d < l0, and first order within 15 %.
    results = [run_half_space(r, device=device) for r in (4, 8, 16)]
    errors = [r.l2_error for r in results]
    orders = observed_orders(results)
    for r in results:
        assert r.l2_error < 0.258 / r.resolution, (r.resolution, r.l2_error)
    assert all(0.85 <= k <= 1.15 for k in orders), f"L2 errors {errors}, observed orders {orders}"


def test_mirrored_wall_temperature_cuts_the_half_space_error(device):
    # thermal_wall = "mirror": a fixed wall particle enters eq. 8 as 2 T_w - T_i (the paper's no-slip mirror
    # applied to T), which moves the effective Dirichlet layer from 0.83 l0 below the wall surface to within
    # 0.2 l0 of it. Measured L2 errors 7.8e-3 and 5.1e-3 at 4 and 8 points per L, against 5.2e-2 and 2.6e-2 with
    # "fixed" (2.8e-3 against 1.3e-2 at 16): asserted at least 3x smaller.
    for resolution in (4, 8):
        fixed = run_half_space(resolution, device=device)
        mirror = run_half_space(resolution, device=device, params=MPSParams(thermal_wall="mirror"))
        assert mirror.l2_error < fixed.l2_error / 3.0, (resolution, mirror.l2_error, fixed.l2_error)


def test_steady_plate_conduction_converges_at_second_order(device):
    # Reference: T = T_0 + dT sin(pi x / L) sinh(pi y / L) / sinh(pi), harmonic; walls hold it at their own
    # positions. Eq. 8 on a lattice is exact for quadratics (tests/test_operators.py), so its truncation error is
    # O(l0^2) (fourth derivatives), and the steady solution converges at second order. Measured orders 2.45 and
    # 2.22 (8 -> 16 -> 32 points per side): at least 1.8 asserted. Without the compensated float32 update
    # (kernels.thermal) the 32 run stalls at 1.1e-4 and the second order drops to 1.2.
    results = [run_steady_plate(r, device=device) for r in (8, 16, 32)]
    orders = observed_orders(results)
    errors = [r.l2_error for r in results]
    assert all(k >= 1.8 for k in orders), f"L2 errors {errors}, observed orders {orders}"
    assert results[-1].l2_error < 1e-4, errors


def _heated_tank(device, *, walls: str, source: float):
    # still water, h/l0 = 10, a linear initial temperature 290 -> 310 K over the depth
    p = MPSParams(particle_spacing=0.02, heat_source=source)
    scene = build_scene("still_water", p, water_depth=0.2, tank_width=0.2, tank_height=0.25)
    t0 = np.where(scene.kinds == 0, 290.0 + 100.0 * scene.positions[:, 1], 300.0)
    solver = MPSSolver(with_temperature(scene, t0, conditions=walls), p, device=device)
    return scene, solver


def test_adiabatic_tank_heat_balance_is_exact(device):
    # Eq. 3 summed over the fluid of an adiabatic tank: the pair terms (T_j - T_i) w_ij cancel in pairs
    # (w_ij = w_ji, the lists are symmetric), so the mean temperature rises by exactly S t / (rho C_p),
    # while the particles move (still water settling). Float32: pair cancellation leaves ~1e-7 of the
    # exchanged heat per step; 1e-4 of the rise is asserted.
    source = 2.0e6  # [W/m^3]
    scene, solver = _heated_tank(device, walls="adiabatic", source=source)
    fluid = scene.kinds == 0
    mean0 = float(solver.thermal.numpy()[fluid].astype(np.float64).mean())
    solver.advance_to(0.1)
    t = solver.thermal.numpy().astype(np.float64)
    rise = source * solver.time / (solver.params.density * solver.params.specific_heat)
    measured = t[fluid].mean() - mean0
    assert abs(measured - rise) <= 1e-4 * rise, f"mean rise {measured!r} K, exact S t / (rho C_p) = {rise!r} K"
    # adiabatic walls keep their value and the fluid stays inside the initial range plus the uniform rise
    np.testing.assert_array_equal(t[~fluid], 300.0)
    assert t[fluid].min() >= 290.0 and t[fluid].max() <= 310.0 + rise + 1e-3


def test_fixed_walls_draw_heat_with_the_right_sign(device):
    # Control of the test above: the same tank with walls fixed at 300 K and no source. The initial fluid mean
    # is 300 K too, but the bottom rows (290 K) sit against the bottom wall and the sides carry both signs: the
    # exchange is no longer zero; the fluid near the bottom must warm towards 300 K (maximum principle).
    scene, solver = _heated_tank(device, walls="fixed", source=0.0)
    fluid = scene.kinds == 0
    y = scene.positions[:, 1]
    bottom = fluid & (y < 0.02)
    before = solver.thermal.numpy()[bottom].mean()
    solver.advance_to(0.1)
    after = solver.thermal.numpy()[bottom].mean()
    assert before < after <= 300.0, (before, after)


def test_conduction_time_step_is_capped(device):
    # The explicit limit min(0.2 l0^2, lambda / (4 d)) / alpha (warp_mps.thermal) caps the adaptive step where
    # it binds (alpha = 1 m^2/s at l0 = 0.02 m: 8e-5 s < time_step_max = 1e-3 s), and a fixed step beyond it
    # is refused at set-up.
    p = MPSParams(particle_spacing=0.02, thermal_conductivity=1000.0, specific_heat=1.0)
    scene = build_scene("still_water", p, water_depth=0.2, tank_width=0.2, tank_height=0.25)
    solver = MPSSolver(with_temperature(scene, 300.0), p, device=device)
    limit = 0.2 * 0.02**2 / thermal_diffusivity(p)
    assert math.isclose(solver.thermal.time_step_limit, limit) and math.isclose(limit, 8e-5)
    assert math.isclose(solver.step().dt, limit)
    fixed = p.replace(fixed_time_step=9e-4)
    with pytest.raises(ParameterError, match="fixed_time_step = 0.0009: must be <= 8e-05 s"):
        MPSSolver(with_temperature(scene, 300.0), fixed, device=device)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"temperature": None}, "scene.temperature = None"),
        ({"temperature": "nan"}, "allowed range is (0, inf) K"),
        ({"temperature": -1.0}, "scene.temperature[0] = -1.0: allowed range is (0, inf) K"),
        ({"thermal_conditions": "fluid"}, "fluid must be 0 (free)"),
    ],
)
def test_bad_temperature_input_is_refused_before_any_kernel(monkeypatch, change, message):
    p = MPSParams(particle_spacing=0.02)
    scene = with_temperature(build_scene("still_water", p), 300.0)
    if "temperature" in change:
        value = change["temperature"]
        scene.temperature = None if value is None else np.full_like(scene.temperature, float(value))
    else:
        scene.thermal_conditions = np.ones(scene.particle_count, np.int8)  # fluid marked as a wall
    monkeypatch.setattr(wp, "launch", lambda *a, **k: (_ for _ in ()).throw(AssertionError("kernel launched")))
    with pytest.raises(ParameterError) as info:
        MPSSolver(scene, p, device="cpu")
    assert message in str(info.value), str(info.value)


def test_isothermal_scene_has_no_temperature(device, tmp_path):
    # Model only what a scene requires: the dam break allocates no temperature and its frames carry none;
    # a scene with temperature writes it to the H5Part frame (DESIGN.md output contract), in kelvin.
    p = MPSParams(particle_spacing=0.146 / 5)
    dam = MPSSolver(build_scene("dam_break", p), p, device=device)
    assert dam.thermal is None and "temperature" not in dam.snapshot()
    scene, solver = _heated_tank(device, walls="adiabatic", source=0.0)
    solver.step()
    with H5PartWriter(tmp_path / "t.h5", scene=solver.scene, params=solver.params, device=device) as w:
        w.write_frame(solver.snapshot(), time=solver.time, step=solver.step_index)
    frame = read_frame(tmp_path / "t.h5", 0)
    np.testing.assert_array_equal(frame["temperature"], solver.thermal.numpy())


def test_least_squares_laplacian_is_exact_for_quadratics_at_irregular_points(device):
    # Local refinement needs a Laplacian that holds where the spacing varies (eq. 8's lattice constants do
    # not): kernels.conduct_heat_least_squares takes 2 (c_xx + c_yy) of a weighted quadratic fit, exact for
    # quadratic fields on any point set. Jittered points whose spacing doubles across the cloud; T = 1 +
    # a x + b y + c x^2 + e xy + f y^2, lap = 2 (c + f). One step: (T' - T) / (alpha dt) = lap. Float32: T and
    # its increment are O(1) (no offset), the fit sums O(100) terms: 1e-3 relative.
    from warp_mps import lattice_constants
    from warp_mps.thermal import ThermalField
    from warp_mps.thermal_validation import static_neighbors

    rng = np.random.default_rng(3)
    rows = []
    y, h = 0.0, 0.5e-3
    while y < 0.03:
        x = np.arange(-0.015, 0.015, h)
        rows.append(np.stack([x, np.full_like(x, y), np.full(len(x), h)], axis=1))
        y += h
        h *= 1.05
    cloud = np.concatenate(rows)
    spacing = cloud[:, 2]
    points = np.zeros((len(cloud), 3))
    points[:, :2] = cloud[:, :2] + rng.uniform(-0.15, 0.15, (len(cloud), 2)) * spacing[:, None]
    u, v = points[:, 0] / 0.01, points[:, 1] / 0.01
    temperature = 1.0 + 0.3 * u - 0.2 * v + 0.5 * u * u - 0.4 * u * v + 0.8 * v * v
    lap = 2.0 * (0.5 + 0.8) / 0.01**2
    p = MPSParams(particle_spacing=0.5e-3)
    field = ThermalField(
        temperature.astype(np.float32),
        np.zeros(len(points), np.int8),
        params=p,
        lattice=lattice_constants(p),
        device=device,
        spacing=spacing,
    )
    radius = 2.1 * spacing.max()
    positions, neighbors, counts = static_neighbors(
        points, radius, 2, device, max_neighbors=int(4 * (radius / 0.5e-3) ** 2)
    )
    alpha = thermal_diffusivity(p)
    dt = 1e-3 / (alpha * lap)  # an increment of 1e-3
    field.conduct(positions, neighbors, counts, dt)
    measured = (field.numpy().astype(np.float64) - temperature.astype(np.float32)) / (alpha * dt)
    # interior: the fit circle (2.1 h) inside the cloud
    inside = (
        (np.abs(points[:, 0]) < 0.015 - 2.2 * spacing)
        & (points[:, 1] > 2.2 * spacing)
        & (points[:, 1] < 0.03 - 2.2 * spacing)
    )
    assert inside.sum() > 200
    np.testing.assert_allclose(measured[inside], lap, rtol=1e-3)


def test_refinement_near_the_heated_wall_beats_uniform_spacing(device):
    # Issue 7 item 5: 24 computing points over 6 L (half-space, exact erf), row spacing growing by a constant
    # ratio away from the heated wall against uniform rows, same count, least-squares Laplacian in both; error
    # weighted by the row spacings (warp_mps.thermal_validation.run_refined_half_space). With wall rows held at
    # T_w (the wall-particle model) the error is the O(h_wall) offset of the Dirichlet layer (first test of this
    # module), so refining the wall rows pays: measured 3.11e-2 uniform, 8.03e-3 at ratio 1.1 (h_wall 2.5 ->
    # 0.68 mm), below the 1.59e-2 of 48 uniform rows. With image walls (exact Dirichlet on the plane) the error
    # is spread over the profile and a mild ratio is best: 2.77e-4 uniform, 1.36e-4 at 1.02 (and 1.47e-3 at 1.1:
    # the far rows grow too coarse; docs/mafl.md). Asserted: 0.5 and 0.75 of the uniform errors.
    from warp_mps.thermal_validation import run_refined_half_space

    uniform = run_refined_half_space(device=device)
    refined = run_refined_half_space(stretch=1.1, device=device)
    assert refined.l2_error <= 0.5 * uniform.l2_error, (refined.l2_error, uniform.l2_error)
    uniform_image = run_refined_half_space(wall="image", device=device)
    refined_image = run_refined_half_space(wall="image", stretch=1.02, device=device)
    assert refined_image.l2_error <= 0.75 * uniform_image.l2_error, (refined_image.l2_error, uniform_image.l2_error)
    assert uniform_image.l2_error < 0.05 * uniform.l2_error  # the image wall removes the O(h) wall offset
