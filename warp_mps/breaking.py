"""Wave breaking on a slope: onset, breaking point and breaker type from the particles (paper 4.2, Fig. 12).

Onset (kinematic criterion; e.g. Perlin, Choi & Tian, Annu. Rev. Fluid Mech. 2013): the wave breaks where
the horizontal velocity of the fluid at its crest reaches `onset_ratio` (0.85) of the crest's propagation
speed, taken as the shallow-water celerity sqrt(g (d + eta)) of the local depth d and crest elevation eta
(measured onsets lie at u/c = 0.8-1; the top particle's velocity is noisy, so the lower end is used).
The breaking point is that crest: position, still-water depth d_b and breaker height H_b (crest minus the
lowest surface between it and one wavelength seaward).

Type (overturning-jet criterion, in place of the paper's angular momentum of the front, whose threshold it
does not give): after onset, a plunging breaker throws a jet ahead of its face, so some column of the main
fluid body holds fluid above the still-water level over an empty gap of at least `gap` l0 (air under the
jet), over at least `overhang` l0 of horizontal length, within one period; a spilling breaker's crest
collapses down its face without ever enclosing such a gap. Thresholds: gap = 3 l0 and overhang = 3 l0
(measured in still and non-breaking waves, the disordered surface layer opens gaps of up to 2 l0 in
single columns).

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
    "bed_height",
    "classify_breaking",
    "crest_state",
    "front_angular_velocity",
    "overturning_length",
]


def bed_height(x: np.ndarray, toe: float, slope: float) -> np.ndarray:
    return np.where(x < toe, 0.0, (x - toe) * slope)


def crest_state(positions, velocities, body, spacing, depth, toe, slope, gravity=9.81, x_min=None):
    """The highest surface point of the main body shoreward of x_min: (x, eta, u_crest, celerity, local depth)."""
    x, y = positions[body, 0], positions[body, 1]
    u = velocities[body, 0]
    keep = x >= (x_min if x_min is not None else -np.inf)
    if not keep.any():
        return None
    x, y, u = x[keep], y[keep], u[keep]
    top = np.argmax(y)
    eta = y[top] + 0.5 * spacing - depth
    d = max(depth - float(bed_height(np.array([x[top]]), toe, slope)[0]), spacing)
    near = np.abs(x - x[top]) < 1.5 * spacing
    crest_u = float(np.max(u[near & (y > y[top] - 1.5 * spacing)]))
    return float(x[top]), float(eta), crest_u, math.sqrt(gravity * max(d + eta, spacing)), d


def overturning_length(positions, body, spacing, *, gap: float = 2.0, y_min: float | None = None) -> float:
    """Horizontal extent [m] of the columns (width l0) where body fluid lies above an empty vertical gap of at
    least `gap` l0 (air under a jet), counting only fluid above y_min."""
    x, y = positions[body, 0], positions[body, 1]
    cols = np.floor(x / spacing).astype(np.int64)
    order = np.lexsort((y, cols))
    cols, ys = cols[order], y[order]
    count = 0
    start = 0
    n = len(cols)
    while start < n:
        end = start
        while end < n and cols[end] == cols[start]:
            end += 1
        yc = ys[start:end]
        if len(yc) > 1:
            gaps = np.diff(yc)
            big = np.flatnonzero(gaps >= gap * spacing)
            if len(big) and (y_min is None or yc[big[-1] + 1] > y_min):
                count += 1
        start = end
    return count * spacing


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
    overhang=3.0,
    gap=3.0,
    onset_ratio=0.85,
    rotation=0.5 * math.pi,
):
    """Scan frames [(time, positions, velocities, kinds)] from t_min on: onset, breaking point and type."""
    onset = None
    angle, t_prev = 0.0, None
    for t, pos, vel, kinds in frames:
        if t < t_min:
            continue
        body = main_body(pos, kinds, spacing)
        state = crest_state(pos, vel, body, spacing, depth, toe, slope, x_min=toe)  # waves break on the beach
        if state is None:
            continue
        xc, eta, u, c, d = state
        if onset is None and u >= onset_ratio * c:
            x, y = pos[body, 0], pos[body, 1]
            seaward = (x > xc - wavelength) & (x < xc)
            trough = (
                float(np.min(_surface(x[seaward], y[seaward], spacing))) + 0.5 * spacing - depth
                if seaward.any()
                else 0.0
            )
            onset = BreakingResult(True, t, xc, d, eta - trough)
        if onset is not None:
            if t > onset.time + period:
                break
            length = overturning_length(pos, body, spacing, gap=gap, y_min=depth)
            onset.overhang = max(onset.overhang, length)
            omega = front_angular_velocity(
                pos, vel, body, crest_x=xc, half_width=1.5 * max(onset.height, 2 * spacing), still_level=depth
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


def _surface(x, y, spacing):
    """Top y of each column of width l0."""
    cols = np.floor(x / spacing).astype(np.int64)
    tops = {}
    for c, yy in zip(cols, y, strict=True):
        if yy > tops.get(c, -np.inf):
            tops[c] = yy
    return np.array(list(tops.values()))
