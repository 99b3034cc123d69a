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


def test_the_hybrid_splits_sigma_between_the_curvature_and_the_potential():
    # potential_share f: the curvature's Dirichlet value carries (1 - f) sigma, the pair potential's C is f times
    # the potential model's (both linear in sigma, so the split is exact)
    from warp_mps.params import MPSParams
    from warp_mps.potential_tension import potential_coefficient
    from warp_mps.surface_tension import surface_tension_constants

    base = MPSParams(particle_spacing=2.5e-4, surface_tension=0.0589)
    hybrid = base.replace(potential_share=0.3)
    potential = base.replace(surface_tension_model="potential")
    assert surface_tension_constants(hybrid).sigma == pytest.approx(0.7 * 0.0589, rel=1e-6)
    assert potential_coefficient(hybrid) == pytest.approx(0.3 * potential_coefficient(potential), rel=1e-12)
    assert surface_tension_constants(base).sigma == pytest.approx(0.0589, rel=1e-6)


def _stable_roof(changes, end_time):
    from warp_mps.rayleigh_taylor import roof_run

    # W = 6 mm < 7.87 mm: surface tension holds every mode of the layer (linear theory: the first oscillates at
    # 60.5 / s); W / l0 = 24 at l0 = 0.25 mm, water at 100 C and its own viscosity
    base = {"surface_tension": 0.0589}
    return roof_run(
        spacing=2.5e-4, width=0.006, depth=0.006, gap=0.002, amplitude=2.5e-4, end_time=end_time, changes=base | changes
    )


def test_a_third_of_sigma_in_the_potential_holds_a_roof_that_surface_tension_holds():
    # Reference: linear theory of the layer (roof_linear_history): the first mode starts at a_0 (~1.4 l0 as cut)
    # and swings to -0.64 a_0 on average over 35-40 ms (first minimum -a_0 at 52 ms), never growing. a_1 is fitted
    # to the void's raster (cells of l0 / 2) over 24 columns of a roof ~0.6 l0 rough: a reading scatters by
    # ~0.25 l0 from step to step, so the run is read in 5 ms means: none above a_0 + 0.25 l0 (no growth), and the
    # last (35-40 ms) below -0.4 a_0 (the swing through zero; measured -0.69 a_0). "Holds": at most 5 particles
    # in the void (measured 0-3; the curvature model alone has 12 there by 14 ms, test below). The vapour is kept
    # (bubble_keep_fragment_vapour, the default): m_v at 40 ms at least 0.97 m_v0 (measured 0.990; with B's rule,
    # venting every sliver the rough roof cuts off, 0.857).
    run = _stable_roof({"potential_share": 0.3}, 0.04)
    l0, a0 = 2.5e-4, run["mode"][0]
    t, a = run["times"], run["mode"]
    means = [a[(t >= s) & (t < s + 0.005)].mean() for s in np.arange(0.0, 0.04, 0.005)]
    assert run["ended"] == "end_time"
    assert run["vapour_mass"][-1] >= 0.97 * run["vapour_mass"][0]
    assert run["rain"].max() <= 5
    assert max(abs(m) for m in means) <= a0 + 0.25 * l0
    assert means[-1] < -0.4 * a0


@pytest.mark.slow
def test_the_curvature_model_alone_lets_the_roof_rain():
    # the finding the hybrid answers (docs/boiling.md): no restoring below ~5 l0, the roof rains within 10-15 ms
    run = _stable_roof({}, 0.04)
    assert run["rain"].max() > 5
