"""Output and restart (issue 3): USD read back against HDF5, free-surface mesh, SIGKILL, restart, preview."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from warp_mps.h5part import FRAME_DATASETS, frame_names, is_complete_frame, read_frame

ROOT = Path(__file__).resolve().parent.parent
L0 = 0.0146
# A 10 x 10 particle dam break at a / l0 = 10: about a second a run on one CPU core.
DAM = ["dam_break", "--device", "cpu", "--particle-spacing", str(L0), "--set", "column_height=0.146", "--quiet"]


def run_cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "warp_mps", *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=600
    )


# -- USD ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".usd", ".usda"])
def test_usd_stage_matches_h5_frames(tmp_path, suffix):
    pxr = pytest.importorskip("pxr")
    from pxr import Sdf, Usd, UsdGeom

    h5, usd = tmp_path / "run.h5", tmp_path / f"run{suffix}"
    frame_dt = 0.01
    proc = run_cli("run", *DAM, "--end-time", 0.05, "--frame-dt", frame_dt, "--h5", h5, "--usd", usd)
    assert proc.returncode == 0, proc.stderr
    # the extension picks the format: text for .usda, the binary crate for .usd
    head = usd.read_bytes()[:8]
    assert head.startswith(b"#usda") if suffix == ".usda" else head.startswith(b"PXR-USDC")
    assert pxr is not None and Sdf.FileFormat.FindByExtension(suffix[1:])

    stage = Usd.Stage.Open(str(usd))
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetTimeCodesPerSecond() == pytest.approx(1.0 / frame_dt)
    assert stage.GetStartTimeCode() == 0 and stage.GetEndTimeCode() == 5
    data = stage.GetRootLayer().customLayerData
    with h5py.File(h5, "r") as f:
        assert json.loads(data["warp_mps_params"]) == json.loads(f.attrs["params"])
        names = frame_names(f)
    assert data["scene"] == "dam_break"
    assert len(names) == 6

    fluid = UsdGeom.Points(stage.GetPrimAtPath("/World/fluid"))
    walls = UsdGeom.Points(stage.GetPrimAtPath("/World/walls"))
    pv = UsdGeom.PrimvarsAPI(fluid.GetPrim())
    assert fluid.GetPointsAttr().GetTimeSamples() == [float(k) for k in range(6)]
    # walls are fixed in these scenes: one default value, no time samples
    assert walls.GetPointsAttr().GetNumTimeSamples() == 0
    first = read_frame(h5, 0)
    assert np.array_equal(np.asarray(walls.GetPointsAttr().Get()), first["positions"][first["kind"] != 0])
    for k in range(6):
        frame = read_frame(h5, k)
        assert frame["time"] == pytest.approx(k * frame_dt, abs=1e-12)
        m = frame["kind"] == 0
        # same float32 values in both files: exact equality
        np.testing.assert_array_equal(np.asarray(fluid.GetPointsAttr().Get(k)), frame["positions"][m])
        np.testing.assert_array_equal(np.asarray(fluid.GetVelocitiesAttr().Get(k)), frame["velocities"][m])
        np.testing.assert_array_equal(np.asarray(pv.GetPrimvar("pressure").Get(k)), frame["pressure"][m])
        speed = np.linalg.norm(frame["velocities"][m], axis=1)
        np.testing.assert_allclose(np.asarray(pv.GetPrimvar("speed").Get(k)), speed, rtol=1e-6, atol=1e-9)
        widths = np.asarray(fluid.GetWidthsAttr().Get(k))
        assert widths.shape == (m.sum(),) and np.all(widths == np.float32(L0))
        colors = np.asarray(fluid.GetDisplayColorAttr().Get(k))
        assert colors.shape == (m.sum(), 3) and np.all((colors >= 0) & (colors <= 1))
    assert pv.GetPrimvar("pressure").GetInterpolation() == UsdGeom.Tokens.vertex
    assert pv.GetPrimvar("speed").GetInterpolation() == UsdGeom.Tokens.vertex
    assert fluid.GetDisplayColorPrimvar().GetInterpolation() == UsdGeom.Tokens.vertex
    # the fluid moves (not one sample copied)
    assert not np.array_equal(np.asarray(fluid.GetPointsAttr().Get(0)), np.asarray(fluid.GetPointsAttr().Get(5)))


def test_surface_mesh_of_still_water_is_closed_with_the_fluid_volume(tmp_path):
    """Still water, 20 x 10 x 10 particles: the marching-cubes surface at phi = 1/2 of the B-spline fluid
    fraction lies on the faces of the particles' cells (warp_mps.surface_mesh), so it encloses N l0^3 up to
    the rounding of the block's edges and corners (measured -2.2 %); bound 5 % (issue 3)."""
    pytest.importorskip("pxr")
    from pxr import Usd, UsdGeom

    from warp_mps.surface_mesh import mesh_volume, open_edge_count

    usd = tmp_path / "still.usd"
    l0 = 0.01
    proc = run_cli(
        "run", "still_water", "--dim", 3, "--device", "cpu", "--particle-spacing", l0, "--set", "water_depth=0.1",
        "--set", "tank_height=0.14", "--end-time", 0.04, "--frame-dt", 0.02, "--usd", usd, "--usd-surface", "--quiet",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    stage = Usd.Stage.Open(str(usd))
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/World/surface"))
    fluid = UsdGeom.Points(stage.GetPrimAtPath("/World/fluid"))
    codes = mesh.GetPointsAttr().GetTimeSamples()
    assert codes == [0.0, 1.0, 2.0]
    for k in codes:
        verts = np.asarray(mesh.GetPointsAttr().Get(k))
        faces = np.asarray(mesh.GetFaceVertexIndicesAttr().Get(k)).reshape(-1, 3)
        assert np.all(np.asarray(mesh.GetFaceVertexCountsAttr().Get(k)) == 3)
        assert len(faces) > 1000
        assert open_edge_count(faces) == 0, f"frame {k}: edges not shared by exactly two faces"
        fluid_volume = len(fluid.GetPointsAttr().Get(k)) * l0**3
        error = mesh_volume(verts, faces) / fluid_volume - 1.0
        assert abs(error) < 0.05, f"frame {k}: mesh volume error {error:+.2%}, bound 5 %"


def test_surface_mesh_needs_3d(tmp_path):
    proc = run_cli("run", *DAM, "--end-time", 0.01, "--frame-dt", 0.01, "--usd", tmp_path / "x.usd", "--usd-surface")
    assert proc.returncode == 2 and "needs a 3D run" in proc.stderr, proc.stderr


# -- HDF5 after SIGKILL ---------------------------------------------------------------------------------
def _complete_frames(path: Path) -> int:
    """Frames readable now, with the writer still running (no SWMR: retried on a torn read)."""
    try:
        with h5py.File(path, "r", locking=False) as f:
            return sum(is_complete_frame(f[name]) for name in frame_names(f))
    except (OSError, KeyError, RuntimeError):
        return 0


def test_sigkill_leaves_every_finished_frame(tmp_path):
    out = tmp_path / "killed.h5"
    frame_dt = 0.01
    proc = subprocess.Popen(
        [sys.executable, "-m", "warp_mps", "run", *DAM, "--end-time", "5", "--frame-dt", str(frame_dt), "--h5", out],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 300
        seen = 0
        while seen < 3:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "the run wrote fewer than 3 frames in 300 s"
            time.sleep(0.05)
            seen = _complete_frames(out) if out.exists() else 0
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    with h5py.File(out, "r") as f:  # opens without h5clear
        names = frame_names(f)
        assert len(names) >= seen
        assert names == [f"Step#{k}" for k in range(len(names))]
        n = f["Step#0"]["x"].shape[0]
        for k, name in enumerate(names):
            g = f[name]
            assert is_complete_frame(g), name
            assert g.attrs["TimeValue"] == pytest.approx(k * frame_dt, abs=1e-9)
            for ds, dtype in FRAME_DATASETS.items():
                values = g[ds][()]
                assert values.dtype == dtype and values.shape == (n,), (name, ds)
                if values.dtype.kind == "f":
                    assert np.isfinite(values).all(), (name, ds)


# -- restart ----------------------------------------------------------------------------------------------
FIXED = ["--set", "fixed_time_step=0.0005", "--frame-dt", "0.01"]


def test_restart_n_plus_n_equals_2n_bit_for_bit(tmp_path):
    """N = 40 steps of dt = 0.5 ms, restarted, then 40 more == 80 steps in one run (cpu, same binary)."""
    full, half, cont = tmp_path / "full.h5", tmp_path / "half.h5", tmp_path / "cont.h5"
    assert run_cli("run", *DAM, *FIXED, "--end-time", 0.04, "--h5", full).returncode == 0
    assert run_cli("run", *DAM, *FIXED, "--end-time", 0.02, "--h5", half).returncode == 0
    assert read_frame(half, -1)["step"] == 40
    proc = run_cli("run", *DAM, *FIXED, "--end-time", 0.04, "--restart-from", half, "--h5", cont)
    assert proc.returncode == 0, proc.stderr
    a, b = read_frame(full, -1), read_frame(cont, -1)
    assert a["step"] == b["step"] == 80
    assert a["time"] == b["time"] == 0.04
    for name in ("x", "y", "z", "velocity_0", "velocity_1", "velocity_2", "pressure", "number_density"):
        assert np.array_equal(a[name], b[name]), name
    assert not np.array_equal(a["x"], read_frame(half, -1)["x"])  # it did move in the second half
    # the new file starts at the restart frame; the frames of the uninterrupted run follow
    assert read_frame(cont, 0)["time"] == 0.02 and read_frame(cont, 0)["step"] == 40
    assert "last_max_speed" in a["frame_attrs"]


def test_restart_appends_to_its_own_file(tmp_path):
    full, part = tmp_path / "full.h5", tmp_path / "part.h5"
    assert run_cli("run", *DAM, *FIXED, "--end-time", 0.04, "--h5", full).returncode == 0
    assert run_cli("run", *DAM, *FIXED, "--end-time", 0.02, "--h5", part).returncode == 0
    proc = run_cli("run", *DAM, *FIXED, "--end-time", 0.04, "--restart-from", part, "--h5", part)
    assert proc.returncode == 0, proc.stderr
    with h5py.File(full, "r") as f, h5py.File(part, "r") as g:
        assert frame_names(f) == frame_names(g) == [f"Step#{k}" for k in range(5)]
        for name in frame_names(f):
            assert f[name].attrs["Step"] == g[name].attrs["Step"]
            for ds in FRAME_DATASETS:
                assert np.array_equal(f[name][ds][()], g[name][ds][()]), (name, ds)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda p: None, "no such file"),
        (lambda p: p.write_bytes(b"not hdf5 at all"), "not a readable HDF5 file"),
        (lambda p: h5py.File(p, "w").close(), "not a warp-mps H5Part file"),
        ("other_param", "written with other parameters (courant"),
        ("other_scene", "written by scene 'still_water'"),
        ("no_frames", "holds no complete frame"),
    ],
)
def test_bad_restart_file_is_refused(tmp_path, make, message):
    path = tmp_path / "restart.h5"
    if make == "other_param":
        assert run_cli("run", *DAM, "--end-time", 0.01, "--frame-dt", 0.01, "--set", "courant=0.05", "--h5", path)
    elif make == "other_scene":
        args = ["still_water", "--device", "cpu", "--particle-spacing", 0.02, "--quiet"]
        assert run_cli("run", *args, "--end-time", 0.01, "--frame-dt", 0.01, "--h5", path).returncode == 0
    elif make == "no_frames":
        assert run_cli("run", *DAM, "--end-time", 0.01, "--frame-dt", 0.01, "--h5", path).returncode == 0
        with h5py.File(path, "a") as f:
            for name in frame_names(f):
                del f[name]["pressure"]
    else:
        make(path)
    out = tmp_path / "out.h5"
    proc = run_cli("run", *DAM, "--end-time", 0.05, "--frame-dt", 0.01, "--restart-from", path, "--h5", out)
    assert proc.returncode == 2, proc.stderr
    assert f"restart file {path}" in proc.stderr and message in proc.stderr, proc.stderr
    assert not out.exists()  # refused before any output is opened


# -- preview ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("source", ["h5", "usd"])
def test_preview_writes_a_png(tmp_path, source):
    if source == "usd":
        pytest.importorskip("pxr")
    import matplotlib.image

    path = tmp_path / f"run.{source}"
    assert run_cli("run", *DAM, "--end-time", 0.04, "--frame-dt", 0.01, f"--{source}", path).returncode == 0
    png = tmp_path / "frames.png"
    proc = run_cli("preview", path, "--frame", "0,2", "--frame", "-1", "--png", png, "--color", "pressure")
    assert proc.returncode == 0, proc.stderr
    image = matplotlib.image.imread(png)
    assert image.shape[0] > 200 and image.shape[1] > 600, image.shape  # three panels side by side
    rgb = image[..., :3]
    assert rgb.std() > 0.05, "blank image"
    assert np.mean(np.any(np.abs(rgb - 1.0) > 0.1, axis=-1)) > 0.02  # some ink on the white background

    proc = run_cli("preview", path, "--frame", "99", "--png", png)
    assert proc.returncode == 2 and "frame 99" in proc.stderr, proc.stderr
