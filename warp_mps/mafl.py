"""MPS-MAFL (paper section 3): relocation of the computing points after the Lagrangian MPS step, with the
convection that relocation implies computed by MAFL on a flow-directional local 1D grid (kernels.mafl).

The solver chain of a scene with a relocation policy (Scene.relocation) is

    MPS Lagrangian step (r^n -> r_L, u^{n+1}, T^{n+1}) -> relocation d = target - r_L
    -> MAFL convection of every carried field (velocity; temperature where the scene has it) -> r = r_L + d

Policies: "lagrangian" (d = 0: the stage runs and must leave every field unchanged), "eulerian" (back to
r^n, the paper's "fully Eulerian description"), "ale" (back by params.relocation_fraction of the
Lagrangian displacement: an arbitrary grid velocity (1 - theta) u). A scene without a policy (None) gets
no MAFL stage and allocates nothing for it.

The choices the paper leaves open (interpolation to the local grid, grid spacing, time-step limit) are
stated in kernels/mafl.py and docs/mafl.md.
"""

from __future__ import annotations

import numpy as np
import warp as wp

from . import kernels as K
from .params import MAFL_SCHEMES, MPSParams, ParameterError, cube_offsets

__all__ = ["RELOCATION_POLICIES", "MAFLConvection", "relocation_fraction", "check_relocation"]

RELOCATION_POLICIES = ("lagrangian", "eulerian", "ale")

SUPPORT_THRESHOLD = 0.6
"""A local-grid point whose fit weights sum to less than this fraction of a full lattice neighbourhood's lies
outside the fluid (a plane free surface or wall gives about 1/2): it takes its neighbour node's value."""


def full_support(dim: int, radius_ratio: float) -> float:
    """sum_j (1 - (r_j / R)^2)^3 over a perfect lattice around one of its points, the point included."""
    offsets = cube_offsets(dim, int(np.ceil(radius_ratio)))
    q2 = (offsets**2).sum(axis=1) / radius_ratio**2
    return float(((1.0 - q2[q2 < 1.0]) ** 3).sum())


def check_relocation(policy) -> None:
    """Refuse an unknown Scene.relocation before any kernel (None: no MAFL stage)."""
    if policy is not None and policy not in RELOCATION_POLICIES:
        raise ParameterError(
            f"scene.relocation = {policy!r}: allowed values are None, {', '.join(RELOCATION_POLICIES)}"
        )


def relocation_fraction(policy: str, params: MPSParams) -> float:
    """theta of d = theta (r^n - r_L): 0 Lagrangian, 1 Eulerian, params.relocation_fraction for "ale"."""
    return {"lagrangian": 0.0, "eulerian": 1.0, "ale": params.relocation_fraction}[policy]


class MAFLConvection:
    """The MAFL convection stage for `particle_count` points on `device` (kernels.convect_mafl).

    Args:
        particle_count: N.
        params: mafl_scheme, mafl_grid_spacing, mafl_interpolation_radius, particle_spacing, dim.
        device: Warp device.
    """

    def __init__(self, particle_count: int, *, params: MPSParams, device=None):
        self.device = wp.get_device(device)
        l0 = params.particle_spacing
        c = K.MAFLConstants()
        c.dim = params.dim
        c.scale = l0
        c.grid_spacing = params.mafl_grid_spacing * l0
        c.fit_radius = params.mafl_interpolation_radius * l0
        c.scheme = MAFL_SCHEMES.index(params.mafl_scheme)
        c.limiter = int(params.mafl_limiter)
        c.full_support = full_support(params.dim, params.mafl_interpolation_radius)
        c.support_threshold = SUPPORT_THRESHOLD
        self.constants = c
        n = particle_count
        self.displacement = wp.zeros(n, dtype=wp.vec3, device=self.device)
        self._scalar_out = None
        self._vector_out = wp.zeros(n, dtype=wp.vec3, device=self.device)
        self._no_scalar = wp.zeros(1, dtype=float, device=self.device)
        self._no_vector = wp.zeros(1, dtype=wp.vec3, device=self.device)

    def reach(self) -> float:
        """Farthest a fitted point can be from the convected point [m]: 2 ds + fit radius (for |d| <= ds)."""
        return 2.0 * self.constants.grid_spacing + self.constants.fit_radius

    def convect(
        self,
        positions: wp.array,
        kinds: wp.array,
        neighbors: wp.array,
        neighbor_counts: wp.array,
        *,
        displacement: wp.array | None = None,
        scalar: wp.array | None = None,
        vector: wp.array | None = None,
    ) -> None:
        """Convect `scalar` and/or `vector` (updated in place) for the relocation `displacement` [m] (default:
        self.displacement) of the points at `positions` [m]; the list must hold every pair within reach()."""
        d = self.displacement if displacement is None else displacement
        n = len(positions)
        if scalar is not None and (self._scalar_out is None or len(self._scalar_out) != n):
            self._scalar_out = wp.zeros(n, dtype=float, device=self.device)
        s_out = self._scalar_out if scalar is not None else self._no_scalar
        v_out = self._vector_out if vector is not None else self._no_vector
        wp.launch(
            K.convect_mafl,
            dim=n,
            inputs=[
                self.constants,
                positions,
                d,
                kinds,
                neighbors,
                neighbor_counts,
                int(scalar is not None),
                scalar if scalar is not None else self._no_scalar,
                int(vector is not None),
                vector if vector is not None else self._no_vector,
            ],
            outputs=[s_out, v_out],
            device=self.device,
        )
        if scalar is not None:
            wp.copy(scalar, s_out)
        if vector is not None:
            wp.copy(vector, v_out)


def uniform_displacement(count: int, d: np.ndarray, device) -> wp.array:
    """The same relocation d [m] (3,) for every point (the Eulerian advection tests)."""
    return wp.array(np.tile(np.asarray(d, np.float32), (count, 1)), dtype=wp.vec3, device=device)
