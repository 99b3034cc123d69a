"""Issue 9, item 6 (session 7): bubbles tracked through the frames and their departures (warp_mps.bubble_tracks;
docs/boiling.md, "Departures read from the frames (session 7)").

Synthetic frames: a pool of fluid particles on the square lattice of spacing l0 (sites at ((i + 1/2) l0, (j + 1/2) l0)),
on walls (the heated wall's surface at y = 0, rows at -(k + 1/2) l0) with an open top, and circular holes: the fluid
sites inside a circle are removed.

Reference, derived for this lattice and the solver's raster (bubble_cell_ratio 1/2, bubble_cover_radius 3/4): the
cells (side l0/2) have centres at +-l0/4 of a site in each axis, 0.354 l0 from their own site (covered when it is
there) and at least sqrt(0.75^2 + 0.25^2) = 0.79 l0 > 0.75 l0 from every other site and every wall particle. So the
void of a hole is exactly the 4 cells of each of its N removed sites, V_b = N l0^2 (find_voids' growth by cover - l0/2
= 1/2 cell is no growth: its ball holds the centre only), R_eq = sqrt(N / pi) l0, the centroid is the removed sites'
mean, and the void touches the wall (reaches the cell row [0, l0/2)) exactly when a site of the first row (y = l0/2)
is removed. Against the circle itself, the N unit squares of the removed sites lie between the circles of radius
R -+ l0 / sqrt(2), so |R_eq - R| <= l0 / sqrt(2) (the raster's error on a circle at this resolution).
"""

import math

import numpy as np
import pytest

from warp_mps.boiling import scene_params
from warp_mps.boiling_analysis import DEPARTURE_HOLD
from warp_mps.bubble_tracks import frame_voids, track_bubbles

L0 = 1.0e-4
DT = 2.0e-3  # frame interval [s], as tools/boiling_run.py's
NX, NY, LAYERS = 40, 26, 3
XC = 20.5  # a site column [l0]


def _params():
    return scene_params(L0)


def _pool():
    """Fluid sites and walls (bottom and sides, LAYERS thick) in l0 units; kinds 0 fluid, 1 wall, 2 dummy."""
    fluid = np.array([(i + 0.5, j + 0.5) for j in range(NY) for i in range(NX)])
    walls, kinds = [], []
    for k in range(LAYERS):
        kind = 1 if k == 0 else 2
        for i in range(-LAYERS, NX + LAYERS):
            walls.append((i + 0.5, -(k + 0.5)))
            kinds.append(kind)
        for j in range(NY + 4):
            walls += [(-(k + 0.5), j + 0.5), (NX + k + 0.5, j + 0.5)]
            kinds += [kind, kind]
    return fluid, np.array(walls), np.array(kinds, np.int8)


FLUID, WALLS, WALL_KINDS = _pool()


def _frame(t, holes, parked=()):
    """A frame (time, positions [m] float32, kinds int8) with the fluid sites inside each (xc, yc, R) [l0] removed;
    `parked` particles (kind 3, INACTIVE) added at the given points, and the removed count of each hole."""
    keep = np.ones(len(FLUID), bool)
    removed = []
    for xc, yc, r in holes:
        inside = (FLUID[:, 0] - xc) ** 2 + (FLUID[:, 1] - yc) ** 2 < r**2
        removed.append(int((inside & keep).sum()))
        keep &= ~inside
    x = np.concatenate([FLUID[keep], WALLS, np.array(parked, dtype=np.float64).reshape(-1, 2)])
    kinds = np.concatenate([np.zeros(keep.sum(), np.int8), WALL_KINDS, np.full(len(parked), 3, np.int8)])
    return (t, (x * L0).astype(np.float32), kinds), removed


def _removed_sites(xc, yc, r):
    return ((FLUID[:, 0] - xc) ** 2 + (FLUID[:, 1] - yc) ** 2 < r**2).sum()


def test_frame_voids_measure_a_lattice_hole_exactly():
    p = _params()
    # a hole on the wall (cut by it), one off it, a one-site sliver (l0^2 < bubble_minimum_area = 2 l0^2), a parked
    # particle inside the off-wall hole (left out, as in the solver: counted, it would cover 9 of the hole's cells)
    (t, x, kinds), (n_wall, n_off, n_sliver) = _frame(0.0, [(10.5, 1.0, 3.2), (30.5, 12.5, 4.3), (20.5, 20.5, 0.4)])
    x = np.concatenate([x, np.float32([[30.5 * L0, 12.5 * L0]])])
    kinds = np.concatenate([kinds, np.int8([3])])
    fv = frame_voids(x, kinds, p)
    assert n_sliver == 1
    assert len(fv.voids) == 2, [v.radius for v in fv.voids]
    wall, off = sorted(fv.voids, key=lambda v: v.centroid[1])
    for v, n in ((wall, n_wall), (off, n_off)):
        np.testing.assert_allclose(v.volume, n * L0**2, rtol=1e-12)  # V_b = N l0^2 (module docstring)
        np.testing.assert_allclose(v.radius, math.sqrt(n / math.pi) * L0, rtol=1e-12)
    assert abs(off.radius - 4.3 * L0) <= L0 / math.sqrt(2), off.radius / L0  # the raster's bound on a circle
    np.testing.assert_allclose(off.centroid, [30.5 * L0, 12.5 * L0], rtol=1e-12)  # the removed sites' mean
    assert wall.touching and wall.lowest == 0.0
    # the lower edge of the lowest void cell: l0/2 under the lowest removed site, 8.5 l0
    assert not off.touching and off.lowest == pytest.approx(8.0 * L0, rel=1e-12)
    np.testing.assert_allclose(fv.slivers, [L0**2], rtol=1e-12)  # the sliver: 4 cells of (l0/2)^2, dropped


def test_a_hole_lifting_off_the_wall_departs_once_at_the_first_frame_off_it():
    # centre y = 3, 4, ..., 10 l0, R = 4.3 l0: the first-row site (y = l0/2) is removed while |y_c - 1/2| < 4.3,
    # frames 0 and 1; off the wall from frame 2 on (12 ms >= DEPARTURE_HOLD). From frame 2 the hole is a whole circle
    # translated by one lattice vector per frame: R_eq constant, the centroid rising exactly l0 / DT = 0.05 m/s.
    p = _params()
    frames = [_frame(k * DT, [(XC, 3.0 + k, 4.3)])[0] for k in range(8)]
    tr = track_bubbles(frames, p)
    assert len(tr.tracks) == 1
    assert [v.touching for f in tr.frames for v in f.voids] == [True, True] + [False] * 6
    (d,) = tr.departures
    assert d.time == pytest.approx(2 * DT)
    n = _removed_sites(XC, 5.0, 4.3)
    np.testing.assert_allclose(d.radius, math.sqrt(n / math.pi) * L0, rtol=1e-12)
    assert abs(d.radius - 4.3 * L0) <= L0 / math.sqrt(2)
    np.testing.assert_allclose(d.rise_speed, L0 / DT, rtol=1e-9)
    np.testing.assert_allclose(d.rise, 5 * L0, rtol=1e-9)
    assert d.remnant is None and d.end == "run end"


@pytest.mark.parametrize(
    ("low", "upper", "upper_child"),
    [
        (
            (XC, 2.0, 3.2),
            (XC, 7.0, 9.0, 3.2),
            True,
        ),  # the remnant overlaps the old void most: the upper part is a child
        ((XC, 2.0, 2.2), (XC, 6.0, 9.0, 4.2), False),  # the upper part overlaps most and keeps the track
    ],
)
def test_a_hole_that_necks_off_departs_and_leaves_a_remnant_on_the_wall(low, upper, upper_child):
    # frames 0-2: one void on the wall, two overlapping circles (low, and the upper one at its first height); from
    # frame 3 the upper circle is at its second height and rises l0 per frame: the site row between them (y = 5.5 or
    # 4.5 l0) is intact (farther than R from both centres), so two voids, both overlapping the void they came from
    p = _params()
    xu, y0, y1, ru = upper
    frames = [_frame(k * DT, [low, (xu, y0, ru)])[0] for k in range(3)]
    frames += [_frame(k * DT, [low, (xu, y1 + (k - 3), ru)])[0] for k in range(3, 7)]
    tr = track_bubbles(frames, p)
    assert [len(f.voids) for f in tr.frames] == [1, 1, 1, 2, 2, 2, 2]
    (d,) = tr.departures
    assert (tr.tracks[d.ident].parent is not None) == upper_child
    assert d.time == pytest.approx(3 * DT)
    n_up = _removed_sites(xu, y1, ru)
    np.testing.assert_allclose(d.radius, math.sqrt(n_up / math.pi) * L0, rtol=1e-12)
    np.testing.assert_allclose(d.rise_speed, L0 / DT, rtol=1e-9)  # whole circles, one lattice vector per frame
    r = d.remnant
    assert r is not None and r.necked and not r.departs and r.end == "run end"
    n_low = _removed_sites(*low)  # the fluid sites of the lower circle (the walls cut it)
    np.testing.assert_allclose(r.radius, math.sqrt(n_low / math.pi) * L0, rtol=1e-12)
    assert r.until == pytest.approx(6 * DT)


def test_a_hole_on_the_wall_does_not_depart():
    p = _params()
    frames = [_frame(k * DT, [(XC, 1.0, 2.2 + 0.5 * k)])[0] for k in range(6)]  # growing, always cut by the wall
    tr = track_bubbles(frames, p)
    assert len(tr.tracks) == 1 and not tr.departures
    (t,) = tr.tracks.values()
    assert all(t.touching)
    for k, r in enumerate(t.radius):
        np.testing.assert_allclose(r, math.sqrt(_removed_sites(XC, 1.0, 2.2 + 0.5 * k) / math.pi) * L0, rtol=1e-12)


def test_a_hole_that_touches_again_departs_at_its_last_leave_given_the_hold():
    # on, on, off, off, on, off, off, off (centre 3 l0: on; 6 l0: off; R 4.3 l0): the departure is frame 5, the first
    # of the final stretch off the wall; that stretch lasts t_7 - t_5, so a hold beyond it gives none
    p = _params()
    ys = [3.0, 3.0, 6.0, 6.0, 3.0, 6.0, 6.0, 6.0]
    frames = [_frame(k * DT, [(XC, y, 4.3)])[0] for k, y in enumerate(ys)]
    tr = track_bubbles(frames, p, hold=DEPARTURE_HOLD)
    assert len(tr.tracks) == 1
    (d,) = tr.departures
    assert d.time == pytest.approx(5 * DT)
    assert np.isclose(d.rise_speed, 0.0, atol=1e-12)  # the hole stays put from frame 5
    times = [f[0] for f in frames]
    assert len(track_bubbles(frames, p, hold=times[7] - times[5]).departures) == 1
    assert not track_bubbles(frames, p, hold=1.01 * (times[7] - times[5])).departures


def test_a_jump_beyond_the_overlap_is_linked_by_the_nearest_centroid():
    # a hole of R = 2.2 l0 moves 6 l0 in one frame: no cell overlap; the fallback reaches max_speed DT + 2 R_eq
    # (0.5 m/s: 10 l0 + 4.4 l0) and links it; with max_speed = 0 it reaches 2 R_eq ~ 4.4 l0 < 6 l0: two tracks, the
    # first ending "filled"
    p = _params()
    frames = [_frame(k * DT, [(XC, 10.5 + 6.0 * (k >= 2), 2.2)])[0] for k in range(4)]
    assert len(track_bubbles(frames, p).tracks) == 1
    tr = track_bubbles(frames, p, max_speed=0.0)
    assert len(tr.tracks) == 2 and tr.tracks[0].end == "filled"


def test_a_piece_that_merges_back_into_the_void_on_the_wall_has_not_departed():
    # a small upper piece (R 2.2 l0) necks off a large void on the wall (R 4.2 l0, centre 2 l0: sites up to y = 5.5 l0)
    # at frame 2, stays off for frames 2-3 (>= the 2 ms hold), and merges back at frame 4: the merged void continues
    # the large one's track (its overlap is the larger), the piece's track ends "merged" into a void on the wall, so
    # no departure. The control: the same frames without the merge, a departure at frame 2.
    p = _params()
    low = (XC, 2.0, 4.2)
    together, apart = [low, (XC, 6.5, 2.2)], [low, (XC, 9.0, 2.2)]
    merged = [together, together, apart, apart, together, together]
    tr = track_bubbles([_frame(k * DT, h)[0] for k, h in enumerate(merged)], p)
    assert [len(f.voids) for f in tr.frames] == [1, 1, 2, 2, 1, 1]
    assert not tr.departures
    piece = next(t for t in tr.tracks.values() if t.parent is not None)
    assert piece.end == "merged" and piece.merged_touching and not any(piece.touching)
    control = track_bubbles([_frame(k * DT, h)[0] for k, h in enumerate(merged[:4] + [apart, apart])], p)
    (d,) = control.departures
    assert d.time == pytest.approx(2 * DT) and d.remnant is not None and d.remnant.necked
