"""Checks of a run's input made before any kernel runs, and the time-step limits they rely on.

DESIGN.md (Errors): a bad parameter or scene value is refused before any kernel runs, with a message
naming the field, the value and the allowed range. MPSParams checks its own fields; this module checks
what needs the scene too: its arrays (shapes, finite values, kinds, overlapping particles, fluid inside
the domain) and a fixed time step against the explicit viscosity limit.
"""

from __future__ import annotations

import math

import numpy as np

from .params import LatticeConstants, MPSParams, ParameterError

__all__ = ["MIN_INITIAL_DISTANCE_RATIO", "capillary_time_step_limit", "viscous_time_step_limit", "validate_run"]

MIN_INITIAL_DISTANCE_RATIO = 0.5
"""Initial particles closer than this fraction of l0 are refused as overlapping (a scene built twice over the
same region, or duplicated points). The scenes' lattices are exactly l0 apart."""

VISCOUS_COURANT = 0.2
"""c of the explicit diffusion limit dt <= c l0^2 / nu (the solver's historic constant)."""


def viscous_time_step_limit(params: MPSParams, lattice: LatticeConstants) -> float:
    """Largest stable dt [s] of the explicit viscosity term (eq. 8 in eq. 2); inf when nu = 0.

    The explicit update u <- u + dt nu L u is stable while dt nu rho(L) <= 2. Gershgorin on a row of L
    (coef = 2d / (lambda n0); a wall neighbour, mirrored to -u_i, adds 2 coef w_ij to the diagonal and
    nothing off it) bounds rho(L) by 2 coef n = 4d/lambda (n / n0), so dt <= lambda / (2 d nu) (n0 / n)
    is sufficient. Half of that (room for n up to 2 n0), and at most the historic 0.2 l0^2 / nu:
    dt = min(0.2 l0^2, lambda / (4 d)) / nu. Default 2D (r_e = 4 l0, lambda = 3.71 l0^2): 0.2 l0^2 / nu.
    """
    nu = params.kinematic_viscosity
    if nu <= 0.0:
        return math.inf
    l0 = params.particle_spacing
    return min(VISCOUS_COURANT * l0 * l0, lattice.lambda_laplacian / (4.0 * params.dim)) / nu


def capillary_time_step_limit(params: MPSParams) -> float:
    """Largest dt [s] that resolves the fastest capillary wave, sqrt(rho l0^3 / (2 pi sigma)) (Brackbill, Kothe &
    Zemach 1992, eq. 62: a wave of length 2 l0 must not travel more than l0 in one step); inf when sigma = 0."""
    sigma = params.surface_tension
    if sigma <= 0.0:
        return math.inf
    return math.sqrt(params.density * params.particle_spacing**3 / (2.0 * math.pi * sigma))


def _check_array(name: str, value, shape: tuple, dtype_kind: str) -> np.ndarray:
    a = np.asarray(value)
    if a.ndim != len(shape) or any(s is not None and a.shape[k] != s for k, s in enumerate(shape)):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise ParameterError(f"scene.{name}: shape {a.shape}, expected {want}")
    if a.dtype.kind not in dtype_kind:
        raise ParameterError(f"scene.{name}: dtype {a.dtype}, expected a {'float' if 'f' in dtype_kind else 'int'}")
    return a


def _check_finite(name: str, a: np.ndarray) -> None:
    bad = ~np.isfinite(a)
    if bad.any():
        row = int(np.flatnonzero(bad.reshape(len(a), -1).any(axis=1))[0])
        raise ParameterError(
            f"scene.{name}: {int(bad.reshape(len(a), -1).any(axis=1).sum())} particles with NaN or inf, "
            f"e.g. particle {row} = {a[row].tolist()}; allowed: finite values"
        )


def validate_run(scene, params: MPSParams, lattice: LatticeConstants, *, with_viscosity: bool) -> None:
    """Refuse a scene or a scene/parameter pair the solver cannot run; raises ParameterError.

    Checked: array shapes and dtypes; finite positions and velocities; kinds in {0 fluid, 1 wall, 2 dummy};
    at least one fluid particle; z = 0 in 2D; a non-empty domain holding every fluid particle; no two
    particles closer than MIN_INITIAL_DISTANCE_RATIO l0; a fixed time step within the explicit viscosity
    limit (viscous_time_step_limit) when the scene declares viscosity.
    """
    if scene.dim != params.dim:
        raise ParameterError(f"scene.dim = {scene.dim!r}: must equal params.dim = {params.dim!r}")
    kinds = _check_array("kinds", scene.kinds, (None,), "iu")
    n = len(kinds)
    x = _check_array("positions", scene.positions, (n, 3), "f")
    v = _check_array("velocities", scene.velocities, (n, 3), "f")
    _check_finite("positions", x)
    _check_finite("velocities", v)
    bad_kind = ~np.isin(kinds, (0, 1, 2))
    if bad_kind.any():
        k = int(np.flatnonzero(bad_kind)[0])
        raise ParameterError(f"scene.kinds[{k}] = {int(kinds[k])}: allowed values are 0 (fluid), 1 (wall), 2 (dummy)")
    fluid = kinds == 0
    if not fluid.any():
        raise ParameterError(f"scene {scene.name!r}: no fluid particle (kinds == 0) among {n}")
    if params.dim == 2 and np.any(x[:, 2] != 0.0):
        k = int(np.flatnonzero(x[:, 2] != 0.0)[0])
        raise ParameterError(f"scene.positions[{k}] z = {float(x[k, 2])!r}: a 2D scene needs z = 0")
    lower = np.asarray(scene.domain_lower, dtype=np.float64)
    upper = np.asarray(scene.domain_upper, dtype=np.float64)
    if lower.shape != (3,) or upper.shape != (3,) or not (np.isfinite(lower).all() and np.isfinite(upper).all()):
        raise ParameterError(f"scene.domain_lower/upper = {lower.tolist()}, {upper.tolist()}: need finite 3-vectors")
    if np.any(lower >= upper):
        raise ParameterError(f"scene.domain_lower = {lower.tolist()}: must be < domain_upper = {upper.tolist()}")
    xf = x[fluid].astype(np.float64)
    out = np.any((xf < lower) | (xf > upper), axis=1)
    if out.any():
        k = int(np.flatnonzero(fluid)[np.flatnonzero(out)[0]])
        raise ParameterError(
            f"scene.positions[{k}] = {x[k].tolist()}: fluid must start inside the domain "
            f"[{lower.tolist()}, {upper.tolist()}] m"
        )
    l0 = params.particle_spacing
    if n > 1:
        from scipy.spatial import cKDTree

        limit = MIN_INITIAL_DISTANCE_RATIO * l0
        pairs = cKDTree(x[:, : params.dim].astype(np.float64)).query_pairs(limit, output_type="ndarray")
        if len(pairs):
            i, j = (int(a) for a in pairs[0])
            d = float(np.linalg.norm(x[i].astype(np.float64) - x[j]))
            raise ParameterError(
                f"scene.positions: {len(pairs)} overlapping particle pairs, e.g. {i} and {j} at distance "
                f"{d:.3g} m; allowed: >= {MIN_INITIAL_DISTANCE_RATIO:g} particle_spacing = {limit:g} m"
            )
    dt = params.fixed_time_step
    if dt > capillary_time_step_limit(params):
        raise ParameterError(
            f"fixed_time_step = {dt!r}: allowed range is (0, {capillary_time_step_limit(params):.4g}] s, the capillary "
            f"limit sqrt(rho l0^3 / (2 pi sigma)) at surface_tension = {params.surface_tension:g} N/m (Brackbill 1992)"
        )
    if dt > 0.0 and with_viscosity:
        dt_max = viscous_time_step_limit(params, lattice)
        if dt > dt_max:
            raise ParameterError(
                f"fixed_time_step = {dt!r}: allowed range is (0, {dt_max:.4g}] s, the explicit viscosity limit "
                f"min(0.2 l0^2, lambda / (4 d)) / nu at kinematic_viscosity = {params.kinematic_viscosity:g} m^2/s "
                "(lower the step or use fixed_time_step = 0, which keeps every step within it)"
            )
