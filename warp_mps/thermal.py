"""Temperature field of a run: the energy equation (paper eq. 3) with the Laplacian model (eq. 8).

Only scenes that declare 'temperature' in their physics get one (MPSSolver builds it); the field can also
be driven on its own over a fixed set of points (the conduction tests do), given a neighbour list.

Wall conditions are per particle (Scene.thermal_conditions): a wall or dummy particle is either at a
fixed temperature (its stored T, the Dirichlet value; the default) or adiabatic (no pair term with it,
hence no flux). Temperatures are in kelvin.
"""

from __future__ import annotations

import numpy as np
import warp as wp

from . import kernels as K
from .params import LatticeConstants, MPSParams, ParameterError

__all__ = [
    "ThermalField",
    "THERMAL_CONDITIONS",
    "default_thermal_conditions",
    "thermal_diffusivity",
    "thermal_time_step_limit",
    "with_temperature",
]

THERMAL_CONDITIONS = {"free": 0, "fixed": 1, "adiabatic": 2}
"""Per-particle codes of Scene.thermal_conditions (kernels.thermal): fluid is "free"."""

DIFFUSION_COURANT = 0.2
"""c of the explicit diffusion limit dt <= c l0^2 / alpha, as for viscosity (warp_mps.checks)."""


def thermal_diffusivity(params: MPSParams) -> float:
    """alpha = k / (rho C_p) [m^2/s] of eq. 3."""
    return params.thermal_conductivity / (params.density * params.specific_heat)


def thermal_time_step_limit(params: MPSParams, lattice: LatticeConstants) -> float:
    """Largest dt [s] of the explicit conduction step; inf when k = 0.

    The same bound as the explicit viscosity (warp_mps.checks.viscous_time_step_limit, derived there by
    Gershgorin on a row of eq. 8) with nu replaced by alpha: dt = min(0.2 l0^2, lambda / (4 d)) / alpha.
    """
    alpha = thermal_diffusivity(params)
    if alpha <= 0.0:
        return float("inf")
    l0 = params.particle_spacing
    return min(DIFFUSION_COURANT * l0 * l0, lattice.lambda_laplacian / (4.0 * params.dim)) / alpha


def default_thermal_conditions(kinds: np.ndarray) -> np.ndarray:
    """Fluid "free", every wall and dummy particle "fixed" at its initial temperature."""
    return np.where(np.asarray(kinds) == 0, THERMAL_CONDITIONS["free"], THERMAL_CONDITIONS["fixed"]).astype(np.int8)


def check_temperature(temperature, conditions, kinds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Refuse bad temperature input before any kernel (DESIGN.md, Errors); returns float32 and int8 copies."""
    n = len(kinds)
    t = np.asarray(temperature)
    if t.shape != (n,) or t.dtype.kind != "f":
        raise ParameterError(f"scene.temperature: shape {t.shape} dtype {t.dtype}, expected ({n},) floats [K]")
    bad = ~np.isfinite(t) | (t <= 0.0)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"scene.temperature[{i}] = {float(t[i])!r}: allowed range is (0, inf) K")
    c = default_thermal_conditions(kinds) if conditions is None else np.asarray(conditions)
    if c.shape != (n,) or c.dtype.kind not in "iu":
        raise ParameterError(f"scene.thermal_conditions: shape {c.shape} dtype {c.dtype}, expected ({n},) ints")
    fluid = np.asarray(kinds) == 0
    if np.any(c[fluid] != 0) or np.any(~np.isin(c[~fluid], (1, 2))):
        raise ParameterError(
            "scene.thermal_conditions: fluid must be 0 (free), walls and dummies 1 (fixed) or 2 (adiabatic)"
        )
    return t.astype(np.float32), c.astype(np.int8)


class ThermalField:
    """Temperature [K] of every particle and the explicit conduction step of eq. 3.

    Args:
        temperature: (N,) initial temperature [K]; walls keep theirs where they are "fixed".
        spacing: None: eq. 8 (one lattice spacing, params.particle_spacing); (N,) local spacings h_i [m]: the
            least-squares Laplacian of kernels.conduct_heat_least_squares over fit_ratio h_i, for refined points.
        mirrors: None, or (ghosts, sources, odd) index arrays: before each step ghost wall particle ghosts[k]
            takes T[sources[k]] (even) or 2 T_w - T[sources[k]] (odd, T_w its initial temperature) (ghost walls
            mirroring the fluid across a plane; the refinement case of warp_mps.thermal_validation).
        kinds: (N,) particle kinds (0 fluid, 1 wall, 2 dummy).
        params: k, C_p, S, rho and the Laplacian radius (radius_laplacian).
        lattice: n0 and lambda of radius_laplacian (warp_mps.params.lattice_constants).
        conditions: (N,) THERMAL_CONDITIONS codes; None: walls fixed.
        device: Warp device.
    """

    def __init__(
        self,
        temperature,
        kinds: np.ndarray,
        *,
        params: MPSParams,
        lattice: LatticeConstants,
        conditions=None,
        device=None,
        spacing=None,
        fit_ratio: float = 2.1,
        mirrors=None,
    ):
        t, cond = check_temperature(temperature, conditions, kinds)
        self.device = wp.get_device(device)
        self.params = params
        self.temperature = wp.array(t, dtype=float, device=self.device)
        self._next = wp.zeros_like(self.temperature)
        self._compensation = wp.zeros_like(self.temperature)  # Kahan low-order part (kernels.thermal)
        self._compensation_next = wp.zeros_like(self.temperature)
        self.conditions = wp.array(cond, dtype=wp.int8, device=self.device)
        self.kinds = wp.array(np.asarray(kinds, dtype=np.int8), dtype=wp.int8, device=self.device)
        c = K.ThermalConstants()
        c.radius = params.radius_laplacian * params.particle_spacing
        c.laplacian_scale = 2.0 * params.dim / (lattice.lambda_laplacian * lattice.n0_laplacian)
        c.diffusivity = thermal_diffusivity(params)
        c.source_rate = params.heat_source / (params.density * params.specific_heat)
        c.dim = params.dim
        c.wall_model = {"fixed": 0, "mirror": 1}[params.thermal_wall]
        self.constants = c
        self.time_step_limit = thermal_time_step_limit(params, lattice)
        self.spacing = None
        self.fit_ratio = float(fit_ratio)
        if spacing is not None:
            h = np.asarray(spacing, dtype=np.float32)
            if h.shape != t.shape or not np.all(np.isfinite(h) & (h > 0)):
                raise ParameterError(f"spacing: shape {h.shape}, expected {t.shape} positive values [m]")
            self.spacing = wp.array(h, dtype=float, device=self.device)
            # explicit limit of the fitted Laplacian, measured stable at 0.2 h_min^2 / alpha (refinement case)
            alpha = c.diffusivity
            self.time_step_limit = DIFFUSION_COURANT * float(h[cond == 0].min()) ** 2 / alpha if alpha > 0 else np.inf
        self._mirrors = None
        if mirrors is not None:
            ghosts, sources, odd = (np.asarray(a) for a in mirrors)
            self._mirrors = (
                wp.array(ghosts.astype(np.int32), dtype=wp.int32, device=self.device),
                wp.array(sources.astype(np.int32), dtype=wp.int32, device=self.device),
                wp.array(odd.astype(np.int8), dtype=wp.int8, device=self.device),
                wp.array(t[ghosts.astype(np.int64)], dtype=float, device=self.device),
            )

    def conduct(self, positions: wp.array, neighbors: wp.array, neighbor_counts: wp.array, dt: float) -> None:
        """One explicit step of eq. 3 at `positions`; `neighbors` must hold every pair within r_e (or the fit
        radius fit_ratio h_i of the least-squares Laplacian)."""
        if self._mirrors is not None:
            ghosts, sources, odd, wall = self._mirrors
            wp.launch(
                K.update_mirror_temperature,
                dim=len(ghosts),
                inputs=[ghosts, sources, odd, wall],
                outputs=[self.temperature],
                device=self.device,
            )
        if self.spacing is not None:
            wp.launch(
                K.conduct_heat_least_squares,
                dim=len(self.temperature),
                inputs=[
                    self.constants,
                    positions,
                    self.spacing,
                    self.kinds,
                    self.conditions,
                    self.temperature,
                    self._compensation,
                    neighbors,
                    neighbor_counts,
                    self.fit_ratio,
                    dt,
                ],
                outputs=[self._next, self._compensation_next],
                device=self.device,
            )
        else:
            wp.launch(
                K.conduct_heat,
                dim=len(self.temperature),
                inputs=[
                    self.constants,
                    positions,
                    self.kinds,
                    self.conditions,
                    self.temperature,
                    self._compensation,
                    neighbors,
                    neighbor_counts,
                    dt,
                ],
                outputs=[self._next, self._compensation_next],
                device=self.device,
            )
        self.temperature, self._next = self._next, self.temperature
        self._compensation, self._compensation_next = self._compensation_next, self._compensation

    @property
    def compensation(self) -> wp.array:
        """(N,) the Kahan low-order remainder each T carries into the next step (kernels.thermal); a stage that
        overwrites a temperature clears its remainder (kernels.thermal_band.band_to_particles)."""
        return self._compensation

    def numpy(self) -> np.ndarray:
        """Host copy of the temperatures [K]."""
        return self.temperature.numpy().copy()


def with_temperature(scene, temperature, *, conditions=None):
    """A copy of `scene` that declares 'temperature' with these initial values [K] (scalar or (N,)).

    Args:
        scene: a warp_mps.scenes.Scene.
        temperature: initial temperature [K], one value for all particles or one per particle.
        conditions: per-particle THERMAL_CONDITIONS codes, or one of "fixed" / "adiabatic" for every wall and
            dummy particle; None: walls fixed at their initial temperature.
    """
    import dataclasses

    t = np.broadcast_to(np.asarray(temperature, dtype=np.float32), (scene.particle_count,)).copy()
    if isinstance(conditions, str):
        if conditions not in ("fixed", "adiabatic"):
            raise ParameterError(f"conditions = {conditions!r}: allowed values are fixed, adiabatic")
        conditions = np.where(scene.kinds == 0, 0, THERMAL_CONDITIONS[conditions]).astype(np.int8)
    return dataclasses.replace(
        scene, physics=scene.physics | {"temperature"}, temperature=t, thermal_conditions=conditions
    )
