"""Phase change at the free surface (issue 9, item 4): the 1D Stefan problem (planar evaporation front) against
its exact similarity solution, the energy balance latent + sensible, condensation."""

from __future__ import annotations

import math

import numpy as np
import pytest
import warp as wp
from scipy.special import erfc

from warp_mps import MPSSolver, ParameterError
from warp_mps.phase_change import StefanOptions, run_stefan, stefan_column, stefan_lambda, stefan_params

wp.config.log_level = wp.LOG_WARNING


def test_stefan_lambda_solves_the_transcendental_equation():
    # sqrt(pi) lambda exp(lambda^2) erfc(lambda) = St (Carslaw & Jaeger 1959, 11.2; derived in stefan_lambda);
    # small St: lambda = St / sqrt(pi) (1 + O(St)); St -> 1: lambda -> inf.
    for st in (1e-3, 0.1, 0.5, 0.747, 0.95):
        lam = stefan_lambda(st)
        assert abs(math.sqrt(math.pi) * lam * math.exp(lam * lam) * erfc(lam) - st) < 1e-10 * st, (st, lam)
    assert abs(stefan_lambda(1e-4) * math.sqrt(math.pi) / 1e-4 - 1.0) < 1e-3
    assert stefan_lambda(0.99) > 5.0
    with pytest.raises(ParameterError, match="superheat"):
        stefan_column(stefan_params(), StefanOptions(superheat=600.0))  # St = 1.12


@pytest.fixture(scope="module")
def stefan_run():
    """St = 0.747 (400 K superheat), l0 = 0.1 mm, r_e = 4 l0, 4 x 100 particles, 15 s: the front moves ~30 l0."""
    p = stefan_params()
    return run_stefan(p, StefanOptions(height=100 * p.particle_spacing, superheat=400.0), end_time=15.0, samples=30)


def test_stefan_energy_balance_closes(stefan_run):
    # Sensible heat the liquid gave up = latent heat of the evaporated particles + the partial accumulators.
    # Closed by construction (eq. 8's pair terms are antisymmetric; the interface rule moves the excess of
    # T_sat into E_i), so what is left is float32 round-off of ~1e3 steps (6e-8 each): bound 1e-4, against the
    # issue's 1 %. Measured 9e-8 (tools/stefan_problem.py).
    err = np.abs(stefan_run.energy_error).max()
    assert err < 1e-4, f"max |latent - sensible| / sensible = {err:.3g}"


def test_stefan_front_follows_the_similarity_solution(stefan_run):
    # Exact: s = 2 lambda sqrt(alpha t). The discrete front (evaporated depth from the latent heat taken) lags by a
    # constant: the liquid within r_e of the interface has a truncated eq. 8 neighbourhood (no vapour particles),
    # fewer pairs cross a plane there, so that layer conducts less (a contact resistance of thickness < r_e).
    # Measured lag 2.45-2.77 l0 over the second half (0.7 l0 at r_e = 2.1 l0, 1.7 l0 at 3.1 l0: it scales with
    # r_e). Bounds: growth rate ds/d sqrt(t) over the second half within 5 % of 2 lambda sqrt(alpha) (measured
    # -2.9 %, the lag's slow growth as the layer thins relative to sqrt(alpha t)); lag in (0, r_e) at all times.
    r = stefan_run
    l0 = r.spacing
    half = r.times >= 0.5 * r.times[-1]
    slope = np.polyfit(np.sqrt(r.times[half]), r.front_energy[half], 1)[0]
    exact = 2.0 * r.stefan_lambda * math.sqrt(r.diffusivity)
    assert abs(slope / exact - 1.0) < 0.05, f"ds/d sqrt(t) = {slope:.4g}, exact {exact:.4g}"
    lag = (r.exact_front - r.front_energy) / l0
    assert np.all((lag > 0.0) & (lag < 4.0)), f"lag / l0 = {np.round(lag, 2)}"
    assert r.exact_front[-1] > 25 * l0  # the front moved many spacings
    # the quantised front (whole rows) is the energy front less the accumulators of the interface rows: the
    # partly evaporated row (< 1 row) and the sensible heat a row dumps when it becomes interface (< St rows)
    rows = (r.front_energy - r.front_rows) / l0
    st = 0.747
    assert np.all((rows >= 0.0) & (rows < 1.0 + st)), np.round(rows, 3)


def test_interface_mirror_removes_the_contact_resistance(stefan_run, device):
    # interface_thermal_mirror (issue 9, session 10): the vapour side's missing pairs within r_e of the interface
    # enter eq. 3 as 2 T_sat - T_i, their heat going to the nearest interface particle. Without it the lag scales
    # with r_e (2.45-2.77 / 1.54-1.75 / 0.65-0.79 l0 at r_e = 4 / 3.1 / 2.1 l0 over the second half); with it the
    # lag is 0.98-1.15 / 0.76-0.94 / 0.62-0.75 l0, about r_e = 2.1 l0's whatever r_e (what is left is the rows' own
    # offset: the interface row at T_sat holds the Dirichlet value half a spacing inside the liquid; docs/boiling.md,
    # "The interface's conduction"). Bounds at r_e = 4 l0: the lag below 1.5 l0 over the second half, at least
    # 1.2 l0 less than without, the growth rate within 2.5 % (measured -1.5 %, without -2.9 %), and the heat still
    # conserved (the mirror heat moves from the liquid to the interface row): the same 1e-4 bound as above. On every
    # device (the mirror's gather kernels), against the CPU run without it.
    p = stefan_params(interface_thermal_mirror=True)
    options = StefanOptions(height=100 * p.particle_spacing, superheat=400.0)
    r = run_stefan(p, options, end_time=15.0, samples=30, device=device)
    l0 = r.spacing
    half = r.times >= 0.5 * r.times[-1]
    lag = (r.exact_front - r.front_energy) / l0
    lag_without = (stefan_run.exact_front - stefan_run.front_energy) / l0
    assert lag[half].max() < 1.5, np.round(lag, 2)
    assert lag_without[half].min() - lag[half].max() > 1.2, (np.round(lag, 2), np.round(lag_without, 2))
    slope = np.polyfit(np.sqrt(r.times[half]), r.front_energy[half], 1)[0]
    assert abs(slope / (2.0 * r.stefan_lambda * math.sqrt(r.diffusivity)) - 1.0) < 0.025
    assert np.abs(r.energy_error).max() < 1e-4


def test_stefan_temperature_profile(stefan_run):
    # Against the exact profile moved by the measured lag (same front position): the discrete profile is steeper
    # only where the resistance layer is; bound 15 % of the superheat (measured 9.3 %), and within 1 % beyond
    # 3 sqrt(alpha t) of the front, where eq. 8 on the full lattice is second-order accurate.
    from warp_mps.phase_change import stefan_temperature

    r = stefan_run
    lag = r.exact_front[-1] - r.front_energy[-1]
    t_sat, superheat = 373.15, 400.0
    shifted = stefan_temperature(r.depth + lag, r.times[-1], r.stefan_lambda, r.diffusivity, t_sat + superheat, t_sat)
    dev = np.abs(r.temperature - shifted) / superheat
    assert dev.max() < 0.15, f"max |T - T_exact(x + lag)| / superheat = {dev.max():.4f}"
    far = r.depth > r.front_energy[-1] + 3.0 * math.sqrt(r.diffusivity * r.times[-1])
    assert far.sum() > 20 and dev[far].max() < 0.01, dev[far].max()


def test_condensation_takes_heat_from_the_vapour():
    # Subcooled liquid (T_sat - 20 K) under vapour at T_sat: heat flows from the interface into the liquid, so the
    # accumulators go negative (condensed mass, -E / h_fg), no particle evaporates, and the balance still closes
    # (the liquid's sensible heat rises by what the interface gave, bound 1e-4 as above).
    p = stefan_params()
    scene = stefan_column(p, StefanOptions(height=40 * p.particle_spacing, superheat=20.0))
    scene.temperature[:] = p.saturation_temperature - 20.0
    solver = MPSSolver(scene, p, device="cpu")
    solver.advance_to(2.0)
    eb = solver.phase_change.energy_balance(solver)
    assert eb["evaporated"] == 0
    assert eb["latent"] < 0 and eb["sensible"] < 0
    assert abs(eb["relative_error"]) < 1e-4, eb
    # Reference: a half space whose surface is raised by dT at t = 0 takes Q = 2 k dT sqrt(t / (pi alpha)) per unit
    # area (Carslaw & Jaeger 1959, 2.5). The interface row sits at the surface, so the discrete heat is less by the
    # resistance layer of test_stefan_front_follows_the_similarity_solution: bound (0.6, 1.0] (measured 0.953).
    alpha = p.thermal_conductivity / (p.density * p.specific_heat)
    exact = 2.0 * p.thermal_conductivity * 20.0 * math.sqrt(solver.time / (math.pi * alpha))
    taken = -eb["latent"] / (scene.info["columns"] * p.particle_spacing)
    assert 0.6 < taken / exact <= 1.0, f"heat taken / exact = {taken / exact:.4f}"


def test_phase_change_needs_temperature():
    import dataclasses

    p = stefan_params()
    scene = stefan_column(p, StefanOptions(height=20 * p.particle_spacing))
    bad = dataclasses.replace(scene, physics=frozenset({"phase_change"}))
    with pytest.raises(ParameterError, match="temperature"):
        MPSSolver(bad, p, device="cpu")


def test_evaporated_particles_leave_the_frames_with_ids_stable(tmp_path):
    # An evaporated particle is parked (kind 3): snapshots and H5Part frames hold the others only, with their ids
    # (DESIGN.md output contract; the frame length varies as for the inflow's slots).
    from warp_mps.h5part import H5PartWriter, read_frame

    p = stefan_params()
    scene = stefan_column(p, StefanOptions(height=20 * p.particle_spacing, superheat=400.0))
    solver = MPSSolver(scene, p, device="cpu")
    first = solver.snapshot()
    solver.advance_to(1.0)
    snap = solver.snapshot()
    gone = solver.phase_change.evaporated_count
    assert gone >= 4 * scene.info["columns"]  # several rows (measured front ~7 l0 at 1 s)
    assert len(snap["ids"]) == len(first["ids"]) - gone and 3 not in snap["kinds"]
    assert set(snap["ids"]) < set(first["ids"])
    left = set(first["ids"][first["kinds"] == 0]) - set(snap["ids"])
    top = first["positions"][np.isin(first["ids"], list(left)), 1]
    assert top.min() > first["positions"][first["kinds"] == 0, 1].max() - gone / scene.info["columns"] * 1.01e-4
    with H5PartWriter(tmp_path / "f.h5", scene=scene, params=p, device="cpu") as w:
        w.write_frame(snap, time=solver.time, step=solver.step_index)
    frame = read_frame(tmp_path / "f.h5", 0)
    assert len(frame["id"]) == len(snap["ids"]) and np.isfinite(frame["temperature"]).all()
