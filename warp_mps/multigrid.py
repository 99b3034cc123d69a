"""Aggregation multigrid preconditioner of the pressure CG (params.pressure_preconditioner = "multigrid").

Levels (kernels.multigrid): the particle matrix of eq. 10; level 1 = the cells of side
multigrid_cell_ratio l0 of a fixed grid over the scene's initial bounding box, each unknown row aggregated
to the cell of r*_i; further levels merge 2 x 2 (x 2) cells until at most multigrid_coarsest_cells remain, solved
exactly (dense Cholesky). Galerkin coarse operators, rebuilt every step after the assembly (`setup`).

`apply(r, z, status)` is one symmetric V-cycle z = M^-1 r: `multigrid_sweeps` damped-Jacobi sweeps
(weight omega) before and after each coarse correction, the correction scaled by alpha
(multigrid_over_correction). With the same sweeps before and after and an exact coarsest solve, the error
propagation E = S^nu (I - alpha P B_c P^T A) S^nu is self-adjoint in the A inner product, and with
0 < omega lambda_max(D^-1 A) < 2 (lambda_max <= 2 for these weakly diagonally dominant rows, Gershgorin)
S is a strict A-contraction, so eig(E) < 1 whatever alpha > 0: M is symmetric positive definite, as PCG needs.

Every array has a fixed shape and every launch reads the CG's device stop flag: the V-cycle sits inside
the CG's captured batches (warp_mps.pcg) with no host read. Deterministic on the CPU; on CUDA the two
atomic sums (A_1 = P^T A P and b_1 = P^T r) make the preconditioner reproducible only to rounding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from . import kernels as K

__all__ = ["MultigridPreconditioner", "COARSEST_CELLS"]

COARSEST_CELLS = 64
"""Default of level_shapes' `coarsest` (params.multigrid_coarsest_cells is the run's value)."""


@dataclass
class Level:
    """One cell level: grid dims, stencil half-width, the operator and the V-cycle's vectors."""

    dims: tuple[int, int, int]
    half: tuple[int, int, int]
    values: wp.array  # [slots, cells]
    inv_diagonal: wp.array
    b: wp.array
    x: list  # two buffers for the Jacobi sweeps

    @property
    def cells(self) -> int:
        return self.dims[0] * self.dims[1] * self.dims[2]

    @property
    def slots(self) -> int:
        return (2 * self.half[0] + 1) * (2 * self.half[1] + 1) * (2 * self.half[2] + 1)

    @property
    def center(self) -> int:
        return self.slots // 2


def level_shapes(dim: int, extent, cell: float, radius: float, coarsest: int = COARSEST_CELLS) -> list:
    """[(dims, half), ...] of the cell levels for a grid over `extent` [m] with cells of side `cell` [m] and
    matrix entries within `radius` [m]: half-width ceil(radius / cell) at level 1, (s + 1) // 2 below."""
    dims = [max(1, int(math.ceil(extent[a] / cell))) if a < dim else 1 for a in range(3)]
    s = int(math.ceil(radius / cell - 1e-9))
    half = [s if a < dim else 0 for a in range(3)]
    shapes = [(tuple(dims), tuple(half))]
    while np.prod(dims) > coarsest:
        dims = [(d + 1) // 2 for d in dims]
        half = [(h + 1) // 2 for h in half]
        shapes.append((tuple(dims), tuple(half)))
    return shapes


class MultigridPreconditioner:
    """The levels' arrays for a particle system of n rows; `setup` each step, `apply` inside the CG."""

    def __init__(self, n: int, *, params, lower, upper, device, dtype=wp.float32):
        self.n = n
        self.device = device
        self.dtype = dtype
        self.sweeps = params.multigrid_sweeps
        self.weight = params.multigrid_jacobi_weight
        self.over_correction = params.multigrid_over_correction
        cell = params.multigrid_cell_ratio * params.particle_spacing
        self.lower = wp.vec3(*[float(v) for v in lower])
        self.inv_cell = 1.0 / cell
        extent = np.asarray(upper, np.float64) - np.asarray(lower, np.float64)
        radius = params.radius_laplacian * params.particle_spacing
        shapes = level_shapes(params.dim, extent, cell, radius, params.multigrid_coarsest_cells)
        self.levels: list[Level] = []
        for dims, half in shapes:
            cells = dims[0] * dims[1] * dims[2]
            slots = (2 * half[0] + 1) * (2 * half[1] + 1) * (2 * half[2] + 1)
            self.levels.append(
                Level(
                    dims,
                    half,
                    wp.zeros((slots, cells), dtype=dtype, device=device),
                    wp.zeros(cells, dtype=dtype, device=device),
                    wp.zeros(cells, dtype=dtype, device=device),
                    [wp.zeros(cells, dtype=dtype, device=device) for _ in range(2)],
                )
            )
        m = self.levels[-1].cells
        self.dense = wp.zeros((m, m), dtype=wp.float64, device=device)
        self.aggregate = wp.zeros(n, dtype=wp.int32, device=device)
        self._fine_buffer = wp.zeros(n, dtype=dtype, device=device)
        self._matrix = None

    def describe(self) -> str:
        parts = ["x".join(str(d) for d in lv.dims[: 3 if lv.half[2] > 0 else 2]) for lv in self.levels]  # 3D: 3
        return f"{len(self.levels)} cell levels ({' > '.join(parts)} cells), coarsest solved by dense Cholesky"

    # -- set-up ---------------------------------------------------------------------------------------
    def setup(
        self, positions, kinds, free_surface, matrix_columns, matrix_counts, off_diagonal, diagonal, inv_diagonal
    ) -> None:
        """Aggregates from r*, the Galerkin operators of every level and the coarsest factor (device only)."""
        dev = self.device
        self._matrix = (matrix_columns, matrix_counts, off_diagonal, diagonal)
        self._inv_diagonal = inv_diagonal
        first = self.levels[0]
        wp.launch(
            K.assign_aggregates,
            dim=self.n,
            inputs=[positions, kinds, free_surface, self.lower, self.inv_cell, wp.vec3i(*first.dims)],
            outputs=[self.aggregate],
            device=dev,
        )
        first.values.zero_()
        wp.launch(
            K.assemble_coarse_operator,
            dim=self.n,
            inputs=[*self._matrix, self.aggregate, wp.vec3i(*first.dims), wp.vec3i(*first.half)],
            outputs=[first.values],
            device=dev,
        )
        for k, level in enumerate(self.levels):
            if k > 0:
                fine = self.levels[k - 1]
                level.values.zero_()
                wp.launch(
                    K.coarsen_operator,
                    dim=level.cells,
                    inputs=[fine.values, fine.inv_diagonal, wp.vec3i(*fine.dims), wp.vec3i(*fine.half)],
                    outputs=[wp.vec3i(*level.dims), wp.vec3i(*level.half), level.values],
                    device=dev,
                )
            wp.launch(
                K.invert_stencil_diagonal,
                dim=level.cells,
                inputs=[level.values, level.center],
                outputs=[level.inv_diagonal],
                device=dev,
            )
        last = self.levels[-1]
        self.dense.zero_()
        wp.launch(
            K.fill_dense,
            dim=last.cells,
            inputs=[last.values, wp.vec3i(*last.dims), wp.vec3i(*last.half), last.slots],
            outputs=[self.dense],
            device=dev,
        )
        wp.launch(K.factor_dense, dim=1, inputs=[self.dense, last.cells], device=dev)

    # -- the V-cycle ----------------------------------------------------------------------------------
    def apply(self, r, z, status) -> None:
        """z = M^-1 r, one symmetric V-cycle; a no-op once status[0] != 0 (the CG has stopped)."""
        dev, n, w, nu = self.device, self.n, self.weight, self.sweeps
        matrix, inv_diagonal = self._matrix, self._inv_diagonal
        # 2 nu - 1 buffer swaps in all: starting in the spare buffer, the last sweep writes z
        buffers = [self._fine_buffer, z]
        cur = 0
        wp.launch(K.smooth_rows_from_zero, dim=n, inputs=[status, inv_diagonal, w, r], outputs=[buffers[0]], device=dev)
        for _ in range(nu - 1):
            self._smooth_rows(status, matrix, inv_diagonal, r, buffers[cur], buffers[1 - cur])
            cur = 1 - cur
        first = self.levels[0]
        first.b.zero_()
        wp.launch(
            K.restrict_row_residual,
            dim=n,
            inputs=[status, *matrix, self.aggregate, r, buffers[cur]],
            outputs=[first.b],
            device=dev,
        )
        x_coarse = self._cycle(0, status)
        wp.launch(
            K.prolong_to_rows,
            dim=n,
            inputs=[status, self.aggregate, self.over_correction, x_coarse],
            outputs=[buffers[cur]],
            device=dev,
        )
        for _ in range(nu):
            self._smooth_rows(status, matrix, inv_diagonal, r, buffers[cur], buffers[1 - cur])
            cur = 1 - cur
        assert buffers[cur] is z

    def _smooth_rows(self, status, matrix, inv_diagonal, b, x_in, x_out) -> None:
        wp.launch(
            K.smooth_rows,
            dim=self.n,
            inputs=[status, *matrix, inv_diagonal, self.weight, b, x_in],
            outputs=[x_out],
            device=self.device,
        )

    def _cycle(self, index: int, status):
        """V-cycle on cell level `index` for its right side level.b; returns the buffer holding the result."""
        dev, w = self.device, self.weight
        level = self.levels[index]
        if index == len(self.levels) - 1:
            wp.launch(
                K.solve_dense,
                dim=1,
                inputs=[status, self.dense, level.cells, level.b],
                outputs=[level.x[0]],
                device=dev,
            )
            return level.x[0]
        dims, half = wp.vec3i(*level.dims), wp.vec3i(*level.half)
        x = level.x
        cur = 0
        wp.launch(
            K.smooth_cells_from_zero,
            dim=level.cells,
            inputs=[status, level.inv_diagonal, w, level.b],
            outputs=[x[0]],
            device=dev,
        )
        for _ in range(self.sweeps - 1):
            self._smooth_stencil(status, level, dims, half, x[cur], x[1 - cur])
            cur = 1 - cur
        coarse = self.levels[index + 1]
        coarse_dims = wp.vec3i(*coarse.dims)
        wp.launch(
            K.restrict_stencil_residual,
            dim=coarse.cells,
            inputs=[status, level.values, level.inv_diagonal, dims, half, level.slots, level.b, x[cur], coarse_dims],
            outputs=[coarse.b],
            device=dev,
        )
        x_coarse = self._cycle(index + 1, status)
        wp.launch(
            K.prolong_to_cells,
            dim=level.cells,
            inputs=[status, dims, coarse_dims, self.over_correction, x_coarse],
            outputs=[x[cur]],
            device=dev,
        )
        for _ in range(self.sweeps):
            self._smooth_stencil(status, level, dims, half, x[cur], x[1 - cur])
            cur = 1 - cur
        return x[cur]

    def _smooth_stencil(self, status, level: Level, dims, half, x_in, x_out) -> None:
        wp.launch(
            K.smooth_stencil,
            dim=level.cells,
            inputs=[status, level.values, level.inv_diagonal, dims, half, level.slots, self.weight, level.b, x_in],
            outputs=[x_out],
            device=self.device,
        )
