"""Physics of the whole step: dam break against Martin & Moyce (1952), still water against rho g (h - y),
conservation. Fast cases run at coarse resolution; the bounds of docs/validation.md are `-m slow`."""

from pathlib import Path

import numpy as np
import pytest

from warp_mps import validation
from warp_mps.validation import run_still_water

ASSETS = str(Path(__file__).resolve().parent.parent / "assets")


def run_dam_break(resolution, **kw):
    return validation.run_dam_break(resolution, assets=ASSETS, **kw)


def test_dam_break_coarse_conserves_and_runs_ahead(device):
    # a/l0 = 10 (200 fluid particles), T <= 3.2: every fluid particle kept and inside the tank; the
    # interior number density stays within 2 % of n0 (incompressibility, eq. 10). MPS codes lead the
    # experiment (the paper, Fig. 9); an RMS of Z - Z_exp above 0.5 (a front 25 % off) would be a broken
    # step, not the known lead, and the front must advance (Z > 3 by T = 3).
    r = run_dam_break(10, device=device)
    assert r.fluid_count[0] == r.fluid_count[1] == 200
    assert r.outside == 0
    assert r.max_n_deviation < 0.02, r.max_n_deviation
    assert r.front["rms"] < 0.5, r.front
    assert np.interp(3.0, r.T, r.Z) > 3.0


def test_still_water_coarse_is_hydrostatic(device):
    # h/l0 = 10, 0.5 s settle + 0.5 s average. Reference: p = rho g (h - y). At 10 particles over the depth
    # the surface layer (P = 0 at the particle centres, not at h) shifts pressure by up to l0/2 of head, 5 %
    # of rho g h: slope and bottom pressure within 10 % here; the 5 % bound is asserted at h/l0 = 20 (slow).
    r = run_still_water(10, device=device, settle_time=0.5, average_time=0.5)
    assert r.fluid_count[0] == r.fluid_count[1]
    assert abs(r.slope_ratio - 1.0) < 0.10, r.slope_ratio
    assert abs(r.bottom_ratio - 1.0) < 0.10, r.bottom_ratio
    assert abs(r.mean_n_ratio - 1.0) < 0.02, r.mean_n_ratio


@pytest.mark.slow
@pytest.mark.parametrize("resolution", [20, 40])
def test_dam_break_front_against_martin_moyce(resolution):
    # Issue bound: RMS of Z - Z_exp over T <= 3 at most 0.30 (four published MPS codes: 0.22-0.31).
    r = run_dam_break(resolution, device="cpu")
    assert r.front["rms"] <= 0.30, r.front
    assert r.fluid_count[0] == r.fluid_count[1]
    assert r.outside == 0
    assert r.max_n_deviation < 0.02


@pytest.mark.slow
def test_dam_break_fronts_converge():
    # Successive resolutions: the front difference between a/l0 = 20 and 40 is smaller than between 10 and 20.
    fronts = {res: run_dam_break(res, device="cpu") for res in (10, 20, 40)}
    T = np.linspace(0.0, 3.0, 61)
    z = {res: np.interp(T, r.T, r.Z) for res, r in fronts.items()}
    d1 = np.sqrt(np.mean((z[20] - z[10]) ** 2))
    d2 = np.sqrt(np.mean((z[40] - z[20]) ** 2))
    assert d2 < d1, (d1, d2)


@pytest.mark.slow
def test_still_water_hydrostatic_within_five_percent():
    # Issue bound at h/l0 = 20: slope and bottom pressure of the time-averaged pressure within 5 %.
    r = run_still_water(20, device="cpu")
    assert abs(r.slope_ratio - 1.0) < 0.05, r.slope_ratio
    assert abs(r.bottom_ratio - 1.0) < 0.05, r.bottom_ratio
    assert abs(r.mean_n_ratio - 1.0) < 0.02


def test_dam_break_3d_short_run_conserves(device):
    # 3D, a/l0 = 4 (4 x 8 x 2 fluid), 60 steps of the collapse: every particle kept, finite, inside, and the
    # interior number density within 2 % of n0 (eq. 10 holds the density in 3D with the 3D n0, lambda).
    from warp_mps import MPSParams, MPSSolver, build_scene

    p = MPSParams(dim=3, particle_spacing=0.146 / 4)
    scene = build_scene("dam_break", p, depth=0.073)
    solver = MPSSolver(scene, p, device=device)
    for _ in range(60):
        stats = solver.step()
    snap = solver.snapshot()
    fluid = scene.kinds == 0
    assert fluid.sum() == 64
    assert np.isfinite(snap["positions"]).all() and np.isfinite(snap["pressure"]).all()
    assert stats.cg_converged
    interior = fluid & (snap["free_surface"] == 0)
    n_ratio = snap["number_density"][interior].mean() / solver.lattice.n0_number_density
    assert abs(n_ratio - 1.0) < 0.02, n_ratio
    # the column has started to collapse: its top has dropped and its front advanced
    x = snap["positions"][fluid]
    assert x[:, 1].max() < 0.292 - 0.5 * p.particle_spacing
    assert x[:, 0].max() > 0.146 - 0.5 * p.particle_spacing


@pytest.mark.slow
def test_still_water_3d_hydrostatic():
    # 3D tank 0.1 x 0.1 x 0.1 m of water, h/l0 = 8 (512 fluid): slope and bottom pressure within 5 %.
    r = run_still_water(8, device="cpu", settle_time=0.5, average_time=0.5, dim=3, width=0.1, depth=0.1)
    assert abs(r.slope_ratio - 1.0) < 0.05, r.slope_ratio
    assert abs(r.bottom_ratio - 1.0) < 0.05, r.bottom_ratio
    assert r.fluid_count[0] == r.fluid_count[1]


@pytest.mark.slow
def test_dam_break_3d_front():
    # 3D column a x 2a x a at a/l0 = 6: the same Martin & Moyce bound as 2D (the flow is 2D in the mean).
    r = run_dam_break(6, device="cpu", dim=3)
    assert r.front["rms"] <= 0.30, r.front
    assert r.fluid_count[0] == r.fluid_count[1]
    assert r.outside == 0
