"""Wave tank of paper 4.2: wavemaker theory, the moving wall on the device, and the waves it makes."""

import math

import numpy as np
import pytest

from warp_mps import MPSParams, MPSSolver, ParameterError, build_scene
from warp_mps.analysis import surface_elevation, wave_statistics
from warp_mps.run import simulate
from warp_mps.wavemaker import linear_stroke, wavenumber


def test_wavenumber_solves_the_dispersion_relation():
    for period, depth in ((1.0, 0.15), (2.0, 0.5), (0.5, 1.0)):
        k = wavenumber(period, depth)
        omega = 2 * math.pi / period
        assert 9.81 * k * math.tanh(k * depth) == pytest.approx(omega**2, rel=1e-12)


def test_group_velocity_limits():
    # Shallow water: c_g -> sqrt(g h); deep water: c_g -> g / (2 omega) (half the phase speed).
    from warp_mps.wavemaker import group_velocity

    g, h = 9.81, 1.0
    k = 1e-4
    omega = math.sqrt(g * k * math.tanh(k * h))
    assert group_velocity(k, h, omega) == pytest.approx(math.sqrt(g * h), rel=1e-6)
    k = 50.0
    omega = math.sqrt(g * k * math.tanh(k * h))
    assert group_velocity(k, h, omega) == pytest.approx(g / (2 * omega), rel=1e-9)


def test_linear_stroke_limits():
    # Shallow water (kh -> 0): H/S -> kh for a piston, kh/2 for a bed-hinged flap; deep water (kh -> inf):
    # H/S -> 2 for a piston and 2 (1 - 1/kh) for a flap (Dean & Dalrymple, Fig. 6.3 and eq. 6.9 expanded).
    h, H = 1.0, 0.01
    for kh, piston, flap in ((1e-3, 1e-3, 0.5e-3), (100.0, 2.0, 1.98)):
        assert H / linear_stroke("piston", H, kh / h, h) == pytest.approx(piston, rel=1e-3)
        assert H / linear_stroke("flap", H, kh / h, h) == pytest.approx(flap, rel=1e-3)


def test_wall_follows_the_prescribed_motion(device):
    # After n steps the wavemaker particles sit at rest + xi(y, t) with velocity dxi/dt (kernels.wall_motion
    # against the host formula of warp_mps.wavemaker, float32 positions: 1e-6 m); the fluid count is kept.
    p = MPSParams(particle_spacing=0.02)
    for kind in ("stokes2", "piston", "flap"):
        scene = build_scene("wave_breaking", p, wavemaker=kind, flat_length=0.4, ramp_periods=0.5)
        solver = MPSSolver(scene, p, device=device)
        for _ in range(40):
            solver.step()
        snap = solver.snapshot()
        idx = scene.moving_indices
        rest = scene.positions[idx]
        m = scene.wall_motion
        expected = np.array([m.displacement(max(float(y), 0.0), solver.time) for y in rest[:, 1]])
        np.testing.assert_allclose(snap["positions"][idx, 0] - rest[:, 0], expected[:, 0], atol=2e-6)
        np.testing.assert_allclose(snap["velocities"][idx, 0], expected[:, 1], rtol=1e-5, atol=1e-6)
        assert np.isfinite(snap["positions"]).all()
        assert (scene.kinds == 0).sum() == np.isfinite(snap["positions"][scene.kinds == 0]).all(axis=1).sum()


def test_wave_tank_options_are_validated():
    p = MPSParams(particle_spacing=0.01)
    with pytest.raises(ParameterError, match="wavemaker = 'paddle'"):
        build_scene("wave_breaking", p, wavemaker="paddle")
    with pytest.raises(ParameterError, match="wave_height = 0.2: must be <= 0.78 water_depth"):
        build_scene("wave_breaking", p, wave_height=0.2)
    with pytest.raises(ParameterError, match="slope = 2.0"):
        build_scene("wave_breaking", p, slope=2.0)
    with pytest.raises(ParameterError, match="2D"):
        build_scene("wave_breaking", MPSParams(dim=3, particle_spacing=0.01))


@pytest.mark.slow
def test_waves_as_asked():
    # h/l0 = 15, H = 0.06 m, T = 1.2 s, 2nd-order Stokes wavemaker ramped over 2 T. Gauge at x = 2h (past
    # the near field of the generator). Window: from the first full-amplitude wave (ramp end + travel at the
    # group velocity) to the return of that wave from the shoreline; what comes back inside it was sent
    # during the ramp (smaller) and lost most of its height breaking. Issue bounds: H within 10 %, T 2 %.
    h, H, T = 0.15, 0.06, 1.2
    p = MPSParams(particle_spacing=h / 15)
    scene = build_scene("wave_breaking", p, wave_height=H, wave_period=T, water_depth=h)
    solver = MPSSolver(scene, p, device="cpu")
    x_gauge = 2 * h
    times, eta = [], []

    def on_frame(s, k):
        snap = s.snapshot()
        times.append(s.time)
        eta.append(surface_elevation(snap["positions"], snap["kinds"], x_gauge, p.particle_spacing, h))

    m = scene.wall_motion
    t_start, t_end = m.gauge_window(x_gauge, scene.info["shoreline"])
    simulate(solver, end_time=t_end, frame_dt=0.02, on_frame=on_frame)
    stats = wave_statistics(np.array(times), np.array(eta), t_start, t_end, smooth=0.1 * T)
    assert stats["waves"] >= 1
    assert abs(stats["height"] / H - 1.0) < 0.10, stats
    assert abs(stats["period"] / T - 1.0) < 0.02, stats


def test_example_smoke(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    example = Path(__file__).resolve().parent.parent / "examples" / "wave_breaking.py"
    proc = subprocess.run(
        [
            sys.executable,
            str(example),
            "--device",
            "cpu",
            "--num-frames",
            "2",
            "--stage-path",
            "None",
            "--resolution",
            "6",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
