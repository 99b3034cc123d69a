"""The standing wave and the per-stage energy budget of issue 4 (warp_mps.energy_budget, tools/energy_budget.py)."""

import math

import numpy as np
import pytest

from warp_mps import MPSParams, MPSSolver
from warp_mps.energy_budget import (
    BudgetSolver,
    StandingWave,
    fit_damped_cosine,
    flat_surface_times,
    losses_per_period,
    standing_wave,
)

FLUID = 0


def test_budget_solver_steps_as_the_solver_and_its_stages_sum_to_the_energy_change(device):
    """BudgetSolver is the solver's own step (bit-identical state) and its bookkeeping closes exactly: the works of
    the stages plus the potential energy changes equal E^{n+1} - E^n; the works at the mean velocity and the
    sequential kinetic energy changes both sum to dKE; the modal works to the mode's dKE; gravity's work plus the
    update's dPE is the telescoping m g dt sum (v^{n+1} - v^n)_y / 2 of symplectic Euler. Exact algebra in float64
    of float32 states: tolerances are float64 round-off of sums of ~1e3 terms of at most the energies' size (the
    telescoping identity: the float32 rounding of the position update)."""
    p = MPSParams(particle_spacing=0.15 / 10)
    scene, wave = standing_wave(p, amplitude=0.05)
    reference = MPSSolver(scene, p, device=device)
    solver = BudgetSolver(scene, p, device=device, mode=scene.velocities.astype(np.float64))
    fluid = scene.kinds == FLUID
    m, g = solver.mass, p.gravity
    energies = [solver.energies()]
    for _ in range(60):
        dt = reference.next_time_step()
        reference.step(dt)
        u0 = solver.velocities.numpy()[fluid].astype(np.float64)
        solver.step(dt)
        u1 = solver.velocities.numpy()[fluid].astype(np.float64)
        energies.append(solver.energies())
        rec = solver.last
        scale = max(abs(v) for v in rec.values()) + 1e-30
        stages = rec["W_viscosity"] + rec["W_collision"] + rec["W_pressure"] + rec["W_shift"] + rec["time_integration"]
        assert stages + rec["dPE_shift"] == pytest.approx(rec["dE"], abs=1e-12 * scale)
        works = sum(rec[f"W_{s}"] for s in ("viscosity", "gravity", "collision", "pressure", "shift"))
        assert works == pytest.approx(rec["dKE"], abs=1e-12 * scale)
        sequence = sum(rec[f"seq_{s}"] for s in ("viscosity", "gravity", "collision", "pressure", "shift"))
        assert sequence == pytest.approx(rec["dKE"], abs=1e-12 * scale)
        parts = rec["W_pressure_gradient"] + rec["W_pressure_clamp"] + rec["W_pressure_minimum"]
        assert parts == pytest.approx(rec["W_pressure"], abs=1e-12 * scale)
        assert rec["W_pressure_surface"] + rec["W_pressure_interior"] == pytest.approx(
            rec["W_pressure"], abs=1e-12 * scale
        )
        modal = sum(rec[f"M_{s}"] for s in ("viscosity", "gravity", "collision", "pressure", "shift"))
        assert modal == pytest.approx(rec["dKE_mode"], abs=1e-12 * scale)
        # r^{n+1} = (r^n + dt u*) + dt u' in float32: two roundings of at most half an ulp of y per particle
        telescoping = m * g * dt * float((u1[:, 1] - u0[:, 1]).sum()) / 2.0
        y = solver.positions.numpy()[fluid, 1]
        rounding = m * g * float(np.spacing(np.abs(y)).astype(np.float64).sum())
        assert rec["time_integration"] == pytest.approx(telescoping, abs=rounding)
    for key in ("positions", "velocities", "pressure", "free_surface"):
        assert np.array_equal(solver.snapshot()[key], reference.snapshot()[key]), key
    # the sums over the run against the energies themselves
    e0, e1 = energies[0], energies[-1]
    total = solver.totals
    assert total["dKE"] == pytest.approx(e1["KE"] - e0["KE"], rel=1e-9, abs=1e-12)
    assert total["dPE"] == pytest.approx(e1["PE"] - e0["PE"], rel=1e-9, abs=1e-9)
    assert total["dKE_mode"] == pytest.approx(e1["KE_mode"] - e0["KE_mode"], rel=1e-9, abs=1e-12)
    # the initial field is the mode: A = 1 and its kinetic energy is linear theory's E (to the lattice's
    # quadrature of cosh^2 + sinh^2 over the cells, within 1 %)
    assert e0["A"] == pytest.approx(1.0, abs=1e-6)
    assert e0["KE_mode"] == pytest.approx(wave.energy(p.density), rel=0.01)


def test_losses_per_period_of_a_damped_oscillator():
    """A damped oscillator x'' + 2 gamma x' + w^2 x = 0 sampled like the budget: the damping force's work between
    the flat-surface times (V at its peaks) over the time integral of the energy is -2 gamma T per period to
    O(gamma / w); the restoring force's is zero to the same order (the peaks of V sit at x = 0 only for gamma = 0:
    there x = -gamma / w^2, a potential energy (gamma / w)^2 of E)."""
    w, gamma = 10.0, 0.3
    wd = math.sqrt(w * w - gamma * gamma)
    t = np.linspace(0.0, 5 * 2 * math.pi / wd, 200001)
    v = np.exp(-gamma * t) * np.cos(wd * t)
    x = np.exp(-gamma * t) * (wd * np.sin(wd * t) - gamma * np.cos(wd * t)) / (w * w)  # x' = v, x -> 0
    dt = np.diff(t)
    vm = 0.5 * (v[1:] + v[:-1])
    xm = 0.5 * (x[1:] + x[:-1])
    damping = np.concatenate([[0.0], np.cumsum(-2 * gamma * vm * vm * dt)])
    restoring = np.concatenate([[0.0], np.cumsum(-w * w * xm * vm * dt)])
    fit = {"amplitude": 1.0, "gamma": gamma, "omega": wd, "phase": 0.0}
    flat = flat_surface_times(fit, t[-1])
    assert len(flat) == 11  # t = 0, T/2, ..., 5 T

    def energy(s):
        return 0.5 * np.exp(-2 * gamma * s)

    T = 2 * math.pi / wd
    expected = -2 * gamma * T
    assert losses_per_period(t, damping, flat, energy, T) == pytest.approx(expected, abs=3 * gamma / w)
    assert abs(losses_per_period(t, restoring, flat, energy, T)) < 3 * gamma / w


def test_standing_wave_frequency_against_linear_theory():
    """Mode 1 of the tank at h/l0 = 15 against omega^2 = g k tanh(k h), k = pi / L (Lamb 1932, art. 257).

    Tolerance: the MPS tank's boundaries are known to half a spacing each (an end wall's surface lies between the
    last fluid column and the wall particles; P = 0 holds at the centres of the flagged surface layer, l0 / 2 below
    the lattice's top), so L within +-l0 and h within +-l0/2: omega(L + l0, h - l0/2) / omega(L, h) - 1 = -2.5 %,
    omega(L - l0, h + l0/2) / omega(L, h) - 1 = +2.5 %. Plus three standard errors of the fit. The decay is
    asserted only as a damping (gamma > 0): its size is the numerical damping this budget measures (docs)."""
    res, periods = 15, 3.0
    p = MPSParams(particle_spacing=0.15 / res)
    scene, wave = standing_wave(p, amplitude=0.05)
    solver = BudgetSolver(scene, p, device="cpu", mode=scene.velocities.astype(np.float64))
    t, a = [0.0], [1.0]
    while solver.time < periods * wave.period:
        solver.step()
        t.append(solver.time)
        a.append(solver.mode_amplitude)
    fit = fit_damped_cosine(np.array(t), np.array(a), wave.omega)
    l0 = p.particle_spacing
    low = StandingWave(wave.length + l0, wave.depth - 0.5 * l0, wave.amplitude, p.gravity).omega
    high = StandingWave(wave.length - l0, wave.depth + 0.5 * l0, wave.amplitude, p.gravity).omega
    assert low < wave.omega < high
    tolerance = max(wave.omega - low, high - wave.omega) + 3 * fit["omega_err"]
    assert abs(fit["omega"] - wave.omega) < tolerance, (fit, wave.omega, tolerance)
    assert fit["gamma"] > 0.0


def test_standing_wave_viscous_decay_against_a_quadrature_of_the_stokes_layers():
    """gamma of the bed and end-wall Stokes layers (closed form) against D / (2 E) with D the time-mean dissipation
    (rho / 2) U^2 sqrt(nu omega / 2) per unit area integrated numerically along the bed and both end walls, U the
    tangential velocity amplitude of the mode's own field (StandingWave.velocity): the trapezoid rule on 20001 points
    is exact to ~1e-8 relative for these smooth integrands."""
    from warp_mps.energy_budget import standing_wave_viscous_decay

    nu = 1.0e-6
    for length, depth in ((0.3, 0.15), (0.6, 0.1)):
        wave = StandingWave(length, depth, 0.01, 9.81)
        layer = 0.5 * math.sqrt(nu * wave.omega / 2.0)
        x = np.linspace(0.0, length, 20001)
        y = np.linspace(0.0, depth, 20001)
        bed = wave.velocity(x, np.zeros_like(x))[:, 0]  # u along the bed
        left = wave.velocity(np.zeros_like(y), y)[:, 1]  # v along the end walls
        right = wave.velocity(np.full_like(y, length), y)[:, 1]
        dissipation = layer * (np.trapezoid(bed**2, x) + np.trapezoid(left**2, y) + np.trapezoid(right**2, y))
        rates = standing_wave_viscous_decay(wave, nu)
        assert rates["walls"] == pytest.approx(dissipation / (2.0 * wave.energy(1.0)), rel=1e-6)
        assert rates["interior"] == pytest.approx(2.0 * nu * wave.wavenumber**2, rel=1e-12)
