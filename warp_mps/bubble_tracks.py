"""Every bubble of a nucleate boiling run, tracked through its frames (issue 9, item 6, session 7; docs/boiling.md,
"Departures read from the frames (session 7)").

run_boiling records per step only the largest void, so its departure reading misses a departure whenever the
remnant left on the wall (or a new bubble there) is larger than the bubble that left, and cannot see a second cycle.
This module reads the departures from the frames (time, positions, kinds[, temperature]) instead:

- `frame_voids`: the voids of one frame with the solver's own detection (warp_mps.bubbles.find_voids: the raster,
  the labelling, the open surface and the grid border as atmosphere, bubble_minimum_area), each with its cells,
  volume, R_eq (boiling_analysis.equivalent_radius), centroid, lowest point and run_boiling's touches_wall rule.
  The enclosed holes below bubble_minimum_area (particle disorder, liquid by the solver's definition) are dropped
  and their areas kept (`FrameVoids.slivers`).
- `track_bubbles`: links the voids frame to frame by cell overlap (the cells are global, floor(x / cell), so two
  frames' rasters line up), in order of decreasing overlap, each old void continuing into at most one new void and
  each new void continuing at most one old one: the rule of VapourBubbles._carry (a split: the part with the largest
  overlap keeps the track, the other parts are new tracks, children of it; a merge: the merged void continues the
  track with the largest overlap, the others end, "merged"). A void with no overlap either way is linked to the
  nearest unlinked one within max_speed dt + R_old + R_new (a bubble moving more than its own size in a frame);
  else the old track ends ("opened": its cells are in the atmosphere now, "filled": liquid or a sliver) and the new
  void starts a track.
- Departure events (`Departure`): a track that touched the wall, or a split child of a track touching the wall at
  the split, whose final stretch off the wall lasts at least `hold` (boiling_analysis.departure) until it ends or
  the run does. Merging back into a void on the wall counts as touching again. Reported: the first frame off the
  wall, R_eq there, the rise (least-squares centroid speed over the frames off the wall) and the largest void left
  touching the wall in that frame (the remnant: with it, the start of a second cycle).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .boiling_analysis import DEPARTURE_HOLD, departure, equivalent_radius, touches_wall
from .bubbles import INACTIVE, find_voids
from .params import MPSParams

__all__ = [
    "Void",
    "FrameVoids",
    "frame_voids",
    "Track",
    "Remnant",
    "Departure",
    "BubbleTracks",
    "track_bubbles",
    "MAX_SPEED",
]

MAX_SPEED = 0.5
"""[m/s] The fastest a void is taken to move between frames for the nearest-centroid fallback: above the terminal rise
speed of any air or vapour bubble in water (at most ~0.35 m/s, Clift, Grace & Weber 1978, Fig. 7.3)."""


@dataclass
class Void:
    """One bubble of a frame [m, m^d]."""

    label: int
    """Its label in FrameVoids.labels."""
    cells: np.ndarray
    """(M, d) global cell indices floor(x / cell) of its void."""
    volume: float
    """V_b of warp_mps.bubbles (on a lattice hole: N l0^d, N the missing particles)."""
    radius: float
    """R_eq = sqrt(V_b / pi) in 2D."""
    centroid: np.ndarray
    """(d,) centroid of its void cells."""
    lowest: float
    """Lower edge of its lowest void cell."""
    touching: bool
    """run_boiling's rule: the void reaches below the first liquid row's centres (lowest < l0 / 2)."""


@dataclass
class FrameVoids:
    """The voids of one frame (frame_voids)."""

    time: float
    """[s]"""
    voids: list[Void]
    origin: np.ndarray
    """Global index of the raster's first cell."""
    labels: np.ndarray
    """Component label of every raster cell (0: covered)."""
    atmosphere: set[int]
    """Labels of the components touching the raster's border (the open surface's air)."""
    slivers: np.ndarray
    """Areas [m^d] (void cells x cell^d) of the enclosed holes below bubble_minimum_area, dropped."""

    def label_index(self) -> dict[int, int]:
        return {v.label: i for i, v in enumerate(self.voids)}


def frame_voids(positions, kinds, params: MPSParams, *, time: float = 0.0, minimum_area: float | None = None):
    """The voids of one frame: positions (N, >= d) [m] in the scene's frame, kinds (N,) (others than fluid, wall and
    dummy are parked and left out, as in the solver), params the run's (bubble_cell_ratio, bubble_cover_radius,
    bubble_minimum_area, particle_spacing). minimum_area [l0^d] replaces bubble_minimum_area if given."""
    p = params if minimum_area is None else dataclasses.replace(params, bubble_minimum_area=minimum_area)
    dim = p.dim
    l0 = p.particle_spacing
    cell = p.bubble_cell_ratio * l0
    active = np.asarray(kinds) != INACTIVE  # what the solver rasterises (VapourBubbles.fill)
    x = np.asarray(positions, dtype=np.float64)[active, :dim]
    found = find_voids(x, p)
    voids = []
    for k in found.bubbles:
        cells = found.cells[k]
        lowest = float(cells[:, 1].min()) * cell
        voids.append(
            Void(
                label=int(k),
                cells=cells,
                volume=found.volumes[k],
                radius=float(equivalent_radius(found.volumes[k], dim)),
                centroid=np.asarray(found.centroids[k], dtype=np.float64),
                lowest=lowest,
                touching=touches_wall(lowest, l0),
            )
        )
    sizes = np.bincount(found.labels.ravel())
    kept = set(found.bubbles) | found.atmosphere
    slivers = np.array([sizes[k] * cell**dim for k in range(1, len(sizes)) if k not in kept and sizes[k] > 0])
    return FrameVoids(float(time), voids, found.origin, found.labels, found.atmosphere, slivers)


@dataclass
class Track:
    """One bubble followed through the frames [s, m]."""

    ident: int
    parent: int | None = None
    """The track it split off from (None: it appeared, or was linked only by the nearest-centroid fallback)."""
    parent_touching: bool = False
    """Whether the parent touched the wall in the frame before the split."""
    frames: list = field(default_factory=list)
    """Frame indices."""
    times: list = field(default_factory=list)
    radius: list = field(default_factory=list)
    centroid: list = field(default_factory=list)
    touching: list = field(default_factory=list)
    end: str = "run end"
    """"run end", "merged" (into merged_into), "opened" (into the atmosphere), "filled" (liquid or a sliver)."""
    merged_into: int | None = None
    merged_touching: bool = False
    """Whether the void it merged into touches the wall (then it is back on the wall: no departure)."""

    def append(self, index: int, time: float, void: Void) -> None:
        self.frames.append(index)
        self.times.append(time)
        self.radius.append(void.radius)
        self.centroid.append(void.centroid.copy())
        self.touching.append(void.touching)


@dataclass
class Remnant:
    """The largest other void touching the wall at a departure's first frame off the wall [s, m]."""

    ident: int
    radius: float
    """R_eq at the departure frame."""
    max_radius: float
    """Largest R_eq of its track from the departure frame on."""
    until: float
    """Last time its track is seen."""
    end: str
    """How its track (followed through the merges) ends."""
    necked: bool
    """It and the departing bubble were one void in the frame before (the bubble necked off it)."""
    departs: bool
    """It departs itself later (followed through the merges): a second cycle completed."""


@dataclass
class Departure:
    """A departure event [s, m, m/s]."""

    ident: int
    time: float
    """First frame of the final stretch off the wall."""
    radius: float
    """R_eq there."""
    height: float
    """Centroid y there."""
    rise_speed: float
    """Least-squares slope of the centroid's y over the frames off the wall (nan with one frame)."""
    rise: float
    """Centroid y at its track's last frame minus at the departure."""
    until: float
    """Last time its track is seen."""
    final_radius: float
    """R_eq there."""
    end: str
    remnant: Remnant | None


@dataclass
class BubbleTracks:
    """track_bubbles' result."""

    frames: list[FrameVoids]
    tracks: dict[int, Track]
    departures: list[Departure]

    @property
    def times(self) -> np.ndarray:
        return np.array([f.time for f in self.frames])

    def first_departure(self, min_radius: float = 0.0) -> Departure | None:
        """The first departure of a void of R_eq >= min_radius [m], or None (a void smaller than the bubble the
        scene placed that necks off is a fragment, not the bubble: tools/boiling_tracks.py)."""
        return next((d for d in self.departures if d.radius >= min_radius), None)


def track_bubbles(
    frames, params: MPSParams, *, hold: float = DEPARTURE_HOLD, max_speed: float = MAX_SPEED, minimum_area=None
) -> BubbleTracks:
    """Voids of every frame (frame_voids), linked into tracks, and the departure events (module docstring).

    frames: sequence of (time [s], positions (N, >= d) [m], kinds (N,), ...) as run_boiling's history.frames;
    hold [s]: the shortest final stretch off the wall that counts (boiling_analysis.DEPARTURE_HOLD);
    max_speed [m/s]: the nearest-centroid fallback's reach per second (MAX_SPEED)."""
    found = [frame_voids(f[1], f[2], params, time=f[0], minimum_area=minimum_area) for f in frames]
    tracks: dict[int, Track] = {}
    current: dict[int, int] = {}  # void index in the last frame -> track ident
    for index, fv in enumerate(found):
        if index == 0:
            for j, v in enumerate(fv.voids):
                current[j] = _start(tracks, None, False, index, fv.time, v)
            continue
        prev = found[index - 1]
        overlap = _overlap(prev, fv)  # (old, new) cell counts
        link: dict[int, int] = {}  # new void -> old void it continues
        taken: set[int] = set()
        for i, j in sorted(np.argwhere(overlap > 0).tolist(), key=lambda ij: -overlap[ij[0], ij[1]]):
            if i not in taken and j not in link:
                link[j] = i
                taken.add(i)
        fresh_old = [i for i in range(len(prev.voids)) if i not in taken and not overlap[i].any()]
        fresh_new = [j for j in range(len(fv.voids)) if j not in link and not overlap[:, j].any()]
        reach_dt = max_speed * (fv.time - prev.time)
        for i, j in _nearest_pairs(prev, fv, fresh_old, fresh_new, reach_dt):
            link[j] = i
            taken.add(i)
        nxt: dict[int, int] = {}
        for j, v in enumerate(fv.voids):
            if j in link:
                ident = current[link[j]]
                tracks[ident].append(index, fv.time, v)
            elif overlap[:, j].any():  # a split: child of the old void it overlaps most
                i = int(np.argmax(overlap[:, j]))
                parent = tracks[current[i]]
                ident = _start(tracks, parent.ident, parent.touching[-1], index, fv.time, v)
            else:
                ident = _start(tracks, None, False, index, fv.time, v)
            nxt[j] = ident
        for i in range(len(prev.voids)):
            if i in taken:
                continue
            t = tracks[current[i]]
            if overlap[i].any():
                j = int(np.argmax(overlap[i]))
                t.end, t.merged_into, t.merged_touching = "merged", nxt[j], fv.voids[j].touching
            else:
                t.end = "opened" if _opened(prev.voids[i], fv) else "filled"
        current = nxt
    departures = [d for t in tracks.values() if (d := _departure(t, tracks, hold)) is not None]
    departures.sort(key=lambda d: d.time)
    for d in departures:
        d.remnant = _remnant(d, tracks, departures)
    return BubbleTracks(found, tracks, departures)


def _start(tracks, parent, parent_touching, index, time, void) -> int:
    ident = len(tracks)
    t = Track(ident, parent=parent, parent_touching=bool(parent_touching))
    t.append(index, time, void)
    tracks[ident] = t
    return ident


def _lookup(fv: FrameVoids, cells: np.ndarray) -> np.ndarray:
    """Labels of fv's raster at the global cells (0 outside it)."""
    local = cells - fv.origin
    inside = np.all((local >= 0) & (local < np.array(fv.labels.shape)), axis=1)
    out = np.zeros(len(cells), np.int64)
    out[inside] = fv.labels[tuple(local[inside].T)]
    return out


def _overlap(prev: FrameVoids, fv: FrameVoids) -> np.ndarray:
    """(old, new) counts of the old voids' cells that lie in each new void."""
    index = fv.label_index()
    counts = np.zeros((len(prev.voids), len(fv.voids)), np.int64)
    for i, v in enumerate(prev.voids):
        lab = _lookup(fv, v.cells)
        for k, c in zip(*np.unique(lab[lab > 0], return_counts=True), strict=True):
            if int(k) in index:
                counts[i, index[int(k)]] = c
    return counts


def _opened(void: Void, fv: FrameVoids) -> bool:
    lab = _lookup(fv, void.cells)
    return bool(np.isin(lab, list(fv.atmosphere)).any()) if fv.atmosphere else False


def _nearest_pairs(prev, fv, old, new, reach_dt):
    """Greedy nearest-centroid pairs of unlinked voids within reach_dt + R_old + R_new [m]."""
    pairs = []
    for i in old:
        for j in new:
            a, b = prev.voids[i], fv.voids[j]
            d = float(np.linalg.norm(a.centroid - b.centroid))
            if d <= reach_dt + a.radius + b.radius:
                pairs.append((d, i, j))
    used_i, used_j, out = set(), set(), []
    for _, i, j in sorted(pairs):
        if i not in used_i and j not in used_j:
            used_i.add(i)
            used_j.add(j)
            out.append((i, j))
    return out


def _departure(t: Track, tracks, hold: float) -> Departure | None:
    times = list(t.times)
    touching = list(t.touching)
    lead = 0
    if t.parent is not None:  # a split child: its parent's contact in the frame before counts as its own
        p = tracks[t.parent]
        k_split = p.frames.index(t.frames[0] - 1) if (t.frames[0] - 1) in p.frames else None
        if k_split is not None:
            times.insert(0, p.times[k_split])
            touching.insert(0, p.touching[k_split])
            lead = 1
    if t.end == "merged" and t.merged_touching:  # it ends back on the wall (in the void it merged into)
        return None
    k = departure(times, touching, hold=hold)
    if k is None or k < lead:
        return None
    k -= lead
    y = np.array([c[1] for c in t.centroid[k:]])
    tt = np.array(t.times[k:])
    speed = float(np.polyfit(tt, y, 1)[0]) if len(tt) >= 2 else float("nan")
    return Departure(
        ident=t.ident,
        time=t.times[k],
        radius=t.radius[k],
        height=float(t.centroid[k][1]),
        rise_speed=speed,
        rise=float(y[-1] - y[0]),
        until=t.times[-1],
        final_radius=t.radius[-1],
        end=t.end,
        remnant=None,
    )


def _remnant(d: Departure, tracks, departures) -> Remnant | None:
    frame = tracks[d.ident].frames[tracks[d.ident].times.index(d.time)]
    best = None
    for t in tracks.values():
        if t.ident == d.ident or frame not in t.frames:
            continue
        k = t.frames.index(frame)
        if t.touching[k] and (best is None or t.radius[k] > best[1]):
            best = (t, t.radius[k], k)
    if best is None:
        return None
    t, radius, k = best
    gone = tracks[d.ident]
    necked = (t.ident == gone.parent and gone.frames[0] == frame) or (t.parent == gone.ident and t.frames[0] == frame)
    chain, largest = [t], max(t.radius[k:])
    while chain[-1].end == "merged":  # a remnant absorbed into another void goes on as that void
        chain.append(tracks[chain[-1].merged_into])
        largest = max(largest, *chain[-1].radius)
    idents = {c.ident for c in chain}
    later = any(e.ident in idents and e.time > d.time for e in departures)
    return Remnant(t.ident, float(radius), float(largest), chain[-1].times[-1], chain[-1].end, necked, later)
