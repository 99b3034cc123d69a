"""Inflow and outflow (issue 7, item 4): plane Poiseuille flow in a channel with particles created at the inlet
and removed at the outlet on arrays of fixed capacity, ids stable."""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp

from warp_mps import PRESETS, MPSParams, MPSSolver, ParameterError, build_scene
from warp_mps.inflow import poiseuille_profile

L0 = 0.001  # H = 10 l0
U = 0.05  # mean velocity [m/s]; nu = 1e-4 m^2/s: Re = U H / nu = 5


@pytest.fixture(scope="module")
def channel_run():
    """1 s of the channel (x 0..60 mm, outlet zone to 65 mm), frames every 4 ms from 0.2 s on."""
    p = MPSParams(**PRESETS["textbook"], particle_spacing=L0, kinematic_viscosity=1e-4, no_slip_wall="linear")
    scene = build_scene("channel", p, mean_velocity=U)
    solver = MPSSolver(scene, p, device="cpu")
    pointers = (solver.positions.ptr, solver.kinds.ptr, solver.velocities.ptr)
    frames = []
    while solver.time < 1.0 - 1e-9:
        solver.step()
        if solver.time > 0.2 and solver.step_index % 2 == 0:
            frames.append(solver.snapshot())
    assert pointers == (solver.positions.ptr, solver.kinds.ptr, solver.velocities.ptr)  # never reallocated
    return scene, solver, frames


def test_poiseuille_profile_within_two_percent(channel_run):
    # Reference: u(y) = 6 U y (H - y) / H^2, walls at y = 0 and H (the wall surfaces, half a spacing beyond the
    # first and last fluid rows). Prescribed at the inlet; measured between 3 H and 5 H downstream, every row
    # averaged over 0.2-1 s (the MPS velocity noise is ~10 % per particle). Issue bound: 2 % of u_max.
    # Measured 1.53 % (the rows next to the walls 8 % fast: the no-slip extrapolation of Morris et al.
    # (no_slip_wall = "linear") is exact for a linear profile only; with the paper's mirror wall the same run
    # misses by 4.1-4.3 %, the wall rows 21 % fast; tools/channel_poiseuille.py).
    scene, solver, frames = channel_run
    height = scene.info["height"]
    rows = scene.info["rows"]
    total, count = np.zeros(rows), np.zeros(rows)
    for f in frames:
        x, v = f["positions"], f["velocities"]
        m = (f["kinds"] == 0) & (x[:, 0] > 0.03) & (x[:, 0] < 0.05)
        r = np.clip(np.round(x[m, 1] / L0 - 0.5).astype(int), 0, rows - 1)
        np.add.at(total, r, v[m, 0])
        np.add.at(count, r, 1)
    measured = total / count
    exact = poiseuille_profile((np.arange(rows) + 0.5) * L0, height, U)
    error = np.abs(measured - exact).max() / exact.max()
    assert error < 0.02, f"max |u - u_exact| / u_max = {error:.4f}; rows / exact: {np.round(measured / exact, 3)}"


def test_mass_flux_in_equals_flux_out(channel_run):
    # Mass flux in: the buffer's prescribed rows, sum_k u_k l0 per unit depth (scene.info["inflow_flux"]). Out:
    # at the outlet plane region (x = 50-55 mm, upstream of the open end), sum over the particles of a 5 l0 slab of
    # u_x l0^2 / (5 l0), averaged over 0.2-1 s. Issue bound 1 %; measured 0.07 % (0.09 % at x = 10 mm).
    scene, solver, frames = channel_run
    inflow = scene.info["inflow_flux"]
    for station in (0.01, 0.03, 0.0525):
        flux = []
        for f in frames:
            x, v = f["positions"], f["velocities"]
            m = (f["kinds"] == 0) & (np.abs(x[:, 0] - station) < 2.5 * L0)
            flux.append(v[m, 0].sum() * L0 * L0 / (5 * L0))
        ratio = np.mean(flux) / inflow
        assert abs(ratio - 1.0) < 0.01, f"flux at x = {station} m / inflow = {ratio:.4f}"


def test_particles_are_created_and_removed_with_stable_ids(channel_run):
    # The run created and removed ~U t / l0 = 50 columns of 10 particles on its fixed capacity; ids are unique,
    # new ones only grow, and a particle keeps its id while it lives: between two successive frames (4 ms) a
    # particle with the same id moved by at most max|u| dt_frame (0.075 m/s x 4 ms = 0.3 l0) plus noise (l0/2).
    scene, solver, frames = channel_run
    first, last = frames[0], frames[-1]
    assert last["ids"].max() - scene.particle_count > 300, last["ids"].max()
    for f in (first, last):
        assert len(np.unique(f["ids"])) == len(f["ids"])
    fluid_first = first["ids"][first["kinds"] == 0]
    fluid_last = last["ids"][last["kinds"] == 0]
    assert abs(len(fluid_last) - len(fluid_first)) <= scene.info["rows"]  # steady: one column at most
    gone = np.setdiff1d(fluid_first, last["ids"])
    assert len(gone) > 300  # removed at the outlet (and their slots reused by new ids)
    for a, b in zip(frames[:-1:10], frames[1::10], strict=True):
        common, ia, ib = np.intersect1d(a["ids"], b["ids"], return_indices=True)
        moved = np.linalg.norm(b["positions"][ib] - a["positions"][ia], axis=1)
        buffer = (a["kinds"][ia] != 0) | (b["kinds"][ib] != 0)  # buffer particles jump back by the buffer length
        assert moved[~buffer].max() < 0.8 * L0, moved[~buffer].max()
    assert solver.particle_count == scene.particle_count + scene.inflow.capacity


def test_unsupported_combinations_are_refused():
    p = MPSParams(particle_spacing=0.02, no_slip_wall="linear")
    with pytest.raises(ParameterError, match="no_slip_wall = 'linear': needs scene.wall_depth"):
        MPSSolver(build_scene("still_water", p), p, device="cpu")
    from warp_mps.thermal import with_temperature

    p = MPSParams(particle_spacing=L0)
    with pytest.raises(ParameterError, match="scene.inflow with 'temperature': not supported yet"):
        MPSSolver(with_temperature(build_scene("channel", p), 300.0), p, device="cpu")
    wp.synchronize()


def test_channel_frames_hold_the_active_particles(tmp_path):
    # DESIGN.md output contract: kind 0/1/2 only (free slots are not particles), unique int64 ids, one length per
    # frame (it may change between frames); the USD stage's fluid points follow the same set.
    from warp_mps.h5part import frame_count, read_frame
    from warp_mps.outputs import FrameOutputs

    p = MPSParams(particle_spacing=L0, kinematic_viscosity=1e-4, no_slip_wall="linear")
    solver = MPSSolver(build_scene("channel", p, mean_velocity=U), p, device="cpu")
    out = FrameOutputs(solver, fps=100.0, h5=str(tmp_path / "c.h5"), usd=str(tmp_path / "c.usda"))
    for k in range(4):
        solver.advance_to(0.05 * (k + 1))
        out.write(solver, k)
    out.close()
    assert frame_count(tmp_path / "c.h5") == 4
    last = read_frame(tmp_path / "c.h5", -1)
    assert set(np.unique(last["kind"]).tolist()) == {0, 1, 2}
    assert len(np.unique(last["id"])) == len(last["id"]) and last["id"].dtype == np.int64
    assert last["id"].max() >= solver.scene.particle_count  # particles created during the run are in the frame
    from pxr import Usd, UsdGeom

    stage = Usd.Stage.Open(str(tmp_path / "c.usda"))
    points = UsdGeom.Points(stage.GetPrimAtPath("/World/fluid")).GetPointsAttr().Get(3)
    assert len(points) == int((last["kind"] == 0).sum())
