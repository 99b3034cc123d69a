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
