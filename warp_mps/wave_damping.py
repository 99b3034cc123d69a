"""Damping of progressive waves along a flat bed (issue 4): the measured rate from two gauges and the rate of
linear viscous theory, to separate the numerical damping of the MPS wave tank from the physical one.

Measured: the mean zero-up-crossing height H(x) of the complete waves at each gauge (gauge_heights below);
for an exponential decay H(x) = H(x1) exp(-delta (x - x1)), delta = ln(H1 / H2) / (x2 - x1) [1/m].

Linear viscous theory (amplitude decay, spatial, the wave energy flux E c_g balancing the dissipation D):
- interior of an irrotational wave (Lamb 1932, art. 348; any depth): dE/dt = -4 nu k^2 E, so the amplitude
  decays in time at 2 nu k^2 and in space at delta_s = 2 nu k^2 / c_g;
- laminar bottom boundary layer (Hunt 1952; Dean & Dalrymple, Water Wave Mechanics, sec. 4.10): the Stokes
  layer under the bottom velocity u_b = a omega / sinh(kh) dissipates D = (rho u_b^2 / 2) sqrt(nu omega / 2)
  per unit area, so delta_b = 2 k^2 sqrt(nu / (2 omega)) / (sinh 2kh + 2kh).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["viscous_damping_rates", "damping_rate", "gauge_heights"]


def viscous_damping_rates(k: float, depth: float, omega: float, nu: float, c_g: float) -> dict:
    """Spatial amplitude decay rates [1/m] of linear theory: 'interior' (Lamb art. 348), 'bottom' (laminar
    Stokes layer, Hunt 1952) and their sum 'total'."""
    kh = k * depth
    interior = 2.0 * nu * k * k / c_g
    bottom = 2.0 * k * k * math.sqrt(nu / (2.0 * omega)) / (math.sinh(2.0 * kh) + 2.0 * kh)
    return {"interior": interior, "bottom": bottom, "total": interior + bottom}


def damping_rate(x1: float, h1: float, x2: float, h2: float) -> float:
    """delta [1/m] of H(x) = H1 exp(-delta (x - x1)) through (x1, H1) and (x2, H2)."""
    if not (x2 > x1 and h1 > 0.0 and h2 > 0.0):
        raise ValueError(f"damping_rate: need x2 > x1 and positive heights, got {x1}, {h1}, {x2}, {h2}")
    return math.log(h1 / h2) / (x2 - x1)


def gauge_heights(
    t: np.ndarray, eta: np.ndarray, t_start: float, t_end: float, *, smooth: float, min_crest: float = 0.0
) -> dict:
    """Zero-up-crossing heights (crest - trough) and periods of the complete waves of eta(t) on [t_start, t_end].

    `smooth` [s]: a centred running mean first (against the top-particle jitter, as analysis.wave_statistics).
    `min_crest` [s]: an up-crossing counts only if eta stays above the mean level for at least this long after
    it, so a splash that rises through the mean level in a trough does not split the wave in two (the tool
    passes T / 4; a wave's own crest lasts about T / 2). Crossings by linear interpolation; eta relative to its
    window mean."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    m = (t >= t_start) & (t <= t_end) & np.isfinite(eta)
    tt, ee = t[m], eta[m]
    if smooth > 0.0 and len(tt) > 2:
        width = max(1, int(round(smooth / np.median(np.diff(tt)))))
        pad = width // 2
        ee = np.convolve(np.pad(ee, (pad, width - 1 - pad), mode="edge"), np.ones(width) / width, mode="valid")
    ee = ee - ee.mean()
    up = np.flatnonzero((ee[:-1] < 0.0) & (ee[1:] >= 0.0))
    down = np.flatnonzero((ee[:-1] >= 0.0) & (ee[1:] < 0.0))
    crossings = []
    for i in up:
        later = down[down > i]
        if min_crest > 0.0 and len(later) and tt[later[0] + 1] - tt[i] < min_crest:
            continue  # a spike, not a crest
        crossings.append(tt[i] - ee[i] * (tt[i + 1] - tt[i]) / (ee[i + 1] - ee[i]))
    heights, periods = [], []
    for a, b in zip(crossings[:-1], crossings[1:], strict=True):
        inside = (tt >= a) & (tt <= b)
        heights.append(float(ee[inside].max() - ee[inside].min()))
        periods.append(float(b - a))
    h = np.array(heights)
    return {
        "waves": len(heights),
        "height": float(h.mean()) if len(h) else float("nan"),
        "height_std": float(h.std()) if len(h) > 1 else float("nan"),
        "period": float(np.mean(periods)) if periods else float("nan"),
        "heights": heights,
        "periods": periods,
    }
