"""warp_mps.breaking on synthetic particle sets whose answers are known exactly (no simulation).

Water of depth D on a flat bed, particles on a lattice of spacing L0; a crest, a jet or a rotating front is
built in by hand, so onset, overturning length and rotation have closed-form values.
"""

import math

import numpy as np
import pytest

from warp_mps.breaking import classify_breaking, front_angular_velocity, overturning_length, surface_crests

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


def frames_with_crest(crest_speed_ratio: float, omega: float, period: float = 1.0, dt: float = 0.05):
    """Frames of a tank with a beach from x = 0.5 m (slope 0.1) and a crest 2 l0 high at x = 0.7 m whose
    particles move at crest_speed_ratio times the local celerity, the crest block rotating rigidly at omega."""
    x = water()
    toe, slope = 0.5, 0.1
    x = x[x[:, 1] > np.maximum(x[:, 0] - toe, 0.0) * slope]  # water above the beach
    crest_x = 0.7
    d_local = D - (crest_x - toe) * slope
    # two rows on the surface row (top centres at D - l0/2): joined to the body, both above the still level
    bump = np.array([[crest_x + dx * L0, D + (k + 0.5) * L0, 0.0] for dx in (-1, 0, 1) for k in (0, 1)])
    x = np.vstack([x, bump])
    kinds = np.zeros(len(x), np.int8)
    eta = x[:, 1].max() + 0.5 * L0 - D
    c = math.sqrt(G * (d_local + eta))
    frames = []
    for k in range(round(2 * period / dt) + 1):
        v = np.zeros_like(x)
        front = (x[:, 1] > D) & (np.abs(x[:, 0] - crest_x) < 0.05)
        centre = x[front].mean(axis=0)
        r = x - centre
        v[front, 0] = -omega * r[front, 1]
        v[front, 1] = omega * r[front, 0]
        v[front, 0] += crest_speed_ratio * c
        frames.append((1.0 + k * dt, x.copy(), v, kinds))
    return frames, toe, slope


def classify(frames, toe, slope, period=1.0):
    return classify_breaking(
        frames, spacing=L0, depth=D, toe=toe, slope=slope, period=period, wavelength=1.0, t_min=1.0
    )


def test_no_onset_below_the_kinematic_threshold():
    frames, toe, slope = frames_with_crest(0.80, 0.0)
    assert classify(frames, toe, slope).kind == "none"


def test_onset_and_types_from_a_synthetic_crest():
    # crest speed 0.9 c >= 0.85 c: onset at the first frame, at the crest; no jet: spilling by the jet test.
    # The front turns at Omega = -2 rad/s for a period of 1 s: theta = 2 rad >= pi/2, plunging by rotation;
    # at -1 rad/s, theta = 1 rad < pi/2: spilling. (Frames every 0.05 s: the integral is exact for constant Omega.)
    frames, toe, slope = frames_with_crest(0.90, -2.0)
    result = classify(frames, toe, slope)
    assert result.broke and result.time == pytest.approx(1.0)
    assert abs(result.x - 0.7) <= L0 * (1 + 1e-9)  # a particle of the crest's top row (3 columns wide)
    assert result.kind == "spilling"
    assert result.rotation == pytest.approx(2.0, rel=1e-6)
    assert result.kind_rotation == "plunging"
    frames, toe, slope = frames_with_crest(0.90, -1.0)
    result = classify(frames, toe, slope)
    assert result.rotation == pytest.approx(1.0, rel=1e-6) and result.kind_rotation == "spilling"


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
    assert classify(frames, toe, slope).kind == "none"
