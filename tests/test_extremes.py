"""Numerical stability at the extremes, bad input, and runs that never fail silently (issue 6, docs/stability.md)."""

from __future__ import annotations

import dataclasses
import logging
import math
import subprocess
import sys

import h5py
import numpy as np
import pytest
import warp as wp

from warp_mps import MPSParams, MPSSolver, ParameterError, Scene, SimulationDiverged, build_scene
from warp_mps.checks import viscous_time_step_limit
from warp_mps.h5part import FRAME_DATASETS, frame_names, is_complete_frame
from warp_mps.params import lattice_constants, lattice_sums

L0 = 0.0292  # dam break a / l0 = 5: the cheapest scene with a full wall neighbourhood
G = 9.81


def run_cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "warp_mps", *map(str, args)], capture_output=True, text=True, timeout=600
    )


def small_dam(**changes) -> tuple[Scene, MPSParams]:
    p = MPSParams(particle_spacing=L0, **changes)
    return build_scene("dam_break", p, column_height=0.146), p


def free_particles(positions, velocities, *, physics=("gravity",), half_box: float = 10.0) -> Scene:
    """Fluid particles only (no walls), in a box [-half_box, half_box]^2 around the origin [m]."""
    x = np.zeros((len(positions), 3))
    x[:, :2] = positions
    v = np.zeros_like(x)
    v[:, :2] = velocities
    return Scene(
        name="free",
        dim=2,
        positions=x.astype(np.float32),
        velocities=v.astype(np.float32),
        kinds=np.zeros(len(x), np.int8),
        domain_lower=np.array([-half_box, -half_box, -1.0]),
        domain_upper=np.array([half_box, half_box, 1.0]),
        physics=frozenset(physics),
        options=None,
        info={},
    )


def closed_box(p: MPSParams, nx: int, ny: int) -> Scene:
    """nx x ny fluid particles filling a box walled on all four sides (wall layer + 3 dummy layers)."""
    layers = 4
    ix, iy = np.meshgrid(np.arange(-layers, nx + layers), np.arange(-layers, ny + layers), indexing="ij")
    ix, iy = ix.ravel(), iy.ravel()
    layer = np.maximum.reduce([-ix, ix - (nx - 1), -iy, iy - (ny - 1), np.zeros_like(ix)])
    kinds = np.where(layer == 0, 0, np.where(layer == 1, 1, 2)).astype(np.int8)
    l0 = p.particle_spacing
    x = np.zeros((len(ix), 3))
    x[:, 0], x[:, 1] = (ix + 0.5) * l0, (iy + 0.5) * l0
    return Scene(
        name="closed_box",
        dim=2,
        positions=x.astype(np.float32),
        velocities=np.zeros_like(x, dtype=np.float32),
        kinds=kinds,
        domain_lower=np.array([-layers * l0, -layers * l0, -l0]),
        domain_upper=np.array([(nx + layers) * l0, (ny + layers) * l0, l0]),
        physics=frozenset({"gravity", "viscosity"}),
        options=None,
        info={},
    )


def assert_finite_state(solver: MPSSolver) -> None:
    for name in ("positions", "velocities", "pressure", "number_density"):
        values = getattr(solver, name).numpy()
        assert np.isfinite(values).all(), f"{name}: {np.count_nonzero(~np.isfinite(values))} non-finite values"


# -- 1. divergence guard ----------------------------------------------------------------------------------
def _expect_divergence(solver: MPSSolver, cause: str, *, steps: int = 2000) -> SimulationDiverged:
    with pytest.raises(SimulationDiverged) as info:
        for _ in range(steps):
            solver.step()
    err = info.value
    assert cause in err.cause, err.cause
    assert err.step == solver.step_index and err.time == pytest.approx(solver.time)
    assert str(err).startswith(f"simulation diverged at step {err.step}, t = {err.time:.6g} s: "), str(err)
    return err


def test_guard_nan_names_step_time_and_cause():
    scene, p = small_dam()
    s = MPSSolver(scene, p, device="cpu")
    s.step()
    v = s.velocities.numpy().copy()
    v[0] = np.nan  # a blow-up, injected: input arrays with NaN are refused before any kernel (below)
    s.velocities.assign(v)
    err = _expect_divergence(s, "fluid particles with NaN or inf")
    assert err.step == 2


def test_guard_fluid_leaving_the_domain():
    # one free particle falling out of a 0.1 m box: y = -g t^2 / 2 passes -0.05 m at t = 0.10 s
    s = MPSSolver(free_particles([[0.0, 0.0]], [[0.0, 0.0]], half_box=0.05), MPSParams(particle_spacing=0.01))
    err = _expect_divergence(s, "fluid particles left the domain")
    assert "id 0" in err.cause
    assert err.time == pytest.approx(math.sqrt(2 * 0.05 / G), abs=0.01)


def test_guard_speed_bound():
    scene, p = small_dam(max_speed=0.5)
    err = _expect_divergence(MPSSolver(scene, p, device="cpu"), "exceeds max_speed = 0.5 m/s")
    assert 0.0 < err.time < 0.2


def test_cg_cap_error_or_warning_as_configured(caplog):
    scene, p = small_dam(cg_max_iterations=1, cg_fail_on_cap=True)
    err = _expect_divergence(MPSSolver(scene, p, device="cpu"), "pressure CG did not reach tolerance")
    assert err.step == 1 and "iteration cap" in err.cause and "cg_fail_on_cap = True" in err.cause
    # cg_fail_on_cap = False: the run goes on, the step stats say so, and the log warns (1st, 10th, ... step)
    scene, p = small_dam(cg_max_iterations=1)
    s = MPSSolver(scene, p, device="cpu")
    with caplog.at_level(logging.WARNING, logger="warp_mps.solver"):
        stats = [s.step() for _ in range(12)]
    assert not any(st.cg_converged for st in stats) and all(st.cg_iterations == 1 for st in stats)
    assert s.cg_unconverged_steps == 12
    warnings = [r.getMessage() for r in caplog.records if "pressure CG stopped" in r.getMessage()]
    assert len(warnings) == 2 and "1 such steps" in warnings[0] and "10 such steps" in warnings[1], warnings


@pytest.mark.parametrize(
    "sets, cause",
    [(["max_speed=0.8"], "exceeds max_speed = 0.8 m/s"), (["cg_max_iterations=1", "cg_fail_on_cap=true"], "CG")],
)
def test_cli_divergence_exit_code_message_and_readable_frames(tmp_path, sets, cause):
    out = tmp_path / "run.h5"
    extra = [a for s in sets for a in ("--set", s)]
    args = ["--device", "cpu", "--particle-spacing", L0, "--set", "column_height=0.146", *extra]
    proc = run_cli("run", "dam_break", *args, "--end-time", 1.0, "--frame-dt", 0.01, "--h5", out, "--quiet")
    assert proc.returncode == 3, proc.stderr
    assert "error: simulation diverged at step" in proc.stderr and cause in proc.stderr, proc.stderr
    failed_at = float(proc.stderr.split(", t = ")[1].split(" s:")[0])
    with h5py.File(out, "r") as f:
        names = frame_names(f)
        assert names == [f"Step#{k}" for k in range(len(names))] and names, names
        for k, name in enumerate(names):
            g = f[name]
            assert is_complete_frame(g), name
            assert g.attrs["TimeValue"] == pytest.approx(0.01 * k, abs=1e-9)
            assert g.attrs["TimeValue"] < failed_at
            for ds in FRAME_DATASETS:
                values = g[ds][()]
                if values.dtype.kind == "f":
                    assert np.isfinite(values).all(), (name, ds)
        # every frame before the failure is there: the last one lies within a frame interval of it
        assert failed_at - f[names[-1]].attrs["TimeValue"] <= 0.01 + 1e-9


# -- 2. bad input -----------------------------------------------------------------------------------------
BAD_PARAMS = {
    "dim": (2.0, "dim = 2.0: allowed values are 2, 3"),
    "particle_spacing": (float("nan"), "particle_spacing = nan: must be a finite number"),
    "density": (0.0, "density = 0.0: allowed range is (0, inf]"),
    "kinematic_viscosity": (11.0, "kinematic_viscosity = 11.0: allowed range is [0, 10]"),
    "gravity": (float("inf"), "gravity = inf: must be a finite number"),
    "radius_number_density": (1.0, "radius_number_density = 1.0: allowed range is (1, 10]"),
    "radius_gradient": (-2.1, "radius_gradient = -2.1: allowed range is (1, 10]"),
    "radius_laplacian": (float("nan"), "radius_laplacian = nan: must be a finite number"),
    "surface_threshold": (0.4, "surface_threshold = 0.4: allowed range is [0.5, 1]"),
    "courant": (0.3, "courant = 0.3: must be <= neighbor_skin / 2 = 0.25"),
    "time_step_max": (0.0, "time_step_max = 0.0: allowed range is (0, 1]"),
    "fixed_time_step": (-1e-3, "fixed_time_step = -0.001: allowed range is [0, 1]"),
    "cg_tolerance": (0.5, "cg_tolerance = 0.5: allowed range is (0, 0.1]"),
    "cg_max_iterations": (0, "cg_max_iterations = 0: allowed range is [1, 1e+07]"),
    "cg_check_every": (2.5, "cg_check_every = 2.5: must be an integer"),
    "cg_graph": ("cuda", "cg_graph = 'cuda': allowed values are auto, none, batch, while"),
    "cg_precision": ("float16", "cg_precision = 'float16': allowed values are float32, float64"),
    "stage_graphs": (1, "stage_graphs = 1: allowed values are True, False"),
    "cg_fail_on_cap": ("yes", "cg_fail_on_cap = 'yes': allowed values are True, False"),
    "relaxation": (0.0, "relaxation = 0.0: allowed range is (0, 2]"),
    "compressibility": (-1e-9, "compressibility = -1e-09: allowed range is [0, 0.001]"),
    "minimum_pressure_gradient": (1, "minimum_pressure_gradient = 1: allowed values are True, False"),
    "clamp_negative_pressure": (None, "clamp_negative_pressure = None: allowed values are True, False"),
    "interface_thermal_mirror": (1, "interface_thermal_mirror = 1: allowed values are True, False"),
    "surface_gradient_matrix": (1, "surface_gradient_matrix = 1: allowed values are True, False"),
    "clamp_interior_negative_pressure": (
        1,
        "clamp_interior_negative_pressure = 1: allowed values are True, False",
    ),
    "collision": ("false", "collision = 'false': allowed values are True, False"),
    "collision_distance": (1.5, "collision_distance = 1.5: allowed range is (0, 1]"),
    "restitution": (1.1, "restitution = 1.1: allowed range is [0, 1]"),
    "neighbor_skin": (float("nan"), "neighbor_skin = nan: must be a finite number"),
    "neighbor_capacity_factor": (0.5, "neighbor_capacity_factor = 0.5: allowed range is [1, 10]"),
    "max_speed": (-1.0, "max_speed = -1.0: allowed range is (0, inf]"),
    # issue 7
    "thermal_conductivity": (-0.6, "thermal_conductivity = -0.6: allowed range is [0, 10000]"),
    "specific_heat": (0.0, "specific_heat = 0.0: allowed range is (0, 1e+06]"),
    "heat_source": (float("inf"), "heat_source = inf: must be a finite number"),
    "thermal_wall": ("image", "thermal_wall = 'image': allowed values are fixed, mirror"),
    "mafl_scheme": ("central", "mafl_scheme = 'central': allowed values are upwind, quick, quickest"),
    "mafl_limiter": (0, "mafl_limiter = 0: allowed values are True, False"),
    "mafl_grid_spacing": (3.0, "mafl_grid_spacing = 3.0: allowed range is [0.25, 2]"),
    "mafl_interpolation_radius": (1.0, "mafl_interpolation_radius = 1.0: allowed range is [1.5, 3]"),
    "no_slip_wall": ("free", "no_slip_wall = 'free': allowed values are mirror, linear"),
    "relocation_fraction": (1.5, "relocation_fraction = 1.5: allowed range is [0, 1]"),
    # issue 8: quiet pressure options
    "pressure_source": ("sph", "pressure_source = 'sph': allowed values are density, hs, ecs, mixed"),
    "mixed_source_weight": (-0.1, "mixed_source_weight = -0.1: allowed range is [0, 1]"),
    "higher_order_laplacian": (1, "higher_order_laplacian = 1: allowed values are True, False"),
    "cmps_gradient": ("yes", "cmps_gradient = 'yes': allowed values are True, False"),
    "particle_shifting": (11.0, "particle_shifting = 11.0: allowed range is [0, 10]"),
    "velocity_filter": (0.6, "velocity_filter = 0.6: allowed range is [0, 0.5]"),  # session 8
    "velocity_filter_order": (3, "velocity_filter_order = 3: allowed values are 1, 2"),  # session 9
    # issue 9 (engineer A): surface tension and contact angle
    "surface_tension": (-0.1, "surface_tension = -0.1: allowed range is [0, 10]"),
    "contact_angle": (180.0, "contact_angle = 180.0: allowed range is (0, 180) deg"),
    "curvature_fit_radius": (1.0, "curvature_fit_radius = 1.0: allowed range is [2, 10]"),
    "curvature_smoothing_radius": (-1.0, "curvature_smoothing_radius = -1.0: allowed range is [0, 10]"),
    "contact_line_band": (0.1, "contact_line_band = 0.1: allowed range is [0.5, 10]"),
    "outermost_surface_rows": (1, "outermost_surface_rows = 1: allowed values are True, False"),
    # issue 9 (engineer B): vapour bubbles and phase change
    "saturation_temperature": (0.0, "saturation_temperature = 0.0: allowed range is (0, 10000]"),
    "latent_heat": (-1.0, "latent_heat = -1.0: allowed range is (0, 1e+08]"),
    "vapour_gas_constant": (float("nan"), "vapour_gas_constant = nan: must be a finite number"),
    "ambient_pressure": (0.0, "ambient_pressure = 0.0: allowed range is (0, 1e+09]"),
    "bubble_cell_ratio": (2.0, "bubble_cell_ratio = 2.0: allowed range is [0.1, 1]"),
    "bubble_cover_radius": (0.5, "bubble_cover_radius = 0.5: allowed range is [0.71, 1.5]"),
    "bubble_minimum_area": (-1.0, "bubble_minimum_area = -1.0: allowed range is [0, 1e+06]"),
    "bubble_stiffness": (0.0, "bubble_stiffness = 0.0: allowed range is (0, 1e+09]"),
    # issue 9 (engineer C)
    "interface_release_time": (-1.0, "interface_release_time = -1.0: allowed range is [0, 1000]"),
    "interface_shifting": (-0.1, "interface_shifting = -0.1: allowed range is [0, 10]"),
    "surface_tension_model": ("csf", "surface_tension_model = 'csf': allowed values are 'curvature', 'potential'"),
    "potential_radius": (1.0, "potential_radius = 1.0: allowed range is [1.5, 6]"),
    "potential_zero": (0.1, "potential_zero = 0.1: allowed range is [0.5, 6]"),
    "potential_calibration": (
        "surface",
        "potential_calibration = 'surface': allowed values are 'energy', 'stress'",
    ),
    "potential_share": (1.0, "potential_share = 1.0: must be below 1"),
    # issue 9 (engineer C, second slice)
    "bubble_keep_fragment_vapour": (1, "bubble_keep_fragment_vapour = 1: allowed values are True, False"),
    # issue 5: multigrid preconditioner
    "pressure_preconditioner": ("amg", "pressure_preconditioner = 'amg': allowed values are jacobi, multigrid"),
    "multigrid_cell_ratio": (0.5, "multigrid_cell_ratio = 0.5: allowed range is [1, 4]"),
    "multigrid_sweeps": (0, "multigrid_sweeps = 0: allowed range is [1, 8]"),
    "multigrid_jacobi_weight": (1.2, "multigrid_jacobi_weight = 1.2: allowed range is (0, 1]"),
    "multigrid_over_correction": (4.0, "multigrid_over_correction = 4.0: allowed range is [0.5, 3]"),
    "multigrid_coarsest_cells": (0, "multigrid_coarsest_cells = 0: allowed range is [1, 1024]"),
}


def test_every_parameter_field_has_a_refused_value():
    assert set(BAD_PARAMS) == set(MPSParams.field_names()), "add a bad value for each new MPSParams field"


@pytest.mark.parametrize("name", sorted(BAD_PARAMS))
def test_bad_parameter_names_field_value_and_range(name):
    value, message = BAD_PARAMS[name]
    with pytest.raises(ParameterError) as info:
        MPSParams(**{name: value})
    assert message in str(info.value), str(info.value)


@pytest.fixture
def no_kernels(monkeypatch):
    """Any wp.launch during the block fails the test: input must be refused before a kernel runs."""

    def launch(*args, **kwargs):
        raise AssertionError("a kernel was launched before the input was refused")

    monkeypatch.setattr(wp, "launch", launch)


def _scene_with(**changes) -> tuple[Scene, MPSParams]:
    scene, p = small_dam()
    return dataclasses.replace(scene, **changes), p


def _modified(array: np.ndarray, index, value) -> np.ndarray:
    out = array.copy()
    out[index] = value
    return out


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda s: {"positions": _modified(s.positions, (3, 0), np.nan)}, "scene.positions: 1 particles with NaN"),
        (lambda s: {"velocities": _modified(s.velocities, (5, 1), np.inf)}, "scene.velocities: 1 particles with NaN"),
        (lambda s: {"kinds": _modified(s.kinds, 7, 3)}, "scene.kinds[7] = 3: allowed values are 0 (fluid)"),
        (lambda s: {"kinds": np.full_like(s.kinds, 1)}, "no fluid particle"),
        (lambda s: {"positions": _modified(s.positions, (0, 2), 0.01)}, "a 2D scene needs z = 0"),
        (
            lambda s: {"positions": _modified(s.positions, 1, s.positions[0])},
            "1 overlapping particle pairs, e.g. 0 and 1",
        ),
        (lambda s: {"positions": s.positions[:-1]}, "scene.positions: shape"),
        (lambda s: {"domain_upper": s.domain_lower.copy()}, "must be < domain_upper"),
        (lambda s: {"positions": _modified(s.positions, (0, 0), -1.0)}, "fluid must start inside the domain"),
    ],
)
def test_bad_scene_arrays_are_refused_before_any_kernel(make, message, no_kernels):
    scene, p = small_dam()
    scene = dataclasses.replace(scene, **make(scene))
    with pytest.raises(ParameterError) as info:
        MPSSolver(scene, p, device="cpu")
    assert message in str(info.value), str(info.value)


def test_built_scenes_have_no_overlapping_particles():
    for name, options in [("dam_break", {}), ("dam_break", {"column_width": 0.584}), ("still_water", {})]:
        p = MPSParams(particle_spacing=0.0146)
        MPSSolver(build_scene(name, p, **options), p, device="cpu")  # the overlap check passes


def test_fixed_time_step_beyond_the_viscous_limit_is_refused(no_kernels):
    p = MPSParams(particle_spacing=L0, kinematic_viscosity=1.0, fixed_time_step=1e-3)
    limit = viscous_time_step_limit(p, lattice_constants(p))
    assert limit == pytest.approx(0.2 * L0**2)  # 2D, r_e = 4 l0: lambda / (4 d) = 0.46 l0^2 > 0.2 l0^2
    with pytest.raises(ParameterError, match=r"fixed_time_step = 0.001: allowed range is \(0, 0.0001705\] s"):
        MPSSolver(build_scene("dam_break", p), p, device="cpu")


@pytest.mark.parametrize(
    "scene, sets, message",
    [
        ("dam_break", ["courant=nan"], "courant = nan: must be a finite number"),
        ("dam_break", ["gravity=inf"], "gravity = inf: must be a finite number"),
        ("dam_break", ["tank_width=nan"], "tank_width = nan: must be a finite number"),
        ("dam_break", ["collision=maybe"], "--set collision=maybe: expected a value of type bool"),
        ("dam_break", ["column_height=1.0"], "column_height = 1.0: must be <= tank_height = 0.876"),
        ("dam_break", ["tank_width=0.1"], "column_width = 0.146: must be <= tank_width = 0.1 (tank too small)"),
        ("still_water", ["water_depth=0.3"], "water_depth = 0.3: must be <= tank_height = 0.25"),
        ("dam_break", ["courant=0.5"], "courant = 0.5: must be <= neighbor_skin / 2 = 0.25"),
        ("dam_break", ["kinematic_viscosity=1", "fixed_time_step=0.001"], "fixed_time_step = 0.001: allowed range"),
    ],
)
def test_cli_bad_input_is_refused(tmp_path, scene, sets, message):
    out = tmp_path / "x.h5"
    extra = [a for s in sets for a in ("--set", s)]
    proc = run_cli("run", scene, "--device", "cpu", "--particle-spacing", L0, *extra, "--end-time", 0.1, "--h5", out)
    assert proc.returncode == 2, proc.stderr
    assert f"error: {message}" in proc.stderr or message in proc.stderr, proc.stderr
    assert not out.exists()


@pytest.mark.parametrize("damage", ["nan_frame", "truncated"])
def test_corrupt_restart_file_is_refused(tmp_path, damage):
    path, out = tmp_path / "restart.h5", tmp_path / "out.h5"
    args = ["dam_break", "--device", "cpu", "--particle-spacing", L0, "--set", "column_height=0.146", "--quiet"]
    assert run_cli("run", *args, "--end-time", 0.02, "--frame-dt", 0.01, "--h5", path).returncode == 0
    if damage == "nan_frame":
        with h5py.File(path, "a") as f:
            g = f[frame_names(f)[-1]]
            x = g["velocity_0"][()]
            x[0] = np.nan
            g["velocity_0"][...] = x
        message = "holds NaN or inf values"
    else:
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
        message = "restart file"
    proc = run_cli("run", *args, "--end-time", 0.05, "--frame-dt", 0.01, "--restart-from", path, "--h5", out)
    assert proc.returncode == 2, proc.stderr
    assert f"restart file {path}" in proc.stderr and message in proc.stderr, proc.stderr
    assert not out.exists()


def test_restart_of_a_scene_with_state_outside_the_frames_is_refused(tmp_path):
    """The channel's inlet slots and the boiling scene's bubbles, phase change and thermal compensation are not in
    the frames (warp_mps.restart.RESTART_UNSUPPORTED): a restart is refused up front, naming what is missing, and
    the scenes whose state the frames hold still restart (the dam break, above)."""
    from warp_mps.boiling import scene_params
    from warp_mps.restart import RestartError, load_restart

    path = tmp_path / "any.h5"
    p = MPSParams(particle_spacing=0.001)
    with pytest.raises(RestartError, match=r"scene 'channel' cannot be restarted: .*inflow \(the inlet's free"):
        load_restart(path, scene=build_scene("channel", p), params=p)
    water = scene_params()
    with pytest.raises(RestartError, match=r"bubbles \(.*phase_change \(.*temperature \("):
        load_restart(path, scene=build_scene("nucleate_boiling", water), params=water)
    dam = build_scene("dam_break", p)
    with pytest.raises(RestartError, match="no such file"):
        load_restart(path, scene=dam, params=p)


# -- 3. extremes ------------------------------------------------------------------------------------------
def test_adaptive_dt_holds_the_courant_number_at_the_limit():
    """courant = neighbor_skin / 2 = 0.25 (the largest accepted with the default skin): every step's dt is
    at most C l0 / max|u| of the step before, and the dam break stays finite with no fluid lost. With
    time_step_max raised to 0.1 s the same run diverges at step 3 (docs/stability.md): the 1 ms cap is part
    of the stable range."""
    scene, p = small_dam(courant=0.25)
    s = MPSSolver(scene, p, device="cpu")
    previous = 0.0
    while s.time < 0.5:
        st = s.step()
        if previous > 0.0:
            assert st.dt * previous / L0 <= 0.25 * (1 + 1e-6)
        assert st.dt <= math.sqrt(0.25 * L0 / G) * (1 + 1e-6)  # the fall from rest in one step <= C l0
        previous = st.max_speed
    assert_finite_state(s)
    assert len(s.positions.numpy()[scene.kinds == 0]) == 25  # 5 x 5, none removed


def test_fixed_dt_beyond_the_courant_limit_stops_cleanly():
    """A fixed dt of 5 ms at a/l0 = 5: the guard stops the run when dt max|u| / l0 > neighbor_skin / 2,
    before the neighbour list goes stale, with the state still finite."""
    scene, p = small_dam(fixed_time_step=5e-3)
    s = MPSSolver(scene, p, device="cpu")
    err = _expect_divergence(s, "fixed_time_step = 0.005 s at fluid speed")
    assert "Courant number" in err.cause and "> neighbor_skin / 2 = 0.25" in err.cause
    assert_finite_state(s)


@pytest.mark.parametrize("nu", [0.0, 1.0])
def test_viscosity_zero_and_one(nu):
    """nu = 0 (inviscid: the viscosity stage is skipped) and nu = 1 m^2/s (dt = 0.2 l0^2 / nu): stable."""
    scene, p = small_dam(kinematic_viscosity=nu)
    s = MPSSolver(scene, p, device="cpu")
    st = s.advance_to(0.1 if nu == 0.0 else 0.02)
    assert_finite_state(s)
    if nu > 0.0:
        assert st.dt <= 0.2 * L0**2 / nu * (1 + 1e-9)
        assert st.max_speed < G * s.time  # the viscous column falls slower than free fall


def test_viscous_shear_wave_decays_as_exp_minus_nu_k2_t():
    """u_x = U sin(k y) in a block of fluid, no gravity, nu = 1 m^2/s: the exact solution of the Stokes
    equations is U exp(-nu k^2 t) sin(k y), pressure 0. The block's free surfaces disturb a layer of a few
    r_e; the amplitude is fitted in the middle, a wavelength from them. Bound 2 % (issue 6). Expected
    error: the lattice Laplacian of sin(k y) is -0.990 k^2 at wavelength 40 l0 (printed below), explicit
    Euler adds nu k^2 dt / 2 = 0.1 (k l0)^2 = 0.25 %."""
    l0, nu, wavelength = 0.01, 1.0, 40
    k = 2 * math.pi / (wavelength * l0)
    count, n0, lam = lattice_sums(2, 4.0, l0)
    m = 5
    offsets = np.stack(np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1), indexing="ij"), -1).reshape(-1, 2)
    r = np.linalg.norm(offsets, axis=1) * l0
    inside = (r > 0) & (r < 4 * l0)
    w = 4 * l0 / r[inside] - 1
    lattice_eig = 4 / (lam * n0) * np.sum(w * (np.cos(k * offsets[inside, 1] * l0) - 1)) / -(k * k)
    nx, ny = 40, 3 * wavelength
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    xy = np.stack([(ix.ravel() + 0.5) * l0, (iy.ravel() + 0.5) * l0], axis=1)
    u0 = 1e-3
    vel = np.stack([u0 * np.sin(k * xy[:, 1]), np.zeros(len(xy))], axis=1)
    s = MPSSolver(
        free_particles(xy, vel, physics=("viscosity",)), MPSParams(particle_spacing=l0, kinematic_viscosity=nu)
    )
    t_end = 0.5 / (nu * k * k)
    s.advance_to(t_end)
    x, v = s.positions.numpy(), s.velocities.numpy()
    mid = ny * l0 / 2
    core = (np.abs(x[:, 1] - mid) <= wavelength * l0 / 2) & (x[:, 0] > 0.3 * nx * l0) & (x[:, 0] < 0.7 * nx * l0)
    basis = np.sin(k * x[core, 1])
    amplitude = np.sum(v[core, 0] * basis) / np.sum(basis**2)
    exact = u0 * math.exp(-nu * k * k * t_end)
    rate = math.log(amplitude / u0) / (-nu * k * k * t_end)
    print(
        f"lattice eigenvalue / -k^2 = {lattice_eig:.4f}; amplitude / exact = {amplitude / exact:.4f}; "
        f"rate ratio {rate:.4f}"
    )
    assert abs(amplitude / exact - 1) <= 0.02, f"amplitude {amplitude:.4g} vs exact {exact:.4g}"
    assert abs(rate - 1) <= 0.02, f"decay rate / nu k^2 = {rate:.4f}"


def test_weight_is_finite_for_coincident_particles():
    """w(0) = r_e / (1e-6 r_e) - 1 (eq. 4 with the distance floor), finite; the gradient pair of r = 0 is 0."""
    from warp_mps import kernels

    @wp.kernel
    def probe(out: wp.array[float]):
        out[0] = kernels.weight(0.0, 1.0)
        out[1] = kernels.weight(1.0e-30, 1.0)
        g = kernels.gradient_pair(0.0, 1.0, wp.vec3(0.0), 1.0e6)
        out[2] = wp.length(g)
        out[3] = kernels.divergence_pair(wp.vec3(1.0), wp.vec3(0.0), wp.vec3(0.0), 1.0e6)

    out = wp.zeros(4, dtype=float, device="cpu")
    wp.launch(probe, dim=1, outputs=[out], device="cpu")
    np.testing.assert_allclose(out.numpy(), [1e6 - 1, 1e6 - 1, 0.0, 0.0], rtol=1e-6)


@pytest.mark.parametrize("gap", [0.0, 1e-7])
def test_coincident_particles_mid_run_no_inf_or_nan(gap):
    """Two fluid particles put on each other (gap in l0) mid-run: w = 1e6 gives their neighbours a pressure
    spike; the state stays finite and the run either goes on or the guard stops it with a named cause."""
    scene, p = small_dam()
    s = MPSSolver(scene, p, device="cpu")
    s.step()
    x = s.positions.numpy().copy()
    fluid = np.flatnonzero(scene.kinds == 0)
    a, b = fluid[12], fluid[13]
    x[b] = x[a] + np.array([gap * L0, 0.0, 0.0], np.float32)
    s.positions.assign(x)
    try:
        for _ in range(20):
            s.step()
    except SimulationDiverged as err:
        assert "NaN" not in err.cause, err.cause
    assert_finite_state(s)


def test_isolated_particle_moves_ballistically():
    """A splash: one fluid particle with no neighbour. n* = 0 < beta n0 -> free surface, P = 0, no force but
    gravity: symplectic Euler gives y_n = y0 + v0 t - g dt^2 n (n + 1) / 2 = y0 + v0 t - g t^2 / 2 - g t dt / 2,
    to float32 rounding (a few ulp of the coordinate per step)."""
    v0 = np.array([1.0, 2.0])
    # l0 = 0.1 m keeps the fixed step's Courant number dt |u| / l0 < 0.25 (the guard above) up to 25 m/s
    s = MPSSolver(free_particles([[0.0, 0.0]], [v0]), MPSParams(particle_spacing=0.1, fixed_time_step=1e-3))
    for _ in range(500):
        st = s.step()
        assert st.cg_converged and st.cg_iterations == 0
    t, dt, n = s.time, 1e-3, 500
    x = s.positions.numpy()[0].astype(np.float64)
    v = s.velocities.numpy()[0].astype(np.float64)
    y_discrete = v0[1] * t - G * dt * dt * n * (n + 1) / 2
    ulp = float(np.spacing(np.float32(2.0)))
    assert abs(x[0] - v0[0] * t) <= n * ulp, x
    assert abs(x[1] - y_discrete) <= n * ulp, (x[1], y_discrete)
    assert abs(x[1] - (v0[1] * t - 0.5 * G * t * t)) <= 0.5 * G * t * dt + n * ulp
    assert v[1] == pytest.approx(v0[1] - G * t, abs=n * 1e-6) and v[0] == pytest.approx(v0[0], abs=1e-6)
    assert s.pressure.numpy()[0] == 0.0


def test_closed_box_without_free_surface_is_hydrostatic():
    """A box filled with fluid, no free surface: eq. 10 has no Dirichlet row and is singular; the solver
    fixes P = 0 at the top wall particle (kernels/dirichlet.py). Every CG solve converges and the pressure
    is rho g (y_ref - y) up to the particle noise: fitted slope within 5 % of rho g."""
    p = MPSParams(particle_spacing=0.01)
    s = MPSSolver(closed_box(p, 10, 10), p, device="cpu")
    for _ in range(200):
        st = s.step()
        assert st.cg_converged, st
    snap = s.snapshot()
    fluid = snap["kinds"] == 0
    assert not snap["free_surface"][fluid].any()
    slope = np.polyfit(snap["positions"][fluid, 1], snap["pressure"][fluid], 1)[0]
    assert -slope / (p.density * G) == pytest.approx(1.0, abs=0.05), slope
    assert snap["pressure"][s.pressure_reference] == 0.0
    assert_finite_state(s)


def test_splash_far_from_the_origin_matches_within_float32_rounding():
    """The ballistic particle at (1000, 1000) m against the origin: float32 spacing at 1000 m is 2^-14 m =
    6.1e-5 m, and each step rounds the coordinate once, so after n steps |dx| <= n ulp / 2 (measured: less)."""
    ulp = float(np.spacing(np.float32(1000.0)))
    ends = []
    for offset in (0.0, 1000.0):
        scene = free_particles([[0.0, 0.0]], [[1.0, 2.0]])
        shift = np.array([offset, offset, 0.0])
        scene = dataclasses.replace(
            scene,
            positions=(scene.positions + shift).astype(np.float32),
            domain_lower=scene.domain_lower + shift,
            domain_upper=scene.domain_upper + shift,
        )
        s = MPSSolver(scene, MPSParams(particle_spacing=0.1, fixed_time_step=1e-3), device="cpu")
        for _ in range(200):
            s.step()
        ends.append(s.global_positions()[0].astype(np.float64) - shift)
    assert np.abs(ends[1] - ends[0]).max() <= 200 * ulp / 2, ends


def test_dam_break_far_from_the_origin_matches():
    """The a/l0 = 5 dam break shifted by (1000, 1000) m (positions given in float64) against the origin, to
    t = 0.3 s. The solver computes relative to a local origin (MPSSolver.origin = (1000, 1000, 0) here), so the
    device sees the origin run's float32 offsets: (x + 1000) - 1000 in float64 errs by <= 1.1e-13 m, far below
    float32's 3e-8 m spacing at the column's 0.3 m, so the runs are the same bit for bit and the host's float64
    additions of the origin (<= 2 x 1.1e-13 m) are the only difference: bound 1e-9 m. Without the local origin
    the positions differed by rms 0.9 l0 (docs/stability.md)."""
    ends = []
    for offset in (0.0, 1000.0):
        scene, p = small_dam()
        shift = np.array([offset, offset, 0.0])
        scene = dataclasses.replace(
            scene,
            positions=scene.positions.astype(np.float64) + shift,
            domain_lower=scene.domain_lower + shift,
            domain_upper=scene.domain_upper + shift,
        )
        s = MPSSolver(scene, p, device="cpu")
        assert s.origin.tolist() == [offset, offset, 0.0]
        s.advance_to(0.3)
        ends.append(s.global_positions()[scene.kinds == 0].astype(np.float64) - shift)
    assert np.abs(ends[1] - ends[0]).max() <= 1e-9


@pytest.mark.parametrize("resolution", [5, pytest.param(80, marks=pytest.mark.slow)])
def test_dam_break_resolution_extremes(resolution):
    """a / l0 = 5 (fast) and 80 (slow): the column collapses without divergence, no particle lost."""
    a = 0.146
    p = MPSParams(particle_spacing=a / resolution)
    scene = build_scene("dam_break", p)
    s = MPSSolver(scene, p, device="cpu")
    s.advance_to(0.2 if resolution == 80 else 0.5)
    assert_finite_state(s)
    x = s.positions.numpy()[scene.kinds == 0]
    assert len(x) == 2 * resolution**2
    assert x[:, 0].max() > a  # the front has moved


@pytest.mark.slow
def test_long_still_water_run():
    """20,000 steps of still water (h / l0 = 10, dt = time_step_max = 1 ms, 20 s): particle count exact, every
    fluid particle inside the water column (y <= h + 2 l0, within the tank), the mean fluid pressure (sampled
    once a second) steady: its mean over the second 10 s within 5 % of that over the first 10 s.

    Measured (docs/stability.md): particles do not stay put: the spurious currents of the MPS pressure noise
    carry them up to 11.6 l0 from their start in 20 s, and one-second samples of the mean pressure scatter
    442-1345 Pa; the drift is bounded by the tank, not by a fraction of l0."""
    p = MPSParams(particle_spacing=0.02)
    scene = build_scene("still_water", p)
    s = MPSSolver(scene, p, device="cpu")
    fluid = scene.kinds == 0
    start = scene.positions[fluid].astype(np.float64)
    means = []
    while s.step_index < 20000:
        s.advance_to(s.time + 1.0)
        means.append(float(s.pressure.numpy()[fluid].mean()))
    assert s.step_index >= 20000
    assert_finite_state(s)
    x = s.positions.numpy()[fluid].astype(np.float64)
    assert len(x) == fluid.sum() == 100
    h, width = scene.info["water_depth"], 0.2
    assert x[:, 1].max() <= h + 2 * p.particle_spacing and x[:, 1].min() > 0.0
    assert x[:, 0].min() > 0.0 and x[:, 0].max() < width
    drift = np.linalg.norm(x - start, axis=1)
    first, second = np.mean(means[:10]), np.mean(means[10:])
    print(
        f"steps {s.step_index}, max drift {drift.max() / p.particle_spacing:.2f} l0, mean pressure {first:.1f} "
        f"/ {second:.1f} Pa (rho g h / 2 = {p.density * G * h / 2:.1f}), samples {min(means):.0f}-{max(means):.0f}"
    )
    assert abs(second / first - 1) <= 0.05, (first, second)
