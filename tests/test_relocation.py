"""MPS-MAFL relocation in the solver chain (paper section 3, Fig. 6; issue 7, item 3): Lagrangian step ->
relocation (Scene.relocation) -> MAFL convection of velocity (and temperature) -> relocated points."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSParams, MPSSolver, ParameterError, build_scene
from warp_mps.analysis import dam_break_front
from warp_mps.thermal import with_temperature


def _run(scene, params, device, end_time):
    solver = MPSSolver(scene, params, device=device)
    solver.advance_to(end_time)
    return solver


def test_lagrangian_relocation_leaves_the_dam_break_unchanged(device):
    # Zero relocation: the MAFL stage runs (relocation d = 0, convection, relocated points), and must be the
    # identity on every field: the dam-break state after 0.1 s (a/l0 = 10, ~120 steps, the front at Z ~ 1.6)
    # is bit-identical to the pure-MPS run's, and so is its front.
    p = MPSParams(particle_spacing=0.146 / 10)
    scene = build_scene("dam_break", p)
    plain = _run(scene, p, device, 0.1)
    mafl = _run(dataclasses.replace(scene, relocation="lagrangian"), p, device, 0.1)
    assert plain.mafl is None and mafl.mafl is not None
    assert mafl.step_index == plain.step_index
    a, b = plain.snapshot(), mafl.snapshot()
    for key in ("positions", "velocities", "pressure", "number_density"):
        np.testing.assert_array_equal(b[key], a[key], err_msg=key)
    front = dam_break_front(a["positions"], scene.kinds, p.particle_spacing)
    assert front == dam_break_front(b["positions"], scene.kinds, p.particle_spacing)
    assert front > 1.3 * scene.info["column_width"], front  # the collapse is under way: the check is not vacuous


def _still_water(device, relocation, end_time=1.0):
    # h/l0 = 10 tank; temperature declared with adiabatic walls and a uniform source, so T is carried (and, when
    # relocated, convected) too
    p = MPSParams(particle_spacing=0.02, heat_source=4.182e6)  # S / (rho C_p) = 1 K/s
    scene = build_scene("still_water", p, water_depth=0.2, tank_width=0.2, tank_height=0.25)
    scene = with_temperature(dataclasses.replace(scene, relocation=relocation), 300.0, conditions="adiabatic")
    solver = MPSSolver(scene, p, device=device)
    fluid = scene.kinds == 0
    speeds, pressures = [], []
    while solver.time < end_time - 1e-9:
        solver.advance_to(solver.time + 0.05)
        snap = solver.snapshot()
        speeds.append(float(np.linalg.norm(snap["velocities"][fluid], axis=1).mean()))
        if solver.time > 0.5 - 1e-9:
            pressures.append(snap["pressure"][fluid])
    return scene, solver, np.array(speeds), np.mean(pressures, axis=0)


def test_still_water_stays_still_under_eulerian_relocation(device):
    # Eulerian points ("relocating to the previous positions"): every fluid point is back on its initial lattice
    # site after every step, bit for bit. Reference: p = rho g (h - y), h = 0.2 m the initial depth (the points
    # cannot settle). The pressure averaged over 0.5-1 s fits it within 5 % in slope and 10 % at the bottom row
    # (the P = 0 surface condition sits at the surface particles, up to l0/2 = 5 % of rho g h off; measured 0.99
    # and 0.95). Stillness: the mean fluid speed stays below the pure-MPS run's of the same tank (its own
    # settling is the reference motion) and does not grow: the last 0.25 s within 10 % of 0.25-0.5 s. Measured:
    # 0.084 m/s against 0.132 m/s, and 0.086 -> 0.084 m/s. The surface row carries most of it (0.3-0.5 m/s: the
    # points cannot follow the surface; docs/mafl.md).
    scene, solver, speeds, pressure = _still_water(device, "eulerian")
    fluid = scene.kinds == 0
    np.testing.assert_array_equal(solver.snapshot()["positions"][fluid], scene.positions[fluid])
    y = scene.positions[fluid, 1]
    rho_g = solver.params.density * solver.params.gravity
    slope = -np.polyfit(y, pressure, 1)[0] / rho_g
    bottom_rows = y < 0.02
    bottom = pressure[bottom_rows].mean() / (rho_g * (0.2 - y[bottom_rows].mean()))
    assert abs(slope - 1.0) < 0.05, slope
    assert abs(bottom - 1.0) < 0.10, bottom
    _, _, lagrangian_speeds, _ = _still_water(device, None)
    assert speeds[-5:].mean() < lagrangian_speeds[-5:].mean(), (speeds[-5:].mean(), lagrangian_speeds[-5:].mean())
    assert speeds[-5:].mean() <= 1.1 * speeds[5:10].mean(), speeds
    # the temperature rode along: uniform source in an adiabatic tank, mean rise S t / (rho C_p) = 1 K/s * t; MAFL
    # is not conservative, but a uniform field stays uniform up to the fit's round-off (measured within 3.4e-4 K)
    t = solver.thermal.numpy()[fluid]
    np.testing.assert_allclose(t, 300.0 + solver.time, atol=1e-3)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"relocation": "shifting"}, "scene.relocation = 'shifting': allowed values are None, lagrangian, eulerian"),
        ({"mafl_grid_spacing": 1.5}, "mafl_grid_spacing + mafl_interpolation_radius = 5.1 l0 must be <= 4.3 l0"),
    ],
)
def test_bad_relocation_is_refused_before_any_kernel(monkeypatch, change, message):
    p = MPSParams(particle_spacing=0.02, **{k: v for k, v in change.items() if k != "relocation"})
    scene = dataclasses.replace(build_scene("still_water", p), relocation=change.get("relocation", "eulerian"))
    monkeypatch.setattr(wp, "launch", lambda *a, **k: (_ for _ in ()).throw(AssertionError("kernel launched")))
    with pytest.raises(ParameterError) as info:
        MPSSolver(scene, p, device="cpu")
    assert message in str(info.value), str(info.value)


def test_ale_relocation_goes_back_its_fraction(device):
    # "ale": d = theta (r^n - r_L). theta = 1 must be the Eulerian run bit for bit (30 steps), and after one step
    # from rest the ALE point sits at r_L + theta (r^0 - r_L), r_L the pure-MPS position (the first step's
    # Lagrangian stage is the same whatever the policy): theta = 0.5 halfway, to float32 round-off of the
    # 0.2 m tank (1e-7 m).
    p = MPSParams(particle_spacing=0.02)
    scene = build_scene("still_water", p, water_depth=0.2, tank_width=0.2, tank_height=0.25)
    fluid = scene.kinds == 0

    def run(relocation, params, steps):
        solver = MPSSolver(dataclasses.replace(scene, relocation=relocation), params, device=device)
        for _ in range(steps):
            solver.step(1e-3)
        return solver.snapshot()

    eul = run("eulerian", p, 30)
    full = run("ale", p.replace(relocation_fraction=1.0), 30)
    for key in ("positions", "velocities", "pressure"):
        np.testing.assert_array_equal(full[key], eul[key], err_msg=key)
    r_l = run(None, p, 1)["positions"][fluid]
    half = run("ale", p.replace(relocation_fraction=0.5), 1)["positions"][fluid]
    assert np.abs(r_l - scene.positions[fluid]).max() > 1e-6  # the points did move in the Lagrangian stage
    np.testing.assert_allclose(half, r_l + 0.5 * (scene.positions[fluid] - r_l), rtol=0, atol=1e-7)
