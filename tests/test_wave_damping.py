"""The damping tool's pieces (issue 4, tools/wave_damping.py) on synthetic gauges with exact answers."""

import math

import numpy as np
import pytest

from warp_mps.wave_damping import damping_rate, gauge_heights, viscous_damping_rates
from warp_mps.wavemaker import group_velocity, wavenumber


def _stokes_like(t, a, omega, phase=0.0):
    # a cos + (a/8) cos 2: crest a + a/8 at theta = 0, trough -a + a/8 at theta = pi (4 b < a): H = 2a exactly
    th = omega * t + phase
    return a * np.cos(th) + a / 8.0 * np.cos(2.0 * th)


def test_zero_crossing_heights_of_a_decaying_stokes_like_train():
    """Two gauges of a train H(x) = H1 exp(-delta x), crest-trough asymmetric: the heights and the rate come back.

    Sampling T/400 misses the true extremes by at most a (1 - cos(pi/400)) ~ 3e-5 a per extreme, and the
    linearly interpolated crossings fall inside one sample, so heights agree to 1e-4 relative."""
    T, a1, delta, dx = 0.8, 0.025, 0.3, 0.82
    omega = 2 * math.pi / T
    t = np.arange(0.0, 6.0, T / 400)
    a2 = a1 * math.exp(-delta * dx)
    st1 = gauge_heights(t, _stokes_like(t, a1, omega), 1.0, 5.0, smooth=0.0)
    st2 = gauge_heights(t, _stokes_like(t, a2, omega, phase=-1.3), 1.0, 5.0, smooth=0.0)
    # 4 s = 5 periods hold 5 up-crossings, 4 complete waves
    assert st1["waves"] == st2["waves"] == 4
    assert st1["height"] == pytest.approx(2 * a1, rel=1e-4)
    assert st2["height"] == pytest.approx(2 * a2, rel=1e-4)
    assert st1["period"] == pytest.approx(T, rel=1e-4)
    assert st1["height_std"] < 1e-4 * 2 * a1
    rate = damping_rate(0.3, st1["height"], 0.3 + dx, st2["height"])
    # d ln H = 2e-4 (two heights at 1e-4) over dx: the rate within 2e-4 / 0.82 = 2.5e-4 1/m
    assert rate == pytest.approx(delta, abs=2.5e-4)


def test_running_mean_removes_the_jitter_and_scales_the_wave_exactly():
    """A box mean of n samples (n odd: centred) zeroes a jitter of period n samples exactly and scales a sine of
    frequency omega by F = sin(n omega dt / 2) / (n sin(omega dt / 2)); the measured height is 2 a F."""
    T, a = 0.8, 0.02
    omega = 2 * math.pi / T
    dt = T / 400
    n = 41  # smooth = n dt = 0.1025 T, as the tool's 0.1 T
    t = np.arange(0.0, 6.0, dt)
    jitter = 0.3 * a * np.sin(2 * math.pi * np.arange(len(t)) / n)
    st = gauge_heights(t, a * np.sin(omega * t) + jitter, 1.0, 5.0, smooth=n * dt)
    factor = math.sin(n * omega * dt / 2) / (n * math.sin(omega * dt / 2))
    assert st["waves"] == 4  # up-crossings at 1.6, ..., 4.8 s
    # without the mean the jitter would add up to 0.6 a to every height
    assert st["height"] == pytest.approx(2 * a * factor, rel=1e-4)


def test_viscous_rates_against_an_energy_balance_by_quadrature():
    """delta_b from the closed form against D / (2 F) with the Stokes-layer dissipation integrated numerically
    (u = U [cos wt - exp(-z/d) cos(wt - z/d)], d = sqrt(2 nu / w)) and F = E c_g of linear theory."""
    nu, g, h = 1.0e-6, 9.81, 0.15
    for T in (0.8, 1.2, 3.0):
        omega = 2 * math.pi / T
        k = wavenumber(T, h, g)
        cg = group_velocity(k, h, omega)
        rates = viscous_damping_rates(k, h, omega, nu, cg)
        a = 0.01
        ub = a * omega / math.sinh(k * h)
        d = math.sqrt(2 * nu / omega)
        z = np.linspace(0.0, 20 * d, 4001)  # dudz^2 ~ exp(-2z/d): the tail beyond 20 d is e^-40
        wt = np.linspace(0.0, 2 * math.pi, 13)[:-1]  # the mean of a degree-2 trig polynomial: exact
        zz, ww = np.meshgrid(z, wt, indexing="ij")
        dudz = ub * np.exp(-zz / d) / d * (np.cos(ww - zz / d) - np.sin(ww - zz / d))
        dissipation = np.trapezoid(nu * (dudz**2).mean(axis=1), z)  # per unit area and density
        flux = 0.5 * g * a * a * cg
        assert rates["bottom"] == pytest.approx(dissipation / (2 * flux), rel=1e-3)
        assert rates["interior"] == pytest.approx(2 * nu * k * k / cg, rel=1e-12)
        assert rates["total"] == pytest.approx(rates["bottom"] + rates["interior"], rel=1e-12)


def test_damping_rate_refuses_bad_input():
    with pytest.raises(ValueError):
        damping_rate(1.0, 0.05, 0.5, 0.04)
    with pytest.raises(ValueError):
        damping_rate(0.0, 0.05, 1.0, 0.0)


def test_a_splash_through_the_mean_level_does_not_split_a_wave():
    """A narrow spike rising through the mean level in one trough adds an up-crossing;
    min_crest = T/4 skips it (it stays above the mean for T/20), so 4 waves of period T remain (crossings of the
    sine are exact to the sampling)."""
    T, a = 0.8, 0.02
    omega = 2 * math.pi / T
    t = np.arange(0.0, 6.0, T / 400)
    eta = a * np.sin(omega * t)
    spike = np.abs(t - (2.4 + 0.7 * T)) < T / 40  # in the trough of the wave from 2.4 s, where sin < -0.7
    eta[spike] += 1.8 * a
    plain = gauge_heights(t, eta, 1.0, 5.0, smooth=0.0)
    merged = gauge_heights(t, eta, 1.0, 5.0, smooth=0.0, min_crest=0.25 * T)
    assert plain["waves"] == 5
    assert merged["waves"] == 4
    assert merged["periods"] == pytest.approx([T] * 4, abs=1e-3 * T)
