"""Post-processing of frames: dam-break front and column height, hydrostatic pressure, conservation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

__all__ = [
    "main_body",
    "dam_break_front",
    "dam_break_column_height",
    "load_reference",
    "compare_with_reference",
    "hydrostatic_fit",
    "surface_elevation",
    "wave_statistics",
]

FLUID = 0


def main_body(positions: np.ndarray, kinds: np.ndarray, spacing: float) -> np.ndarray:
    """Indices of the largest connected cluster of fluid particles (pairs closer than 1.5 l0).

    The experiment's surge front is that of the bulk, so splashed droplets ahead of it are left out.
    """
    fluid = np.flatnonzero(kinds == FLUID)
    tree = cKDTree(positions[fluid])
    pairs = tree.query_pairs(1.5 * spacing, output_type="ndarray")
    from scipy.sparse import coo_matrix

    m = len(fluid)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(m, m))
    _, labels = connected_components(graph, directed=False)
    largest = np.bincount(labels).argmax()
    return fluid[labels == largest]


def dam_break_front(positions: np.ndarray, kinds: np.ndarray, spacing: float) -> float:
    """Leading edge z [m] from the back wall (x = 0): the main body's largest x plus l0/2.

    A particle stands for a cell of width l0, so the fluid reaches half a spacing beyond its centre
    (at t = 0 this gives exactly the column width a).
    """
    body = main_body(positions, kinds, spacing)
    return float(positions[body, 0].max() + 0.5 * spacing)


def dam_break_column_height(positions: np.ndarray, kinds: np.ndarray, spacing: float) -> float:
    """Residual column height eta [m] at the back wall: top of the main body within 2 l0 of x = 0."""
    body = main_body(positions, kinds, spacing)
    near_wall = body[positions[body, 0] < 2.0 * spacing]
    if len(near_wall) == 0:
        return 0.0
    return float(positions[near_wall, 1].max() + 0.5 * spacing)


def load_reference(name: str, root: str | Path | None = None) -> np.ndarray:
    """A numeric CSV of assets/ (comment lines start with #, one header row) as an (M, k) array.

    `root` defaults to the checkout's assets/ (the data are not installed with the package).
    """
    base = Path(root) if root else Path(__file__).resolve().parent.parent / "assets"
    rows = []
    for line in (base / name).read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#") or not (line[0].isdigit() or line[0] in "-."):
            continue  # comments and the header row
        rows.append([float(v) for v in line.split(",")])
    return np.array(rows)


def compare_with_reference(t_sim: np.ndarray, z_sim: np.ndarray, reference: np.ndarray, t_max: float) -> dict:
    """RMS of z_sim - z_ref at the reference times <= t_max (z_sim interpolated linearly in t), and the
    largest relative deviation |z_sim - z_ref| / z_ref there; `lead` is the mean of (z_sim - z_ref)/z_ref."""
    ref = reference[(reference[:, 0] <= t_max) & (reference[:, 0] <= t_sim.max())]
    z = np.interp(ref[:, 0], t_sim, z_sim)
    diff = z - ref[:, 1]
    rel = diff / ref[:, 1]
    return {
        "points": len(ref),
        "rms": float(np.sqrt(np.mean(diff**2))),
        "max_relative": float(np.max(np.abs(rel))),
        "mean_relative": float(np.mean(rel)),
    }


def hydrostatic_fit(y: np.ndarray, pressure: np.ndarray, depth: float, density: float, gravity: float) -> dict:
    """Least-squares line p = s y + p0 against rho g (h - y): slope ratio s / (-rho g), bottom ratio
    p0 / (rho g h), and the RMS scatter of p - rho g (h - y) over rho g h."""
    a = np.vstack([y, np.ones_like(y)]).T
    slope, intercept = np.linalg.lstsq(a, pressure, rcond=None)[0]
    exact = density * gravity * (depth - y)
    return {
        "slope_ratio": float(-slope / (density * gravity)),
        "bottom_ratio": float(intercept / (density * gravity * depth)),
        "scatter": float(np.sqrt(np.mean((pressure - exact) ** 2)) / (density * gravity * depth)),
    }


def surface_elevation(positions: np.ndarray, kinds: np.ndarray, x_gauge: float, spacing: float, depth: float) -> float:
    """Wave-gauge reading eta [m] at x_gauge: the top of the main fluid body within l0 of the gauge, plus l0/2
    (the cell top of the highest particle), minus the still-water depth."""
    body = main_body(positions, kinds, spacing)
    column = body[np.abs(positions[body, 0] - x_gauge) < spacing]
    if len(column) == 0:
        return float("nan")
    return float(positions[column, 1].max() + 0.5 * spacing - depth)


def wave_statistics(t: np.ndarray, eta: np.ndarray, t_start: float, t_end: float, *, smooth: float = 0.0) -> dict:
    """Zero-up-crossing analysis of eta(t) on [t_start, t_end]: mean height (crest - trough) and period of the
    complete waves inside the window (crossings by linear interpolation).

    `smooth` [s]: width of a running mean applied first. The gauge reads the top particle, whose jitter
    (a fraction of l0, at the frame rate) would otherwise add spurious crossings and crest spikes.
    """
    m = (t >= t_start) & (t <= t_end) & np.isfinite(eta)
    tt, ee = t[m], eta[m]
    if smooth > 0.0 and len(tt) > 2:
        width = max(1, int(round(smooth / np.median(np.diff(tt)))))
        kernel = np.ones(width) / width
        pad = width // 2
        ee = np.convolve(np.pad(ee, (pad, width - 1 - pad), mode="edge"), kernel, mode="valid")
    ee = ee - np.mean(ee)
    up = np.flatnonzero((ee[:-1] < 0.0) & (ee[1:] >= 0.0))
    crossings = tt[up] - ee[up] * (tt[up + 1] - tt[up]) / (ee[up + 1] - ee[up])
    heights, periods = [], []
    for a, b in zip(crossings[:-1], crossings[1:], strict=True):
        inside = (tt >= a) & (tt <= b)
        heights.append(float(ee[inside].max() - ee[inside].min()))
        periods.append(float(b - a))
    return {
        "waves": len(heights),
        "height": float(np.mean(heights)) if heights else float("nan"),
        "period": float(np.mean(periods)) if periods else float("nan"),
        "heights": heights,
        "periods": periods,
    }
