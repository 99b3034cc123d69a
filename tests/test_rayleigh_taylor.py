"""The liquid layer on a vapour layer (warp_mps.rayleigh_taylor): linear theory against its known limits, and the
scene's void at the pressure of the liquid resting on it."""

import numpy as np
import pytest

from warp_mps.params import ParameterError
from warp_mps.rayleigh_taylor import roof_linear_history, roof_matrix, roof_modes, roof_scene, stable_width

G = 9.81
CAPILLARY = 0.0589 / 958.0  # water at 100 C [m^3/s^2]


@pytest.mark.parametrize("depth", [1e-3, 1e-2, 0.1])
def test_without_surface_tension_the_slab_grows_at_sqrt_gk_whatever_its_depth(depth):
    # Ott 1972 (Phys. Rev. Lett. 29): a free slab accelerated by g has n^2 = +-g k, independent of its thickness
    k = np.pi / 0.024
    assert roof_modes(k, depth, G, 0.0) == pytest.approx([G * k, -G * k], rel=1e-12)


def test_a_deep_layer_grows_as_the_classical_underside():
    # kH = 30: the top decouples; the underside obeys n^2 = g k - sigma k^3 / rho (Chandrasekhar 1961, ch. X,
    # massless lower fluid), the top n^2 = -(g k + sigma k^3 / rho) (capillary-gravity waves)
    k = np.pi / 0.012
    n2 = roof_modes(k, 30.0 / k, G, CAPILLARY)
    assert n2[0] == pytest.approx(G * k - CAPILLARY * k**3, rel=1e-9)
    assert n2[1] == pytest.approx(-(G * k + CAPILLARY * k**3), rel=1e-9)


def test_the_layer_is_stable_below_the_capillary_width():
    wc = stable_width(G, CAPILLARY)
    assert wc == pytest.approx(np.pi * np.sqrt(0.0589 / (958.0 * G)), rel=1e-12)  # 7.87 mm
    for depth in (2e-3, 2e-2):
        assert roof_modes(np.pi / (0.98 * wc), depth, G, CAPILLARY)[0] < 0.0
        assert roof_modes(np.pi / (1.02 * wc), depth, G, CAPILLARY)[0] > 0.0


def test_the_linear_history_solves_its_equation_from_rest():
    k, depth, a0 = np.pi / 0.024, 0.01, 1e-3
    dt = 1e-5
    t = np.arange(0.0, 0.05, dt)
    eta = roof_linear_history(t, a0, k, depth, G, CAPILLARY)
    assert eta[0] == pytest.approx([a0, 0.0], abs=1e-15)
    assert (eta[1] - eta[0]) / dt == pytest.approx([0.0, 0.0], abs=a0 * 1e3 * dt)  # at rest: O(M a0 dt)
    second = (eta[2:] - 2.0 * eta[1:-1] + eta[:-2]) / dt**2
    expected = eta[1:-1] @ roof_matrix(k, depth, G, CAPILLARY).T
    # central difference error (dt^2 / 12) eta'''' ~ (dt^2 / 12) n^4 eta: 1e-7 relative at n ~ 40 / s
    assert np.max(np.abs(second - expected)) < 1e-5 * np.max(np.abs(expected))


def test_the_void_starts_at_the_pressure_of_the_layer_on_it():
    from warp_mps.solver import MPSSolver

    width, depth, gap, l0 = 0.012, 0.006, 0.003, 1e-3
    scene, p = roof_scene(l0, width=width, depth=depth, gap=gap, amplitude=5e-4, settle=0.02)
    fluid = scene.positions[scene.kinds == 0]
    x = fluid[:, 0].astype(np.float64)
    assert np.all(fluid[:, 1] >= gap + 5e-4 * np.cos(np.pi * x / width) - 1e-7)
    solver = MPSSolver(scene, p)
    solver.step()
    (bubble,) = solver.bubbles.bubbles.values()
    # p_b = p_0 + rho g (surface - gap), the hydrostatic pressure at the mean roof (breathing_excess)
    surface = solver.bubbles.surface_level
    assert bubble.pressure == pytest.approx(p.ambient_pressure + p.density * G * (surface - gap), abs=1.0)
    assert bubble.volume == pytest.approx(width * gap, rel=0.15)  # the raster's edge: l0 / 2 of G, and the bed


def test_roof_scene_refuses_an_amplitude_that_reaches_the_bed():
    with pytest.raises(ParameterError, match="amplitude"):
        roof_scene(1e-3, width=0.012, depth=0.006, gap=0.003, amplitude=0.003)
