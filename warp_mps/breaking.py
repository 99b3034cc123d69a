"""Wave breaking on a slope: onset, breaking point and breaker type from the particles (paper 4.2, Fig. 12).

Onset (kinematic criterion; e.g. Perlin, Choi & Tian, Annu. Rev. Fluid Mech. 2013): the wave breaks where
the horizontal velocity of the fluid at its crest reaches `onset_ratio` (0.85) of the crest's propagation
speed, taken as the shallow-water celerity sqrt(g (d + eta)) of the local depth d and crest elevation eta
(measured onsets lie at u/c = 0.8-1; the top particle's velocity is noisy, so the lower end is used).
The breaking point is that crest: position, still-water depth d_b and breaker height H_b (crest minus the
lowest surface between it and one wavelength seaward).

Crests are followed one by one (`surface_crests`): the local maxima of the main body's surface profile (top of
each column of width l0) that stand above the still-water level and rise at least `min_prominence` above the
surface half a wavelength seaward, where the still water is at least 2 l0 deep. The swash tongue running up the
beach is thus never a crest (it was, when the crest was the body's highest point shoreward of the toe: on a
beach the swash is often higher than the steepening wave). After onset the breaking crest is tracked from
frame to frame (the crest nearest to where it would be at its celerity), and the front is taken around it.

Particle-scale splashes (issue 4 item 4). With a 4x smaller time step the surface layer is noisier (single
particles thrown 1-3 l0 above still water at up to 0.7 m/s, and voids of 3-4 l0 under surface particles), and the
first detector (`LEGACY`) read onsets and plunging jets from that noise, before the wave could have arrived. A
crest now counts for onset only if it is a wave (defaults of classify_breaking; none is fitted to the diagram):
- arrival gate: at x only from the earliest time a wave sent by the wavemaker (at x = 0, moving from t = 0) can
  be there, `arrival_time(x)` = int dx / sqrt(g (d(x) + H)). sqrt(g (d + H)) bounds every speed a crest of this
  train can have: the linear phase and group speeds (omega / k <= sqrt(g d) at every depth) and the celerity
  of a solitary wave or bore of elevation up to the wavemaker's H; so the gate rejects only impossible onsets,
  not late ones.
- width: the surface profile is the running median of the column tops over 5 columns (`smooth` = 2), so a
  feature narrower than 3 columns (a particle or two thrown up) is no crest. A wave crest is wider: even the
  sharpest, the 120-degree crest of the limiting Stokes wave, drops only tan(30 deg) 2 l0 = 1.2 l0 at 2 columns
  from its tip, and the crests here are 10-100 l0 long.
- robust crest velocity: u is the second largest horizontal velocity of the top layer of the crest's front (the
  particles within 1.5 l0 of their column's top, from one column behind the crest to the last column shoreward
  still above half its elevation, the top of the face, and neither above the crest nor further than 2 (eta -
  trough) ahead, where the next crest begins), not the fastest particle: two particles at least must
  reach the kinematic limit. At onset the fluid at the top of the face overtakes the wave (in the example's
  wave at h/l0 = 15, 2-4 particles at the lip of a steep front, 0.76 m/s against c = 0.77 m/s, while the
  plateau behind it moves at half of c: so the median over the crest's top is not used, it never reaches c).
- persistence: crests are linked from frame to frame (to the last frame's crest nearest to where this one was at
  its celerity, no further back than 1.5 c dt + 2 l0); a crest counts once it has been followed for `min_age` =
  1/8 period and moved shoreward over the last 1/8 period at 0.5-1.5 times its celerity (a wave crest runs at
  about c; a noise bump stands or hops; the margins are wide against the column quantisation, 1 l0 in 0.1-0.2 l0
  per frame of c dt). Known miss (docs/wave_breaking.md, session 6): on the 0.3 slope at T = 1.6 s a real
  breaker's median-profile crest is not followed for 1/8 period, so no onset is found there.

Type (overturning-jet criterion, in place of the paper's angular momentum of the front, whose threshold it
does not give): after onset, a plunging breaker throws a jet ahead of its face, so columns of the main fluid
body hold fluid above the still-water level over an empty gap of at least `gap` l0 (air under the jet), over
at least `overhang` l0 of horizontal length, within one period; a spilling breaker's crest collapses down its
face without ever enclosing such a gap. Thresholds: gap = 3 l0 and overhang = 3 l0 (measured in still and
non-breaking waves at the default time step, the disordered surface layer opens gaps of up to 2 l0 in single
columns). The overhang is one jet: the longest run of such columns, a run allowing holes of one column (a jet
one or two particles thick leaves some l0 columns without a particle), its length its count of gap columns,
and only within [x_c - 2 H_b, x_c + 4 H_b] of the tracked crest x_c (the jet leaves the crest and plunges ahead
of it, a few H_b away). Scattered single-column voids of the noisy surface, which the first detector summed over
the whole tank, no longer add up.

Second measure, the paper's: the angular momentum of the wave front. The front is the main body's fluid above
the still-water level within 1.5 H_b of the crest; its angular velocity about its centre of mass is
Omega = L_z / I_z (L_z = sum (r - r_c) x (u - u_c), I_z = sum |r - r_c|^2, unit masses; Omega < 0 turns a
wave that runs to +x over). Its rotation angle theta = -int Omega dt over one period after onset is recorded
(`rotation`): a front that turns over, from a vertical face to a horizontal jet, has turned by pi/2, so the
second classification (`kind_rotation`) is plunging if theta >= pi/2. The paper states no threshold; this one
is set from the geometry of overturning, not fitted to any run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .analysis import main_body

__all__ = [
    "BreakingResult",
    "Crest",
    "LEGACY",
    "arrival_time",
    "bed_height",
    "classify_breaking",
    "front_angular_velocity",
    "gap_columns",
    "overturning_length",
    "running_median",
    "surface_crests",
    "surface_profile",
]


def bed_height(x: np.ndarray, toe: float, slope: float) -> np.ndarray:
    return np.where(x < toe, 0.0, (x - toe) * slope)


@dataclass(frozen=True)
class Crest:
    x: float
    """column centre [m]"""
    eta: float
    """elevation above the still-water level [m] (top particle's centre + l0/2)"""
    trough: float
    """lowest surface elevation within half a wavelength seaward [m]"""
    u: float
    """largest horizontal velocity in the crest's top [m/s]"""
    celerity: float
    """shallow-water celerity sqrt(g (d + eta)) [m/s]"""
    depth: float
    """still-water depth d under the crest [m]"""


def surface_profile(x: np.ndarray, y: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """(column centres, top y) of the columns of width l0 that hold fluid, in increasing x."""
    cols = np.floor(x / spacing).astype(np.int64)
    order = np.argsort(cols, kind="stable")
    cols, ys = cols[order], y[order]
    starts = np.flatnonzero(np.r_[True, np.diff(cols) != 0])
    return (cols[starts] + 0.5) * spacing, np.maximum.reduceat(ys, starts)


def running_median(values: np.ndarray, half_width: int) -> np.ndarray:
    """Median over the 2 half_width + 1 neighbours (fewer at the ends); half_width 0 returns the values."""
    if half_width <= 0:
        return np.asarray(values, dtype=float)
    n = len(values)
    padded = np.pad(np.asarray(values, dtype=float), half_width, constant_values=np.nan)
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * half_width + 1)
    return np.nanmedian(windows, axis=1)[:n]


def arrival_time(
    x,
    *,
    depth: float,
    toe: float,
    slope: float,
    wave_height: float = 0.0,
    gravity: float = 9.81,
    wavemaker_x: float = 0.0,
):
    """Earliest time [s] a wave from the wavemaker (at wavemaker_x, moving from t = 0) can be at x [m]:
    int dx / c_max(x) with c_max = sqrt(g (d(x) + H)), which bounds the linear phase and group speeds at every
    depth (omega / k <= sqrt(g d)) and the celerity of a solitary wave or bore of crest elevation up to H. In
    closed form over the flat bed and the uniform slope; inf where d + H <= 0."""
    x = np.asarray(x, dtype=float)
    total = depth + wave_height
    flat = (np.minimum(x, toe) - wavemaker_x) / math.sqrt(gravity * total)
    if slope <= 0.0:
        return np.maximum(flat, 0.0)
    rest = total - slope * np.maximum(x - toe, 0.0)
    beach = np.where(
        rest > 0.0, 2.0 / (slope * math.sqrt(gravity)) * (math.sqrt(total) - np.sqrt(np.maximum(rest, 0.0))), np.inf
    )
    return np.maximum(flat, 0.0) + beach


def surface_crests(
    positions,
    velocities,
    body,
    spacing,
    depth,
    toe,
    slope,
    *,
    wavelength,
    min_prominence,
    gravity=9.81,
    x_min=-np.inf,
    smooth=2,
    crest_velocity="front",
):
    """The wave crests of the main body between x_min and where the still water is 2 l0 deep, seaward first.

    The surface profile (top of each l0 column) is first replaced by its running median over 2 smooth + 1
    columns (smooth = 0: the raw tops). A crest is a column whose (smoothed) top is the highest within +-2
    columns (the first of a flat top; both neighbours present), above the still-water level, and at least
    `min_prominence` [m] above the lowest top within half a wavelength seaward. Its velocity u, by
    crest_velocity: "front" (the default), the second largest horizontal velocity of the top layer of the crest's
    front, from one column behind the crest to the last column shoreward above half its elevation and not above
    it, at most 2 (eta - trough) ahead, each particle within 1.5 l0 of its column's raw top (-inf with fewer than
    2 particles); "median" or "max" (the first
    detector's), the median or the largest over the particles within 1.5 l0 of the crest column's centre (3
    columns) and less than 1.5 l0 below the smoothed top.
    """
    x, y = positions[body, 0], positions[body, 1]
    u = velocities[body, 0]
    cx, raw = surface_profile(x, y, spacing)
    top = running_median(raw, smooth)
    eta = top + 0.5 * spacing - depth
    n = len(cx)
    # seaward of where the still water is 2 l0 deep: shoreward of it a "crest" is the swash's leading edge, which
    # runs at the kinematic limit by nature (measured at h/l0 = 30: the first ramp wave "broke" in 2 mm of water)
    shoreline = toe + (depth - 2.0 * spacing) / slope if slope > 0.0 else np.inf
    found = []
    if crest_velocity == "front":  # each particle's column top (raw), for the top layer of a crest's front
        col = np.clip(np.searchsorted(cx, x - 0.5 * spacing + 1e-12 * spacing), 0, n - 1)
        column_top = raw[col]
    for k in range(n):
        if eta[k] <= 0.0 or not (x_min <= cx[k] < shoreline):
            continue
        if k < 2 or k + 2 >= n:  # the profile ends within the window: not a confirmed maximum
            continue
        lo, hi = k - 2, k + 3
        window = eta[lo:hi]
        if eta[k] < window.max() or (k > lo and eta[k - 1] == eta[k]):
            continue
        seaward = (cx >= cx[k] - 0.5 * wavelength) & (cx <= cx[k])
        trough = float(eta[seaward].min())
        if eta[k] - trough < min_prominence:
            continue
        d = depth - float(bed_height(np.array([cx[k]]), toe, slope)[0])
        if crest_velocity == "front":
            # the crest's front: from one column behind it to the last column shoreward still above half its
            # elevation (the top of the face), not higher than the crest (that is the next crest's) and within
            # 2 (eta - trough) of it (a face is about as wide as the wave is high); its top layer, each particle
            # within 1.5 l0 of its column's raw top
            reach = cx[k] + 2.0 * max(eta[k] - trough, 2.0 * spacing)
            j = k
            while (
                j + 1 < n
                and 0.5 * eta[k] <= eta[j + 1] <= eta[k]
                and cx[j + 1] - cx[j] < 1.5 * spacing
                and cx[j + 1] <= reach
            ):
                j += 1
            lo_x, hi_x = cx[k] - 1.5 * spacing, cx[j] + 0.5 * spacing
            near = (x >= lo_x) & (x < hi_x) & (y > column_top - 1.5 * spacing)
        else:
            near = (np.abs(x - cx[k]) <= 1.5 * spacing) & (y > top[k] - 1.5 * spacing)
        if not near.any():
            continue
        if crest_velocity == "median":
            crest_u = float(np.median(u[near]))
        elif crest_velocity == "front":  # the second fastest: two particles at least, not one thrown up
            crest_u = float(np.sort(u[near])[-2]) if near.sum() >= 2 else -np.inf
        else:
            crest_u = float(np.max(u[near]))
        c = math.sqrt(gravity * max(d + eta[k], spacing))
        found.append(Crest(float(cx[k]), float(eta[k]), trough, crest_u, c, d))
    return found


def gap_columns(positions, body, spacing, *, gap: float = 3.0, y_min: float | None = None):
    """(column centres [m], in increasing x) of the columns of width l0 where body fluid lies above an empty
    vertical gap of at least `gap` l0 (air under a jet), counting only fluid above y_min."""
    x, y = positions[body, 0], positions[body, 1]
    cols = np.floor(x / spacing).astype(np.int64)
    order = np.lexsort((y, cols))
    cols, ys = cols[order], y[order]
    found = []
    starts = np.flatnonzero(np.r_[True, np.diff(cols) != 0])
    for start, end in zip(starts, np.r_[starts[1:], len(cols)], strict=True):
        yc = ys[start:end]
        if len(yc) > 1:
            big = np.flatnonzero(np.diff(yc) >= gap * spacing)
            if len(big) and (y_min is None or yc[big[-1] + 1] > y_min):
                found.append((cols[start] + 0.5) * spacing)
    return np.array(found)


def overturning_length(
    positions,
    body,
    spacing,
    *,
    gap: float = 2.0,
    y_min: float | None = None,
    window: tuple[float, float] | None = None,
    max_hole: int | None = None,
) -> float:
    """Horizontal extent [m] of the columns (width l0) where body fluid lies above an empty vertical gap of at
    least `gap` l0 (air under a jet), counting only fluid above y_min.

    With max_hole=None (the first detector) every such column of the body counts, wherever it is. With max_hole
    = m, only the longest run of such columns counts, a run allowing up to m columns without a gap between two
    with one (a jet one or two particles thick leaves some l0 columns without a particle); its length is its
    number of gap columns times l0. window=(x_lo, x_hi): only columns with centres inside it count.
    """
    cols = gap_columns(positions, body, spacing, gap=gap, y_min=y_min)
    if window is not None:
        cols = cols[(cols >= window[0]) & (cols <= window[1])]
    if max_hole is None or len(cols) == 0:
        return len(cols) * spacing
    index = np.round(cols / spacing - 0.5).astype(np.int64)
    breaks = np.flatnonzero(np.diff(index) > max_hole + 1)
    runs = np.diff(np.r_[0, breaks + 1, len(index)])
    return int(runs.max()) * spacing


def front_angular_velocity(positions, velocities, body, *, crest_x: float, half_width: float, still_level: float):
    """Omega = L_z / I_z [rad/s] of the front: body fluid above still_level within half_width of crest_x."""
    x = positions[body, :2]
    sel = (x[:, 1] > still_level) & (np.abs(x[:, 0] - crest_x) <= half_width)
    if sel.sum() < 3:
        return 0.0
    r = x[sel] - x[sel].mean(axis=0)
    u = velocities[body][sel, :2]
    u = u - u.mean(axis=0)
    inertia = float(np.sum(r * r))
    return float(np.sum(r[:, 0] * u[:, 1] - r[:, 1] * u[:, 0])) / inertia if inertia > 0.0 else 0.0


@dataclass
class BreakingResult:
    broke: bool
    time: float = float("nan")
    x: float = float("nan")
    depth: float = float("nan")
    """still-water depth at the breaking point [m]"""
    height: float = float("nan")
    """breaker height H_b [m]"""
    overhang: float = 0.0
    """largest overturning length within one period after onset [m]"""
    kind: str = "none"
    """"plunging", "spilling" or "none" (no breaking detected), by the overturning jet"""
    rotation: float = 0.0
    """largest rotation angle of the front within one period after onset [rad] (-int Omega dt)"""
    kind_rotation: str = "none"
    """the type by the front's rotation: plunging if rotation >= pi/2"""
    arrival: float = float("nan")
    """earliest time the wave can be at the breaking point [s] (`arrival_time`; nan without the gate)"""
    crest_speed: float = float("nan")
    """u / c of the breaking crest at onset"""


LEGACY = {
    "arrival": False,
    "smooth": 0,
    "crest_velocity": "max",
    "min_age": 0.0,
    "jet_window": None,
    "max_hole": None,
}
"""classify_breaking's keyword arguments that give the first detector (session 5), for comparisons."""


def classify_breaking(
    frames,
    *,
    spacing,
    depth,
    toe,
    slope,
    period,
    wavelength,
    t_min,
    wave_height=None,
    overhang=3.0,
    gap=3.0,
    onset_ratio=0.85,
    rotation=0.5 * math.pi,
    arrival=True,
    wavemaker_x=0.0,
    gravity=9.81,
    smooth=2,
    crest_velocity="front",
    min_age=0.125,
    speed_range=(0.5, 1.5),
    jet_window=(2.0, 4.0),
    max_hole=1,
):
    """Scan frames [(time, positions, velocities, kinds)] from t_min on: onset, breaking point and type.

    Crests count when they rise 1.5 l0, or a quarter of `wave_height` [m] if given, above the seaward trough
    (the disordered surface layer makes bumps of about one l0). The rules against particle-scale splashes (the
    module docstring says why; `LEGACY` switches them all off):
    - arrival: a crest at x counts only from `arrival_time(x)` on (wavemaker at wavemaker_x, moving from t = 0);
    - smooth, crest_velocity: the profile's running median over 2 smooth + 1 columns, the crest's u the second
      largest of its front's top layer;
    - min_age, speed_range: the crest has been followed from frame to frame for at least min_age periods, and
      over the last min_age periods moved shoreward at speed_range times its celerity;
    - jet_window, max_hole: the overhang counts only the longest run of gap columns (holes of up to max_hole
      columns) within [x_c - jet_window[0] H_b, x_c + jet_window[1] H_b] of the tracked crest x_c (H_b at
      least 2 l0).
    """
    prominence = max(1.5 * spacing, 0.25 * wave_height if wave_height else 0.0)
    span = min_age * period  # [s] a crest must have been followed for
    t_start = t_min - 2.0 * span  # follow the crests from before t_min, so that one can break at t_min
    x_min = toe - 0.5 * wavelength if span > 0.0 else toe  # follow the crests from before the beach
    onset = None
    tracked = None  # (time, x, celerity) of the breaking crest
    angle, t_prev = 0.0, None
    previous = []  # [(x, history [(t, x)])] of the last frame's crests

    def reach_at(x):
        return arrival_time(
            x,
            depth=depth,
            toe=toe,
            slope=slope,
            wave_height=wave_height or 0.0,
            gravity=gravity,
            wavemaker_x=wavemaker_x,
        )

    def is_wave(c, history, t):
        """A crest on the beach, after the wave can be there, followed for min_age periods at a crest's speed."""
        if c.x < toe or (arrival and t < reach_at(c.x)):
            return False
        if span > 0.0:
            old = [h for h in history if h[0] <= t - span + 1e-9]
            if not old:  # followed for less than min_age periods
                return False
            t0, x0 = old[-1]
            speed = (c.x - x0) / (t - t0)
            return speed_range[0] * c.celerity <= speed <= speed_range[1] * c.celerity
        return True

    t_last = None
    for t, pos, vel, kinds in frames:
        if t < t_start:
            continue
        body = main_body(pos, kinds, spacing)
        crests = surface_crests(
            pos,
            vel,
            body,
            spacing,
            depth,
            toe,
            slope,
            wavelength=wavelength,
            min_prominence=prominence,
            gravity=gravity,
            x_min=x_min,
            smooth=smooth,
            crest_velocity=crest_velocity,
        )
        histories = []
        for c in crests:
            # link to the last frame's crest nearest to where this one was at its celerity, within its reach
            history = []
            if t_last is not None:
                step = t - t_last
                lo, hi = c.x - 1.5 * c.celerity * step - 2.0 * spacing, c.x + 2.0 * spacing
                candidates = [p for p in previous if lo <= p[0] <= hi]
                if candidates:
                    best = min(candidates, key=lambda p: abs(p[0] - (c.x - c.celerity * step)))
                    history = [h for h in best[1] if h[0] >= t - 2.0 * span - 1e-9]
            histories.append(history + [(t, c.x)])
        previous = [(c.x, h) for c, h in zip(crests, histories, strict=True)]
        t_last = t
        if t < t_min:
            continue
        if onset is None:
            breaking = [
                c
                for c, h in zip(crests, histories, strict=True)
                if c.u >= onset_ratio * c.celerity and is_wave(c, h, t)
            ]
            if not breaking:
                continue
            crest = breaking[0]
            onset = BreakingResult(True, t, crest.x, crest.depth, crest.eta - crest.trough)
            onset.crest_speed = crest.u / crest.celerity
            if arrival:
                onset.arrival = float(reach_at(crest.x))
            tracked = (t, crest.x, crest.celerity)
        else:
            if t > onset.time + period:
                break
            t0, x0, c0 = tracked
            predicted = x0 + c0 * (t - t0)
            # a crest moves shoreward at up to about its celerity (slower as it shoals): look between where it was
            # and twice as far as predicted, and take the crest nearest to the prediction
            near = [c for c in crests if x0 - 3.0 * spacing <= c.x <= x0 + 2.0 * (predicted - x0) + 3.0 * spacing]
            if near:
                crest = min(near, key=lambda c: abs(c.x - predicted))
                tracked = (t, crest.x, crest.celerity)
            else:  # the crest has collapsed into a bore: follow it at its last celerity
                tracked = (t, predicted, c0)
        window = None
        if jet_window is not None:
            reach = max(onset.height, 2.0 * spacing)
            window = (tracked[1] - jet_window[0] * reach, tracked[1] + jet_window[1] * reach)
        length = overturning_length(pos, body, spacing, gap=gap, y_min=depth, window=window, max_hole=max_hole)
        onset.overhang = max(onset.overhang, length)
        omega = front_angular_velocity(
            pos, vel, body, crest_x=tracked[1], half_width=1.5 * max(onset.height, 2 * spacing), still_level=depth
        )
        if t_prev is not None:
            angle -= omega * (t - t_prev)
            onset.rotation = max(onset.rotation, angle)
        t_prev = t
    if onset is None:
        return BreakingResult(False)
    onset.kind = "plunging" if onset.overhang >= overhang * spacing else "spilling"
    onset.kind_rotation = "plunging" if onset.rotation >= rotation else "spilling"
    return onset
