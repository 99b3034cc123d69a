"""warp_mps.breaking on synthetic particle sets whose answers are known exactly (no simulation).

Water of depth D on a flat bed, particles on a lattice of spacing L0; a crest, a jet or a rotating front is
built in by hand, so onset, overturning length and rotation have closed-form values.
"""

import math

import numpy as np
import pytest

from warp_mps.breaking import (
    LEGACY,
    arrival_time,
    classify_breaking,
    front_angular_velocity,
    overturning_length,
    surface_crests,
)
from warp_mps.sweep import case_name, case_row, load_frames, save_frames

L0 = 0.01
D = 0.1  # still-water depth [m]
G = 9.81


def water(width: float = 1.0, depth: float = D) -> np.ndarray:
    """(N, 3) lattice of a layer of water, particle centres at (i + 1/2) L0."""
    nx, ny = round(width / L0), round(depth / L0)
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    x = np.zeros((nx * ny, 3))
    x[:, 0] = (ix.ravel() + 0.5) * L0
    x[:, 1] = (iy.ravel() + 0.5) * L0
    return x


def with_jet(x: np.ndarray, x0: float, length_cols: int, gap_cols: int) -> np.ndarray:
    """Add, above the surface from x0 on, `length_cols` columns of a one-particle jet over an empty gap of
    `gap_cols` spacings (air under an overturning crest), joined to the body by a column at x0 - L0."""
    top = x[:, 1].max()
    wall = [[x0 - 0.5 * L0, top + k * L0, 0.0] for k in range(1, gap_cols + 2)]  # the crest's face
    jet = [[x0 + (c + 0.5) * L0, top + (gap_cols + 1) * L0, 0.0] for c in range(length_cols)]
    return np.vstack([x, wall, jet])


@pytest.mark.parametrize("gap_cols, expected_cols", [(4, 5), (1, 0)])
def test_overturning_length_counts_columns_over_an_air_gap(gap_cols, expected_cols):
    # With a gap of 4 spacings under a 5-column jet, exactly the 5 jet columns hold fluid over >= 3 l0 of air
    # (the face column beside them is solid); a gap of 1 spacing is below the 3 l0 threshold: nothing counts.
    x = with_jet(water(), 0.5, 5, gap_cols)
    body = np.arange(len(x))
    length = overturning_length(x, body, L0, gap=3.0, y_min=D)
    assert length == pytest.approx(expected_cols * L0)


def test_front_angular_velocity_of_a_rigid_rotation_is_exact():
    # u = Omega x (r - c) for the particles above the still level: L_z / I_z = Omega exactly (2D: L_z =
    # Omega sum |r - r_c|^2 about the centre of mass, whatever c, since the mean velocity is subtracted).
    x = water(0.4, 0.14)  # 4 cm above the still level D
    omega = -3.0  # clockwise: a wave running to +x overturning
    centre = np.array([0.2, 0.12, 0.0])
    r = x - centre
    v = np.zeros_like(x)
    v[:, 0], v[:, 1] = -omega * r[:, 1], omega * r[:, 0]
    body = np.arange(len(x))
    measured = front_angular_velocity(x, v, body, crest_x=0.2, half_width=0.1, still_level=D)
    assert measured == pytest.approx(omega, rel=1e-12)


TOE, SLOPE = 0.5, 0.1  # the synthetic beach: toe at x = 0.5 m, its still water 2 l0 deep at x = 1.3 m
PERIOD = 0.5  # [s]


def beach_water() -> np.ndarray:
    x = water(1.5)  # to the still shoreline
    return x[x[:, 1] > np.maximum(x[:, 0] - TOE, 0.0) * SLOPE]  # water above the beach


def celerity(x_crest: float, eta: float) -> float:
    return math.sqrt(G * (D - max(x_crest - TOE, 0.0) * SLOPE + eta))


def frames_with_crest(
    crest_speed_ratio: float,
    omega: float,
    *,
    t0: float = 0.75,
    t1: float = 1.5,
    dt: float = 0.025,
    x0: float = 0.45,
    extra=None,
):
    """Frames of the beach tank with a crest 2 l0 high and 3 columns wide that runs shoreward at its celerity
    c = sqrt(g (d + eta)) from x0 at t0 (a wave, not a particle), its particles moving at crest_speed_ratio c,
    the crest block rotating rigidly at omega. extra(t, crest_x, positions) may add or remove particles."""
    base = beach_water()
    frames = []
    crest_x = x0
    for k in range(round((t1 - t0) / dt) + 1):
        t = t0 + k * dt
        bump = np.array([[crest_x + dx * L0, D + (j + 0.5) * L0, 0.0] for dx in (-1, 0, 1) for j in (0, 1)])
        x = np.vstack([base, bump])  # two rows on the surface row (top centres at D - l0/2), joined to the body
        if extra is not None:
            x = extra(t, crest_x, x)
        c = celerity(crest_x, 2 * L0)
        v = np.zeros_like(x)
        front = (x[:, 1] > D) & (np.abs(x[:, 0] - crest_x) < 1.5 * L0)
        centre = x[front].mean(axis=0)
        r = x - centre
        v[front, 0] = -omega * r[front, 1] + crest_speed_ratio * c
        v[front, 1] = omega * r[front, 0]
        frames.append((t, x, v, np.zeros(len(x), np.int8)))
        crest_x += c * dt
    return frames


def classify(frames, t_min=1.0, **detector):
    return classify_breaking(
        frames,
        spacing=L0,
        depth=D,
        toe=TOE,
        slope=SLOPE,
        period=PERIOD,
        wavelength=1.0,
        t_min=t_min,
        **detector,
    )


def test_no_onset_below_the_kinematic_threshold():
    assert classify(frames_with_crest(0.80, 0.0)).kind == "none"


def test_onset_and_types_from_a_synthetic_crest():
    # crest speed 0.9 c >= 0.85 c: onset at t_min, where it has run for 2 min_age periods, at the crest; no jet:
    # spilling by the jet test. The front turns at Omega = -4 rad/s for a period of 0.5 s: theta = 2 rad >= pi/2,
    # plunging by rotation; at -2 rad/s, theta = 1 rad < pi/2: spilling. (The integral is exact for a constant
    # Omega.) The crest now runs at its celerity (it stood still before): a crest must move as a wave does.
    frames = frames_with_crest(0.90, -4.0)
    crest_x = {t: x[-6:, 0].mean() for t, x, _, _ in frames}  # the bump's centre
    result = classify(frames)
    assert result.broke and result.time == pytest.approx(1.0)
    assert abs(result.x - crest_x[result.time]) <= 1.5 * L0  # a column of the crest (3 columns wide)
    # the second fastest of the crest's top layer: its top row, 0.9 c + |Omega| l0 / 2 (rigid rotation)
    c = celerity(crest_x[result.time], 2 * L0)
    assert result.crest_speed == pytest.approx(0.9 + 4.0 * 0.5 * L0 / c, rel=0.01)
    assert result.kind == "spilling"
    assert result.rotation == pytest.approx(2.0, rel=1e-6)
    assert result.kind_rotation == "plunging"
    result = classify(frames_with_crest(0.90, -2.0))
    assert result.rotation == pytest.approx(1.0, rel=1e-6) and result.kind_rotation == "spilling"


def splash(t, crest_x, x, *, at=0.8, height=1, speed=None):
    """A column of `height` particles thrown above the still surface at x = at (kept in the main body: its
    lowest particle is 1.4 l0 from the surface particles beside it)."""
    xc = (math.floor(at / L0) + 0.5) * L0
    return np.vstack([x, [[xc, D + (j + 0.5) * L0, 0.0] for j in range(height)]])


@pytest.mark.parametrize("height", [1, 2])
def test_a_splashed_particle_or_narrow_spike_above_still_water_is_no_onset(height):
    # Still water (no crest) with one column of 1 or 2 particles thrown above the surface at x = 0.8 m, moving
    # shoreward at 2 m/s (2.2 c) for the whole record, after the wave could have arrived (arrival_time(0.8) =
    # 0.83 s < t_min), and a dip of one particle 10 cm seaward (the noisy surface: the spike stands 2-3 l0 above
    # it, over the 1.5 l0 prominence): a 1-column feature, so the running median over 3 columns removes it from
    # the profile, and it does not move as a wave. The first detector took it for a breaking crest (the test can
    # fail).
    base = beach_water()
    dip = (np.abs(base[:, 0] - 0.705) < 0.25 * L0) & (base[:, 1] > D - L0)
    base = base[~dip]
    x = splash(0.0, 0.0, base, height=height)
    v = np.zeros_like(x)
    v[len(base) :, 0] = 2.0
    frames = [(0.75 + 0.025 * k, x, v, np.zeros(len(x), np.int8)) for k in range(30)]
    assert arrival_time(0.8, depth=D, toe=TOE, slope=SLOPE) < 1.0
    assert classify(frames, **LEGACY).broke
    assert classify(frames).kind == "none"


def test_a_crest_before_the_wave_can_arrive_is_no_onset():
    # The synthetic breaking crest (0.9 c), but at times before the earliest arrival of a wave from the wavemaker at
    # x = 0 (ramp from t = 0, c_max = sqrt(g d) here, no wave height given): the frames run 0.05-0.5 s, the crest at
    # 0.45-0.97 m, where arrival_time is 0.45-1.04 s. No onset; the same frames 1 s later break.
    frames = frames_with_crest(0.90, 0.0, t0=0.05, t1=0.5)
    for t, x, _, _ in frames:
        assert t < float(arrival_time(x[-6:, 0].mean(), depth=D, toe=TOE, slope=SLOPE))
    assert classify(frames, t_min=0.3).kind == "none"
    later = [(t + 1.0, x, v, k) for t, x, v, k in frames]
    assert classify(later, t_min=1.3).broke


def test_arrival_time_is_the_travel_time_at_the_bounding_celerity():
    # int_0^x dx / sqrt(g (d(x) + H)) by the trapezoidal rule on 20001 points against the closed form.
    for x_end, height in ((0.3, 0.0), (1.1, 0.0), (1.1, 0.03)):
        xs = np.linspace(0.0, x_end, 20001)
        d = D - np.maximum(xs - TOE, 0.0) * SLOPE
        expected = np.trapezoid(1.0 / np.sqrt(G * (d + height)), xs)
        got = arrival_time(x_end, depth=D, toe=TOE, slope=SLOPE, wave_height=height, gravity=G)
        assert got == pytest.approx(expected, rel=1e-6)


def void_column(x, at):
    """At column `at` [m]: a surface particle lifted to D + l0/2 over a void of 3 particles (a 4 l0 gap), the
    surface layer's particle-scale voids of the 0.25 ms runs (docs/wave_breaking.md)."""
    xc = (math.floor(at / L0) + 0.5) * L0
    column = np.abs(x[:, 0] - xc) < 0.25 * L0
    hole = column & (x[:, 1] < D) & (x[:, 1] > D - 3.0 * L0)
    return np.vstack([x[~hole], [[xc, D + 0.5 * L0, 0.0]]])


def test_scattered_single_column_gaps_do_not_make_a_plunging_breaker():
    # The breaking crest (0.9 c) with, in every frame, three single-column voids under particles above the still
    # level at 3 l0 behind and 3 and 6 l0 ahead of it: 3 gap columns in all (the first detector's overhang, 3 l0 >=
    # the 3 l0 threshold: plunging), but no two within one empty column of each other, so no run longer than 1 l0.
    def voids(t, crest_x, x):
        for offset in (-3, 3, 6):
            x = void_column(x, crest_x + offset * L0)
        return x

    frames = frames_with_crest(0.90, 0.0, extra=voids)
    legacy = classify(frames, **LEGACY)
    assert legacy.broke and legacy.overhang == pytest.approx(3 * L0) and legacy.kind == "plunging"
    result = classify(frames)
    assert result.broke and result.overhang == pytest.approx(L0) and result.kind == "spilling"


def test_an_overturning_jet_near_the_crest_makes_a_plunging_breaker():
    # From 0.1 s after onset a jet of 5 columns over a 4 l0 air gap leaves the crest's face 2 l0 ahead of it (the
    # jet window runs to 4 H_b = 8 l0 ahead): overhang 5 l0 >= 3 l0, plunging. The same jet 0.5 m shoreward of the
    # crest (an event elsewhere on the beach) is outside the window: spilling.
    def jet(ahead):
        def add(t, crest_x, x):
            if t < 1.1 - 1e-9:
                return x
            return with_jet(x, (math.floor((crest_x + ahead) / L0)) * L0, 5, 4)

        return add

    result = classify(frames_with_crest(0.90, 0.0, extra=jet(2 * L0)))
    assert result.broke and result.overhang == pytest.approx(5 * L0) and result.kind == "plunging"
    assert classify(frames_with_crest(0.90, 0.0, extra=jet(0.5))).kind == "spilling"


def test_a_jet_with_a_column_hole_is_one_run():
    # A 6-column jet one particle thick whose 3rd column holds no particle (a disordered jet leaves some l0 columns
    # empty): with holes of up to 1 column allowed it is one run of 5 gap columns; with none, runs of 2 and 3.
    x = with_jet(water(), 0.5, 6, 4)
    x = x[~((np.abs(x[:, 0] - 0.525) < 0.25 * L0) & (x[:, 1] > D + 2 * L0))]
    body = np.arange(len(x))
    assert overturning_length(x, body, L0, gap=3.0, y_min=D, max_hole=1) == pytest.approx(5 * L0)
    assert overturning_length(x, body, L0, gap=3.0, y_min=D, max_hole=0) == pytest.approx(3 * L0)
    assert overturning_length(x, body, L0, gap=3.0, y_min=D, window=(0.52, 0.6), max_hole=1) == pytest.approx(3 * L0)


def test_kept_frames_give_the_sweeps_row(tmp_path):
    # save_frames / load_frames round trip (float32, as the sweep keeps them): case_row on the loaded frames equals
    # case_row on the originals, so tools/reclassify_sweep.py reproduces the sweep's classification.
    frames = [(t, x.astype(np.float32), v.astype(np.float32), k) for t, x, v, k in frames_with_crest(0.9, -4.0)]
    meta = {
        "slope": SLOPE,
        "period": PERIOD,
        "wave_height": 0.02,
        "resolution": 10,
        "spacing": L0,
        "depth": D,
        "toe": TOE,
        "wavelength": 1.0,
        "ramp_time": 1.0,
        "gravity": G,
        "particles": len(frames[0][1]),
        "wall_seconds": 0.0,
    }
    save_frames(tmp_path / case_name(SLOPE, PERIOD), frames, meta)
    loaded, meta2 = load_frames(tmp_path / "slope0.1_T0.5.npz")
    assert meta2 == meta
    row = case_row(loaded, meta2)
    assert row == case_row(frames, meta) and row["detected"] == "spilling" and row["onset_time"] == pytest.approx(1.0)


def test_surface_crests_of_a_quantised_cosine_wave():
    # Columns of round((D + A cos(2 pi x / lam)) / L0) particles, A = 3 l0, lam = 0.25 m: crests at 0.25, 0.5,
    # 0.75 m. The top is flat over the columns with 3 cos >= 2.5 (|x - x_c| <= acos(5/6) lam / (2 pi) = 2.3 l0)
    # and the first of a flat top is taken: each crest within 2.5 l0 seaward of the exact one, eta = 3 l0,
    # trough -3 l0. The column at x = 0 has no seaward surface to rise above: not a crest.
    amplitude, lam = 3 * L0, 0.25
    cols = []
    for c in range(100):
        xc = (c + 0.5) * L0
        n = round((D + amplitude * math.cos(2 * math.pi * xc / lam)) / L0)
        cols += [[xc, (k + 0.5) * L0, 0.0] for k in range(n)]
    x = np.array(cols)
    body = np.arange(len(x))
    crests = surface_crests(
        x, np.zeros_like(x), body, L0, D, toe=2.0, slope=0.1, wavelength=lam, min_prominence=1.5 * L0
    )
    assert [round(c.x / lam) for c in crests] == [1, 2, 3]
    for c in crests:
        exact = round(c.x / lam) * lam
        assert -2.5 * L0 <= c.x - exact <= 0.0
        assert c.eta == pytest.approx(amplitude) and c.trough == pytest.approx(-amplitude)
        assert c.depth == pytest.approx(D) and c.celerity == pytest.approx(math.sqrt(G * (D + amplitude)))


def test_swash_on_the_dry_beach_is_not_a_breaking_crest():
    # A beach of slope 0.3 from x = 0.5 m: the still shoreline is at 0.5 + D / 0.3 = 0.833 m. A tongue of swash two
    # particles thick runs up the dry beach (x = 0.85-0.95 m, above the still level) at 2 m/s, far above the
    # celerity of its thin layer: the highest, fastest fluid in the tank, yet not a wave crest (shoreward of the
    # shoreline). No crest, so no onset.
    toe, slope = 0.5, 0.3
    x = water()
    x = x[x[:, 1] > np.maximum(x[:, 0] - toe, 0.0) * slope]
    swash = [[xc, (xc - toe) * slope + (k + 0.5) * L0, 0.0] for xc in np.arange(0.845, 0.95, L0) for k in range(2)]
    x = np.vstack([x, swash])
    v = np.zeros_like(x)
    v[-len(swash) :, 0] = 2.0
    kinds = np.zeros(len(x), np.int8)
    frames = [(1.0 + 0.05 * k, x, v, kinds) for k in range(10)]
    result = classify_breaking(frames, spacing=L0, depth=D, toe=toe, slope=slope, period=1.0, wavelength=1.0, t_min=1.0)
    assert result.kind == "none"
