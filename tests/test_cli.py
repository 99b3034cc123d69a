"""Command line and HDF5 contract (DESIGN.md): `python -m warp_mps run ...` writes H5Part frames."""

import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from warp_mps.cli import parse_param_options, parse_set_options
from warp_mps.params import MPSParams, ParameterError
from warp_mps.scenes import build_scene

ROOT = Path(__file__).resolve().parent.parent


def run_cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "warp_mps", *args], capture_output=True, text=True, cwd=cwd, timeout=600
    )


def test_run_writes_h5part_contract(tmp_path):
    out = tmp_path / "out.h5"
    proc = run_cli(
        "run",
        "dam_break",
        "--device",
        "cpu",
        "--particle-spacing",
        "0.0146",
        "--end-time",
        "0.04",
        "--frame-dt",
        "0.01",
        "--h5",
        str(out),
        "--set",
        "column_height=0.146",
    )
    assert proc.returncode == 0, proc.stderr
    with h5py.File(out, "r") as f:
        assert f.attrs["scene"] == "dam_break"
        assert f.attrs["dim"] == 2
        assert f.attrs["particle_spacing"] == pytest.approx(0.0146)
        params = json.loads(f.attrs["params"])
        assert params["particle_spacing"] == pytest.approx(0.0146)
        assert "warp_mps_version" in f.attrs and "device" in f.attrs
        steps = sorted((k for k in f if k.startswith("Step#")), key=lambda k: int(k[5:]))
        assert steps == [f"Step#{k}" for k in range(5)]
        dtypes = {
            "x": np.float32,
            "y": np.float32,
            "z": np.float32,
            "velocity_0": np.float32,
            "velocity_1": np.float32,
            "velocity_2": np.float32,
            "pressure": np.float32,
            "number_density": np.float32,
            "kind": np.int8,
            "id": np.int64,
            "free_surface": np.uint8,
        }
        n = None
        for k, name in enumerate(steps):
            g = f[name]
            assert g.attrs["TimeValue"] == pytest.approx(0.01 * k, abs=1e-9)
            assert set(g) == set(dtypes)  # isothermal scene: no temperature
            for ds, dt in dtypes.items():
                assert g[ds].dtype == dt, (name, ds)
                n = n or len(g[ds])
                assert len(g[ds]) == n
            assert np.all(g["z"][()] == 0.0)
            assert np.array_equal(g["id"][()], np.arange(n))
        fluid = f["Step#0"]["kind"][()] == 0
        # the column was set to 0.146 m high: 10 x 10 fluid particles at l0 = 0.0146
        assert fluid.sum() == 100
        assert f["Step#4"].attrs["Step"] > 0


@pytest.mark.parametrize(
    "args, message",
    [
        (["--set", "no_such_key=1"], "unknown key"),
        (["--set", "courant=abc"], "expected a value of type float"),
        (["--set", "surface_threshold=1.5"], "surface_threshold = 1.5: allowed range is [0.5, 1]"),
        (["--set", "column_width=0.7"], "column_width = 0.7: must be <= tank_width"),
        (["--particle-spacing", "-0.01"], "particle_spacing = -0.01"),
        (["--frame-dt", "2.0"], "frame_dt = 2.0"),
    ],
)
def test_bad_input_is_refused_with_field_value_and_range(args, message, tmp_path):
    proc = run_cli("run", "dam_break", "--device", "cpu", "--end-time", "1.0", "--h5", str(tmp_path / "x.h5"), *args)
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr, proc.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--set", "slope=0.2"], "--set slope: set by the sweep itself"),
        (["--set", "particle_spacing=0.01"], "--set particle_spacing: set by the sweep itself"),
        (["--set", "pressure_preconditioner=amg"], "pressure_preconditioner = 'amg': allowed values are jacobi"),
        (["--set", "flat_length=-1"], "flat_length"),
    ],
)
def test_sweep_set_is_checked_before_any_case_runs(args, message, tmp_path):
    proc = run_cli("sweep", "wave_breaking", "--device", "cpu", "--out", str(tmp_path / "sw"), *args)
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr, proc.stderr
    assert not (tmp_path / "sw" / "breaking_modes.csv").exists()


@pytest.mark.parametrize(
    "command, message",
    [
        (["validate", "--set", "velocity_filter=0.9"], "velocity_filter = 0.9: allowed range is [0, 0.5]"),
        (["validate", "--set", "tank_width=1"], "tank_width: unknown key"),
        (["bench", "--set", "velocity_filter_order=3"], "velocity_filter_order = 3: allowed values are 1, 2"),
    ],
)
def test_validate_and_bench_set_is_checked_before_any_run(command, message, tmp_path):
    proc = run_cli(*command, "--device", "cpu", *(["--out", str(tmp_path / "v")] if command[0] == "validate" else []))
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr, proc.stderr
    assert not (tmp_path / "v").exists()


def test_bench_times_the_velocity_filter_when_it_is_on():
    from warp_mps.bench import benchmark_state

    run = benchmark_state(1000, device="cpu", repeat=1, warmup_steps=2, params=MPSParams(velocity_filter=0.1))
    assert run["stages"]["velocity filter (order 1)"]["median_s"] > 0.0
    run = benchmark_state(1000, device="cpu", repeat=1, warmup_steps=2)
    assert not any("velocity filter" in k for k in run["stages"])


def test_set_options_are_typed_and_split():
    params, options = parse_set_options("dam_break", ["cg_max_iterations=50", "collision=false", "tank_width=1"])
    assert params == {"cg_max_iterations": 50, "collision": False}
    assert options == {"tank_width": 1.0}
    with pytest.raises(ParameterError, match="cg_max_iterations"):
        parse_set_options("dam_break", ["cg_max_iterations=2.5"])


def test_param_options_of_the_tools_are_typed_and_refuse_scene_keys():
    # The tools with scenes of their own (laplace_test, contact_angle, bubble_rise) take MPSParams fields only.
    assert parse_param_options(["relaxation = 0.05", "outermost_surface_rows=true"]) == {
        "relaxation": 0.05,
        "outermost_surface_rows": True,
    }
    with pytest.raises(ParameterError, match="tank_width: unknown key"):
        parse_param_options(["tank_width=1"])
    with pytest.raises(ParameterError, match="expected KEY=VALUE"):
        parse_param_options(["relaxation"])


def test_run_options_of_the_bubble_tools():
    # tools/bubble_rise.py, taylor_bubble.py and rayleigh_taylor.py: --surface-tension joins the --set changes when
    # on; comma-separated lists are typed (roof_ensemble, rise_roof_flow); the wall-time stop fires only after its
    # limit, and never with none
    import argparse
    import time

    from warp_mps.cli import add_run_options, run_changes, wall_time_stop

    parser = argparse.ArgumentParser()
    add_run_options(parser, "the rise")
    args = parser.parse_args(["--surface-tension", "0.0589", "--set", "potential_share=0.3"])
    assert run_changes(args) == {"potential_share": 0.3, "surface_tension": 0.0589}
    assert run_changes(parser.parse_args([])) == {}
    with pytest.raises(ParameterError, match="unknown key"):
        run_changes(parser.parse_args(["--set", "tank_width=1"]))
    from warp_mps.cli import comma_floats

    assert comma_floats("0.2, 0.3,") == [0.2, 0.3]
    for bad in ("x", ""):
        with pytest.raises(argparse.ArgumentTypeError):
            comma_floats(bad)
    assert wall_time_stop(0.0) is None
    stop = wall_time_stop(0.05)
    assert not stop()
    time.sleep(0.06)
    assert stop()


def test_scene_geometry_3d_and_walls():
    # 3D column a x 2a x depth at l0 = a/5; wall layers: ceil(4.0) = 4 around the tank, open top.
    p = MPSParams(dim=3, particle_spacing=0.146 / 5)
    s = build_scene("dam_break", p, depth=0.0876)
    assert s.fluid_count == 5 * 10 * 3
    fluid = s.positions[s.kinds == 0]
    assert fluid.min() > 0.0
    assert s.info["wall_layers"] == 4
    walls = s.positions[s.kinds != 0]
    assert walls[:, 1].min() == pytest.approx(-3.5 * p.particle_spacing, rel=1e-5)
    # every fluid particle has a full neighbourhood of non-fluid or fluid particles within r_e = 4 l0 at t = 0
    # (checked through the number density of the bottom-corner particle equal to the lattice n0)
    from warp_mps.params import lattice_sums

    corner = np.argmin(np.linalg.norm(s.positions - fluid.min(axis=0), axis=1))
    d = np.linalg.norm(s.positions - s.positions[corner], axis=1)
    re = 2.1 * p.particle_spacing
    inside = (d > 0) & (d < re)
    n_corner = np.sum(re / d[inside] - 1.0)
    assert n_corner == pytest.approx(lattice_sums(3, 2.1, p.particle_spacing)[1], rel=1e-5)


def test_example_smoke(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "examples" / "dam_break.py"),
            "--device",
            "cpu",
            "--num-frames",
            "2",
            "--stage-path",
            "None",
            "--resolution",
            "8",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr


def test_example_writes_usd(tmp_path):
    pytest.importorskip("pxr")
    from pxr import Usd, UsdGeom

    stage_path = tmp_path / "db.usd"
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "examples" / "dam_break.py"),
            "--device",
            "cpu",
            "--num-frames",
            "3",
            "--stage-path",
            str(stage_path),
            "--resolution",
            "8",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    stage = Usd.Stage.Open(str(stage_path))
    assert stage.GetStartTimeCode() == 0 and stage.GetEndTimeCode() == 3
    assert stage.GetTimeCodesPerSecond() == 60
    points = UsdGeom.Points(stage.GetPrimAtPath("/World/fluid"))
    assert len(points.GetPointsAttr().Get(0)) == 8 * 16
    assert points.GetPointsAttr().Get(0) != points.GetPointsAttr().Get(3)
