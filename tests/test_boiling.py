"""Issue 9, items 6-7 (engineer C): the nucleate boiling scene's initial state, Fritz's departure diameter, the
bubble's radius from its void volume, the contact angle at the heated wall only, and the heat balance of a short run
(docs/boiling.md, "The nucleate boiling scene (engineer C)")."""

import math

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSSolver, build_scene
from warp_mps.boiling import (
    NucleateBoilingOptions,
    fritz_departure_diameter,
    scene_params,
    vapour_temperature,
    waiting_time,
)
from warp_mps.boiling_analysis import departure, equivalent_radius, run_boiling
from warp_mps.bubbles import find_voids
from warp_mps.params import ParameterError

wp.config.log_level = wp.LOG_WARNING

SIGMA = 0.0589  # water at 100 C [N/m]


def _params(**changes):
    return scene_params(**changes)  # surface tension 0.0589 N/m, 45 deg, viscosity x 30, interface release time


def test_initial_temperature_is_t_sat_at_the_interface_and_the_conduction_profile_away_from_it():
    # Away from the bubble: a half space at rest whose surface was raised to T_w at t = 0 (Carslaw & Jaeger 1959, 2.4),
    # T = T_b + (T_w - T_b) erfc(y / (2 sqrt(alpha t_w))), t_w from Han & Griffith's criterion; the first liquid ring
    # (within l0 of the interface) at T_sat; between, values between the two (the smoothstep blend).
    from scipy.special import erfc

    p = _params()
    scene = build_scene("nucleate_boiling", p)
    o = scene.options
    t_w = scene.info["waiting_time"]
    alpha = p.thermal_conductivity / (p.density * p.specific_heat)
    fluid = scene.kinds == 0
    x = scene.positions[fluid, :2].astype(np.float64)
    temp = scene.temperature[fluid].astype(np.float64)
    cx, cy = scene.info["bubble_centre"]
    d = np.hypot(x[:, 0] - cx, x[:, 1] - cy) - o.bubble_radius
    l0 = p.particle_spacing
    profile = o.bulk_temperature + (o.wall_temperature - o.bulk_temperature) * erfc(
        x[:, 1] / (2 * math.sqrt(alpha * t_w))
    )
    far = d >= (1.0 + o.interface_blend) * l0
    ring = d < l0
    assert ring.sum() >= 10 and far.sum() > 0.9 * fluid.sum()
    np.testing.assert_allclose(temp[far], profile[far], atol=1e-4)  # float32 storage of ~373 K: ulp 3e-5 K
    np.testing.assert_allclose(temp[ring], p.saturation_temperature, atol=1e-4)
    mid = ~far & ~ring
    lo, hi = np.minimum(profile[mid], p.saturation_temperature), np.maximum(profile[mid], p.saturation_temperature)
    assert np.all((temp[mid] >= lo - 1e-4) & (temp[mid] <= hi + 1e-4))
    # the criterion: the conduction profile at the placed bubble's top, y = R_0 (1 + cos 45), is the vapour's T_v
    y_top = o.bubble_radius * (1.0 + math.cos(math.radians(o.contact_angle)))
    t_top = o.bulk_temperature + (o.wall_temperature - o.bulk_temperature) * erfc(y_top / (2 * math.sqrt(alpha * t_w)))
    assert abs(t_top - vapour_temperature(p, o.bubble_radius)) < 1e-9
    # T_v: Clausius-Clapeyron with the 2D Laplace jump sigma / R, rho_v = p_0 / (R_v T_sat) = 0.588 kg/m^3
    rho_v = 101325.0 / (461.5 * 373.15)
    assert abs(vapour_temperature(p, 3e-4) - 373.15 * (1 + SIGMA / 3e-4 / (rho_v * 2.257e6))) < 1e-9
    # hotter wall, shorter wait (the layer need not reach as far): 106 / 110 / 114 C
    waits = [waiting_time(p, NucleateBoilingOptions(wall_temperature=273.15 + tw)) for tw in (106.0, 110.0, 114.0)]
    assert waits[0] > waits[1] > waits[2] > 0.0
    # a wall below T_v: no waiting time, refused
    from warp_mps import ParameterError

    with pytest.raises(ParameterError, match="wall_temperature"):
        waiting_time(p, NucleateBoilingOptions(wall_temperature=373.15))


def test_fritz_departure_diameter():
    # Fritz 1935: D_d = 0.0208 theta sqrt(sigma / (g (rho_l - rho_v))), theta in degrees. The capillary length of
    # water at 100 C is sqrt(0.0589 / (9.81 x 957.4)) = 2.504 mm (tables: ~2.5 mm), so at 45 deg D_d = 0.936 x 2.504 =
    # 2.344 mm, a departure radius of 1.17 mm ("about 1.2 mm", issue 9).
    p = _params()
    d = fritz_departure_diameter(p, 45.0)
    assert abs(d - 2.344e-3) < 1e-6, d
    assert abs(d / fritz_departure_diameter(p, 90.0) - 0.5) < 1e-12  # linear in theta


def test_equivalent_radius_of_the_bubble_from_its_void_on_the_lattice():
    # The scene's bubble is a lattice hole at the wall: its void (warp_mps.bubbles) is exactly the removed particles'
    # cells, N l0^2 (the wall surface lies l0/2 beyond the wall row, as the liquid's edge beyond its outer row), so
    # R_eq = sqrt(N l0^2 / pi) to round-off; against the circle of R_0 cut at 45 deg, N l0^2 differs by the lattice's
    # quantisation, bounded by the perimeter's half-cell band: |A_N - A| <= (perimeter) l0 / 2.
    p = _params()
    scene = build_scene("nucleate_boiling", p)
    l0 = p.particle_spacing
    voids = find_voids(scene.positions.astype(np.float64), p)
    (k,) = voids.bubbles
    n = scene.info["removed"]
    r_eq = float(equivalent_radius(voids.volumes[k], 2))
    assert abs(r_eq / math.sqrt(n * l0 * l0 / math.pi) - 1.0) < 1e-9
    r0, h = 3.0e-4, 3.0e-4 * math.cos(math.radians(45.0))
    half = math.acos(-h / r0)  # half the arc above the wall
    area = r0 * r0 * (half - math.sin(half) * math.cos(half))  # disc less the segment below y = 0
    perimeter = 2 * r0 * half + 2 * r0 * math.sin(half)
    assert abs(voids.volumes[k] - area) <= 0.5 * perimeter * l0, (voids.volumes[k], area)
    # 3D: the sphere of the same volume
    assert abs(float(equivalent_radius(4.0 / 3.0 * math.pi * 8.0, 3)) - 2.0) < 1e-12


def test_departure_is_the_last_time_the_bubble_leaves_the_wall():
    t = np.arange(8) * 1e-3
    assert departure(t, [True, True, False, True, True, False, False, False]) == 5
    assert departure(t, [True] * 8) is None
    assert departure(t, [False] * 8) is None
    # off the wall only in the last samples: not seen to depart unless that lasts `hold`
    assert departure(t, [True, True, False, True, True, False, False, False], hold=t[7] - t[5]) == 5
    assert departure(t, [True, True, False, True, True, False, False, False], hold=1.01 * (t[7] - t[5])) is None


def test_contact_angle_only_at_the_heated_wall():
    # nucleate_boiling's Scene.contact_walls: the bottom wall and dummies under the pool; after a step, every particle
    # given the contact-angle normal lies at the bubble's foot (near the bottom, within 2 R_0 of the centre), none at
    # the side walls where the open surface meets them. With contact_walls = None (every wall, engineer A's default)
    # the side walls' surface particles take it too (the test can fail).
    import dataclasses

    p = _params()
    scene = build_scene("nucleate_boiling", p)
    cx = scene.info["bubble_centre"][0]
    for walls, side_expected in ((scene.contact_walls, False), (None, True)):
        s = MPSSolver(dataclasses.replace(scene, contact_walls=walls), p, device="cpu")
        s.step()
        contact = s.surface_tension.contact.numpy().astype(bool)
        x = s.positions_star.numpy()[contact]
        foot = np.abs(x[:, 0] - cx) < 2.0 * 3.0e-4
        assert foot.sum() >= 2
        side = (x[:, 0] < 3 * p.particle_spacing) | (x[:, 0] > 0.006 - 3 * p.particle_spacing)
        assert bool(side.any()) == side_expected, x[side]
        if not side_expected:
            assert foot.all()


@pytest.mark.parametrize("interface_mirror, band", [(False, 1.0), (True, 1.0), (False, 4.0)])
def test_heat_from_the_wall_is_the_latent_plus_the_sensible_heat(interface_mirror, band):
    # Eq. 3's pair terms are antisymmetric: the heat the bottom wall conducts into the liquid (its pair terms, summed
    # on the host each step, WallHeatMeter) is the rise of the liquid's sensible heat plus the latent heat taken at the
    # bubble's interface (side walls adiabatic, the open surface has no neighbours beyond). Tolerance: float32
    # storage of T (ulp 3.05e-5 K at 256-512 K; eq. 3's update is Kahan-compensated, so at most one ulp of drift per
    # particle over the run) times rho C_p l0^2 = 0.0404 J/(m K),
    # plus the latent accumulators (float32 E_i <= rho h_fg l0^2 = 21.6 J/m, ulp 1.9e-6 J/m, one rounding per interface
    # particle per step), plus 1e-5 relative (the wall terms summed in float32 on the device, float64 here).
    # interface_thermal_mirror (session 10) moves heat from the liquid near the bubble to its interface rows,
    # Kahan-compensated like eq. 3, so the same bound holds. With the thermal band (warp_mps.thermal_band) the wall's
    # heat reaches the particles partly through the band: run_boiling adds the change the band makes to the particles'
    # T (exact in float32: the difference of two close floats) and the particles it sets restart their Kahan sums, so
    # the same bound holds.
    p = _params(interface_thermal_mirror=interface_mirror)
    scene = build_scene("nucleate_boiling", p, band_refinement=band)
    s = MPSSolver(scene, p, device="cpu")
    h = run_boiling(s, end_time=4.0e-4)
    n_fluid = scene.fluid_count
    steps = len(h.times)
    heat_capacity = p.density * p.specific_heat * p.particle_spacing**2
    interface = 60  # the bubble's surface rows at R <= 0.5 mm: < 2 pi R / l0 x 2 rows
    bound = n_fluid * 3.05e-5 * heat_capacity + steps * interface * 1.9e-6
    wall = h.conduction[-1]
    balance = h.latent[-1] + h.sensible[-1]
    # the order of the flow (so the balance is not 0 = 0): the half space's wall flux k (T_w - T_b) / sqrt(pi alpha
    # t_w) over the 6 mm wall for the run's time; the scene's mirror wall conducts it away from the bubble (the test
    # below), and the bubble's foot covers part of the wall: 0.3-1.2 of it
    alpha = p.thermal_conductivity / (p.density * p.specific_heat)
    flux = p.thermal_conductivity * 14.0 / math.sqrt(math.pi * alpha * scene.info["waiting_time"])
    ratio = wall / (flux * 0.006 * h.times[-1])
    assert 0.3 < ratio < 1.2, ratio
    assert abs(wall - balance) <= bound + 1e-5 * abs(wall), (wall, balance, bound)
    assert h.latent[-1] > 0.0  # the superheated foot evaporates
    assert 2.5e-4 < h.radius[0] < 3.5e-4 and all(np.isfinite(h.radius))


@pytest.mark.parametrize("wall, band", [("mirror", 1.0), ("fixed", 1.0), ("mirror", 4.0)])
def test_heated_wall_conducts_the_boundary_layers_heat_away_from_the_bubble(wall, band):
    # Reference: the scene's liquid starts as the half space of the waiting period (T_b + dT erfc(y / 2 sqrt(alpha
    # t_w)), wall surface y = 0), so away from the bubble the wall keeps conducting k dT / sqrt(pi alpha t) per unit
    # area: waiting_heat(t_w + t) - waiting_heat(t_w) over the run (Carslaw & Jaeger 1959, 2.4). Measured on the wall
    # bins more than 2 mm from the bubble's axis (1 mm from the side walls), where the bubble's push has not reached
    # the wall layer in 2 ms (its growth moves the liquid by < 0.2 mm there). The scene's "mirror" wall (2 T_w - T_i):
    # 0.97-0.99 of it over 5-20 ms (docs/boiling.md, "The heated wall's conduction"); tolerance 5 %, the image's
    # error for the first rows (exact only for the wall particle at the fluid particle's own depth) plus the side
    # walls' adiabatic cut within r_e of the bins. The wall particles at their own T_w put the Dirichlet condition
    # ~0.8 l0 below the surface (docs/mafl.md) and start at half the flux: < 0.6 of it (not the scene's choice).
    # With the thermal band (h_0 = l0 / 4) the wall's heat comes through the band's points, within the same 5 %.
    from warp_mps.boiling_analysis import far_wall_heat_ratio

    p = _params(thermal_wall=wall)
    scene = build_scene("nucleate_boiling", p, band_refinement=band)
    h = run_boiling(MPSSolver(scene, p, device="cpu"), end_time=2.0e-3)
    ratio = far_wall_heat_ratio(h.wall_profile[-1], h.times[-1], p, scene.info, 14.0, distance=2.0e-3)[0]
    if wall == "mirror":
        assert abs(ratio - 1.0) < 0.05, ratio
    else:
        assert ratio < 0.6, ratio


def test_run_boiling_stops_when_asked_and_keeps_what_it_measured():
    # stop (e.g. a wall-time budget, tools/boiling_run.py --wall-limit) is polled after each step: True ends the run
    # there, before end_time, with every measured step in the history.
    p = _params()
    s = MPSSolver(build_scene("nucleate_boiling", p), p, device="cpu")
    polls = []
    h = run_boiling(s, end_time=4.0e-4, stop=lambda: polls.append(s.time) or len(polls) >= 3)  # ~14 steps without
    assert len(h.times) == len(h.radius) == 3 and h.times == polls
    assert s.time < 2.0e-4


def test_interface_release_time_gives_up_the_fraction_dt_over_tau():
    # kernels.absorb_interface_heat with tau > 0: an interface particle at T_sat + dT gives up rho C_p V dT dt / tau
    # per step as latent heat (its T falls by dT dt / tau), the rest stays; tau = 0: all of it, T = T_sat (B's rule).
    from warp_mps import kernels as K

    c = K.PhaseChangeConstants()
    c.saturation_temperature = 373.15
    c.heat_capacity = 0.0404
    c.latent_capacity = 21.6
    c.park_origin = wp.vec3(1.0, 0.0, 0.0)
    c.park_pitch = 1.0
    c.masked = 0
    dt, tau, excess = 1.0e-5, 4.0e-5, 8.0
    for release, fraction in ((tau, dt / tau), (0.0, 1.0)):
        c.release_time = release
        one = dict(dtype=wp.uint8, device="cpu")
        temperature = wp.array([373.15 + excess], dtype=float, device="cpu")
        latent = wp.zeros(1, dtype=float, device="cpu")
        absorbed = wp.zeros(1, dtype=float, device="cpu")
        wp.launch(
            K.absorb_interface_heat,
            dim=1,
            inputs=[
                c,
                wp.array([1], **one),
                wp.array([1], **one),
                wp.array([dt, 1.0 / dt**2], dtype=float, device="cpu"),
            ],
            outputs=[
                wp.zeros(1, dtype=wp.int8, device="cpu"),
                temperature,
                wp.zeros(1, dtype=float, device="cpu"),
                latent,
                absorbed,
                wp.zeros(1, dtype=wp.vec3, device="cpu"),
                wp.zeros(1, dtype=wp.vec3, device="cpu"),
                wp.zeros(1, dtype=wp.int32, device="cpu"),
            ],
            device="cpu",
        )
        q = c.heat_capacity * excess * fraction
        assert abs(absorbed.numpy()[0] / q - 1.0) < 1e-5 and abs(latent.numpy()[0] / q - 1.0) < 1e-5
        assert abs(temperature.numpy()[0] - (373.15 + excess * (1.0 - fraction))) < 1e-4


# -- issue 9, second slice (engineer C): the balanced start, removal of thrown liquid, r-z mapping, the cycle
def test_balanced_start_holds_the_laplace_jump_at_the_placed_volume():
    # BubbleSpec.breathing_excess = sigma / R_0: the first step's vapour mass is
    # m_v = p_h V_b / (R_v T_sat (1 - dp / K)), so the breathing law p_b = p_h + K (V_eq - V_b) / V_eq gives
    # p_b - p_h = dp exactly at the measured V_b (float64 host arithmetic: 1e-9 relative); without it p_b is the
    # hydrostatic pressure of the cut circle's centre (the void then shrinks by dp / K).
    p = _params()
    jump = SIGMA / 3.0e-4
    gas = p.vapour_gas_constant * p.saturation_temperature
    for balanced in (True, False):
        s = MPSSolver(build_scene("nucleate_boiling", p, balanced_start=balanced), p, device="cpu")
        s.step()
        (b,) = s.bubbles.history[0][1]
        ident, volume, pressure, centroid, mass, _ = b
        ph = s.bubbles.hydrostatic_pressure(centroid[1])
        if balanced:
            assert abs((pressure - ph) - jump) <= 1e-9 * ph, (pressure - ph, jump)
            expected = ph * volume / (gas * (1.0 - jump / p.bubble_stiffness))
            assert abs(mass - expected) <= 1e-9 * expected
        else:  # m_v from the spec's hydrostatic pressure at the cut circle's centre, not the void's centroid: rho g R_0
            assert abs(pressure - ph) <= p.density * p.gravity * 3.0e-4, pressure - ph
    with pytest.raises(ParameterError, match="bubble_stiffness"):
        build_scene("nucleate_boiling", p.replace(bubble_stiffness=150.0))


def test_escaped_liquid_is_removed_with_its_enthalpy_counted():
    # A fluid particle above the side walls' top - removal_margin l0 leaves (kind INACTIVE, parked) before the step:
    # count 1, heat rho C_p l0^2 (T_i - T_sat); the others stay. Without the removal it would be outside the domain
    # once it passed the walls' top (the run's end at 114 C, docs/boiling.md).
    from warp_mps.boiling import EscapeRemoval

    p = _params()
    scene = build_scene("nucleate_boiling", p, tank_width=0.002, water_depth=0.002)
    height = scene.info["removal_height"]
    fluid = np.flatnonzero(scene.kinds == 0)
    top = fluid[np.argmax(scene.positions[fluid, 1])]
    scene.positions[top, 1] = height + 0.5 * p.particle_spacing  # thrown up, still inside the domain
    s = MPSSolver(scene, p, device="cpu")
    removal = EscapeRemoval(s)
    assert removal.apply() == 1 and removal.count == 1
    kinds = s.kinds.numpy()
    assert kinds[top] == 3 and (kinds[fluid] == 0).sum() == len(fluid) - 1
    hc = p.density * p.specific_heat * p.particle_spacing**2
    t_i = float(scene.temperature[top])
    assert abs(removal.heat - hc * (t_i - p.saturation_temperature)) <= hc * 1e-4  # float32 T: ulp 3e-5 K
    assert removal.apply() == 0
    s.step()  # the parked slot is in no stage: the step runs


def test_axisymmetric_mapping_of_known_flux_profiles():
    # The 2D slice as the meridian plane: E = sum pi |x_k - x_c| Q_k. A uniform flux q0 over |x - x_c| < R sampled at
    # the cell centres (k + 1/2) h is the midpoint rule of int_0^R 2 pi r q0 dr, exact for the linear integrand:
    # pi R^2 q0 to round-off. A cone q0 (1 - r/R): the midpoint rule's error for the quadratic integrand
    # 2 pi q0 (r - r^2 / R) is exactly -R h^2 f'' / 24 = +pi q0 h^2 / 6 above pi R^2 q0 / 3.
    from warp_mps.boiling_analysis import axisymmetric_heat

    q0, radius, centre = 2.5e4, 3.0e-3, 1.7e-3
    for cells in (30, 60):
        h = radius / cells
        r = (np.arange(cells) + 0.5) * h
        x = np.concatenate([centre - r, centre + r])
        uniform = axisymmetric_heat(x, np.full(x.size, q0 * h), centre)
        assert abs(uniform - math.pi * radius**2 * q0) <= 1e-12 * math.pi * radius**2 * q0
        rr = np.abs(x - centre)
        cone = axisymmetric_heat(x, q0 * (1.0 - rr / radius) * h, centre)
        exact = math.pi * radius**2 * q0 / 3.0 + math.pi * q0 * h**2 / 6.0
        assert abs(cone - exact) <= 1e-12 * exact


def test_cycle_mean_flux_of_a_synthetic_record():
    # A record with a constant r-z wall heat rate Qdot for t < t_d (touching), off the wall after: E_cycle = E_w +
    # Qdot t_d, E_w = 2 k dT sqrt(t_w / (pi alpha)) pi R_s^2 (the integral of the half space's k dT / sqrt(pi alpha t),
    # checked by quadrature), q_s = E_cycle / (pi R_s^2 (t_w + t_d)), q = N_a E_cycle / (t_w + t_d).
    from scipy.integrate import quad

    from warp_mps.boiling_analysis import boiling_cycle, waiting_heat

    p = _params()
    alpha = p.thermal_conductivity / (p.density * p.specific_heat)
    t_w, d_t, r_s, qdot, t_d = 0.7, 14.0, 3.0e-3, 0.4, 0.025
    e_quad = quad(lambda t: p.thermal_conductivity * d_t / math.sqrt(math.pi * alpha * t), 0.0, t_w)[0]
    assert abs(waiting_heat(p, d_t, t_w) - e_quad) <= 1e-8 * e_quad
    times = np.linspace(1e-4, 0.05, 500)
    touching = times < t_d
    k = int(np.flatnonzero(~touching)[0])
    record = dict(
        times=times,
        touching=touching,
        conduction_rz=qdot * times,
        latent_rz=0.1 * qdot * times,
        convection_rz=0.5 * qdot * times,
    )
    c = boiling_cycle(record, p, waiting_time=t_w, superheat_bulk=d_t, site_radius=r_s)
    assert c.departed and c.growth_time == times[k]
    e = e_quad * math.pi * r_s**2 + qdot * times[k]
    assert abs(c.energy - e) <= 1e-8 * e
    assert abs(c.site_flux - e / (math.pi * r_s**2 * (t_w + times[k]))) <= 1e-8 * c.site_flux
    assert abs(c.total_flux(1.0e6) - 1.0e6 * e / (t_w + times[k])) <= 1e-8 * c.total_flux(1.0e6)
    assert abs(c.latent - 0.1 * qdot * times[k]) <= 1e-12
    still = boiling_cycle(
        {**record, "touching": np.ones(500, bool)}, p, waiting_time=t_w, superheat_bulk=d_t, site_radius=r_s
    )
    assert not still.departed and still.growth_time == times[-1]
    # a departure found elsewhere (the frames' tracks: a bubble that left a larger remnant on the wall) ends the
    # growth there, though the largest void never leaves
    j = 123
    seen = boiling_cycle(
        {**record, "touching": np.ones(500, bool)},
        p,
        waiting_time=t_w,
        superheat_bulk=d_t,
        site_radius=r_s,
        departure_index=j,
    )
    assert seen.departed and seen.growth_time == times[j]
    assert abs(seen.energy - (e_quad * math.pi * r_s**2 + qdot * times[j])) <= 1e-8 * seen.energy


def test_boiling_correlations():
    # Lemmert & Chawla 1977: N_a = (210 dT)^1.805, at 10 K 2100^1.805 = 1.0e6 /m^2 (e^(1.805 ln 2100)). Rohsenow 1952
    # with water at 100 C (mu 2.82e-4 Pa s, Pr = mu C_p / k = 1.751), C_sf 0.013, n = 1: at 10 K
    # 2.82e-4 * 2.257e6 * sqrt(9.81 * 957.4 / 0.0589) * (4216 * 10 / (0.013 * 2.257e6 * 1.751))^3 = 1.405e5 W/m^2
    # (by hand, 4 digits), and cubic in dT.
    from warp_mps.boiling import boiling_params
    from warp_mps.boiling_analysis import lemmert_chawla_site_density, rohsenow_heat_flux

    assert abs(lemmert_chawla_site_density(10.0) / math.exp(1.805 * math.log(2100.0)) - 1.0) < 1e-12
    water = boiling_params(surface_tension=SIGMA)
    q10 = float(rohsenow_heat_flux(water, 10.0))
    assert abs(q10 / 1.405e5 - 1.0) < 2e-3, q10
    assert abs(float(rohsenow_heat_flux(water, 20.0)) / q10 - 8.0) < 1e-12


def test_sliver_cut_off_a_bubble_keeps_its_vapour_in_the_bubble():
    # An old bubble of 10 cells whose void is now 6 cells of a bubble (label 1), 2 cells of a hole below the smallest
    # bubble (label 2, liquid) and 2 cells open to the atmosphere (label 3): by overlap (B's rule) 0.6 / 0.2 / 0.2 of
    # m_v, the sliver's and the atmosphere's shares vented. bubble_keep_fragment_vapour: the sliver's share goes to
    # the bubble, 0.75 / 0.25 of m_v (6 : 2 of the cells that are not the sliver); the mass is conserved either way.
    from warp_mps.bubbles import Bubble, VapourBubbles

    labels = np.zeros((12, 3), np.int64)
    labels[1:7, 1], labels[7:9, 1], labels[9:11, 1] = 1, 2, 3
    old = np.argwhere(labels > 0)
    for keep, bubble_share in ((False, 0.6), (True, 0.75)):
        vb = VapourBubbles.__new__(VapourBubbles)
        vb.params = _params(bubble_keep_fragment_vapour=keep)
        vb._first, vb.vented_mass, vb._next_ident = False, 0.0, 1
        vb.bubbles = {0: Bubble(0, 1.0e-7, cells=old)}
        new = vb._carry(labels, np.zeros(2, np.int64), [1], {3})
        assert set(new) == {1} and new[1].ident == 0
        assert abs(new[1].vapour_mass - bubble_share * 1.0e-7) < 1e-20
        assert abs(new[1].vapour_mass + vb.vented_mass - 1.0e-7) < 1e-20


def test_planar_departure_radius_balances_buoyancy_and_the_contact_lines():
    # pi R^2 (rho_l - rho_v) g = 2 sigma sin(theta) at R_d (per unit depth), rho_v = p_0 / (R_v T_sat) = 0.5883 kg/m^3;
    # at 45 deg: sqrt(2 * 0.0589 * 0.70711 / (pi * 957.41 * 9.81)) = 1.68 mm.
    from warp_mps.boiling import planar_departure_radius

    p = _params()
    r = planar_departure_radius(p, 45.0)
    rho_v = p.ambient_pressure / (p.vapour_gas_constant * p.saturation_temperature)
    buoyancy = math.pi * r**2 * (p.density - rho_v) * p.gravity
    assert abs(buoyancy - 2.0 * SIGMA * math.sin(math.radians(45.0))) < 1e-12
    assert abs(r - 1.68e-3) < 0.005e-3


def test_planar_equivalent_contact_angle_gives_fritz_radius_in_the_plane():
    # theta_2D with planar_departure_radius(theta_2D) = Fritz's D_d / 2 at theta: at 45 deg
    # sin theta_2D = pi 957.41 9.81 (1.172e-3)^2 / (2 0.0589) = 0.344, theta_2D = 20.1 deg; none at 90 deg (Fritz's
    # 2.34 mm is beyond the 2D balance's largest radius, 2.0 mm at 90 deg).
    from warp_mps.boiling import fritz_departure_diameter, planar_departure_radius, planar_equivalent_contact_angle
    from warp_mps.params import ParameterError

    p = _params()
    a = planar_equivalent_contact_angle(p, 45.0)
    assert abs(planar_departure_radius(p, a) - 0.5 * fritz_departure_diameter(p, 45.0)) < 1e-12
    assert abs(a - 20.1) < 0.05
    with pytest.raises(ParameterError, match="no planar equivalent"):
        planar_equivalent_contact_angle(p, 90.0)


def test_scene_clamps_interior_tension_and_keeps_the_surface_laplace_values():
    # The scene's default (session 8, docs/boiling.md "The interior clamp as the scene's default"): negative pressures
    # are set to 0 on the rows that are not free-surface rows (clamp_interior_negative_pressure), and kept on the
    # free-surface rows, whose Dirichlet values carry the Laplace jump (the bubble's concave surface: -sigma kappa,
    # sigma / R_0 = 196 Pa at the placed bubble). Over the first 30 steps (~1 ms) the interior stays >= 0 exactly,
    # and the surface rows go below -sigma / R_0 / 2. Without the clamp the same steps put tension inside the liquid
    # (-150 Pa here), the tension that shot particles apart in the longer runs (tools/boiling_probe.py).
    for interior in (True, False):
        p = _params(clamp_interior_negative_pressure=interior)
        s = MPSSolver(build_scene("nucleate_boiling", p), p, device="cpu")
        inside, surface = [], []
        for _ in range(30):
            s.step()
            snap = s.snapshot()
            solved = snap["kinds"] <= 1  # fluid and wall rows (dummies and vapour slots are not solved)
            rows = snap["free_surface"] != 0
            inside.append(snap["pressure"][solved & ~rows].min())
            surface.append(snap["pressure"][solved & rows].min())
        if interior:
            assert min(inside) == 0.0, min(inside)
        else:
            assert min(inside) < -0.25 * SIGMA / 3.0e-4, min(inside)
        assert min(surface) < -0.5 * SIGMA / 3.0e-4, min(surface)


def test_run_params_reads_runs_made_before_the_mirror_wall_as_fixed():
    # tools/boiling_run.py's pickles keep their arguments; those of session 10 on name thermal_wall, older ones ran
    # with the wall particles at their own T_w. Arguments still to run (no history) get the scene's mirror wall.
    from warp_mps.boiling_analysis import run_params

    assert run_params({"args": {"spacing": 1.0e-4}}).thermal_wall == "mirror"
    assert run_params({"args": {"spacing": 1.0e-4}, "history": {}}).thermal_wall == "fixed"
    assert run_params({"args": {"spacing": 1.0e-4, "thermal_wall": "mirror"}, "history": {}}).thermal_wall == "mirror"


def test_apparent_contact_angle_inverts_the_circular_cap():
    # A 2D circular cap of radius R whose tangent makes the angle phi with the wall inside the vapour has the half
    # base b = R sin phi and the area R^2 (phi - sin phi cos phi) (the circle less the segment below the wall); the
    # angle in the liquid is 180 - phi. Exact up to the root finder's tolerance (1e-12 rad).
    from warp_mps.boiling_analysis import apparent_contact_angle

    for liquid_angle in (20.0, 45.0, 90.0, 120.0, 160.0):
        phi = math.radians(180.0 - liquid_angle)
        radius = 1.3e-3
        area = radius**2 * (phi - math.sin(phi) * math.cos(phi))
        assert apparent_contact_angle(area, 2.0 * radius * math.sin(phi)) == pytest.approx(liquid_angle, abs=1e-6)
    assert apparent_contact_angle(0.5 * math.pi * 1e-6, 2e-3) == pytest.approx(90.0, abs=1e-9)  # half disc
    assert math.isnan(apparent_contact_angle(1e-6, 0.0))  # off the wall


def test_apparent_contact_angle_of_the_placed_cap():
    # The scene places a circular bubble of radius R_0 whose centre lies R_0 cos(theta) above the wall: a cap meeting
    # the wall at theta in the liquid. Read back from its void (largest_bubble_foot: the void's area and the x extent
    # of its cells below the first liquid row) at R_0 = 15 l0. Tolerance 3 deg: the foot is the void raster's extent
    # at y < l0 / 2, so its half width is known to about half a spacing: at R_0 / l0 = 15 that moves the angle by
    # 1-3 deg over 30-90 deg (read: 31.9 / 46.8 / 60.3 / 89.4 deg).
    from warp_mps.boiling_analysis import apparent_contact_angle, largest_bubble_foot

    p = _params()
    for angle in (30.0, 45.0, 60.0, 90.0):
        scene = build_scene("nucleate_boiling", p, bubble_radius=1.5e-3, contact_angle=angle)
        area, foot = largest_bubble_foot(scene.positions, scene.kinds, p)
        assert apparent_contact_angle(area, foot) == pytest.approx(angle, abs=3.0), angle
