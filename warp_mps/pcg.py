"""Jacobi-preconditioned CG for the pressure Poisson equation (eq. 10), resident on the device.

Every scalar (alpha, beta, dots, the convergence flag) stays on the device: the host reads the flag
once per `check_every` iterations, and iterations launched after convergence are no-ops, so the
iteration count is exact. Measured against warp.optim.linear.cg (see docs/benchmarks.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import warp as wp

from . import kernels as K

__all__ = ["JacobiPCG", "PCGResult"]


STOP_REASONS = {1: "converged", 2: "iteration cap", 3: "breakdown (p.Ap <= 0)"}


@dataclass
class PCGResult:
    iterations: int
    relative_residual: float
    """||r|| / ||b|| (relative to ||r0|| when b = 0), as tracked by the CG recursion."""
    converged: bool
    stop_reason: str
    host_reads: int
    """How many times the host waited on the device during the solve."""

    def __iter__(self):
        return iter((self.iterations, self.relative_residual, self.converged))

    def __post_init__(self):
        if self.stop_reason not in STOP_REASONS.values():
            raise ValueError(f"unknown CG stop reason {self.stop_reason!r}")


class JacobiPCG:
    """Work vectors for systems of a fixed size n; `solve` takes the matrix of kernels.pressure."""

    def __init__(self, n: int, *, device):
        self.n = n
        self.device = device
        self.x = wp.zeros(n, dtype=float, device=device)
        self.r = wp.zeros_like(self.x)
        self.z = wp.zeros_like(self.x)
        self.p = wp.zeros_like(self.x)
        self.q = wp.zeros_like(self.x)
        self.dots = wp.zeros(4, dtype=float, device=device)
        self.scalars = wp.zeros(6, dtype=float, device=device)
        self.status = wp.zeros(3, dtype=wp.int32, device=device)
        self._dot_views = [self.dots[k : k + 1] for k in range(4)]
        self.last: PCGResult | None = None

    def _dot(self, a, b, slot: int) -> None:
        wp.utils.array_inner(a, b, out=self._dot_views[slot])

    def solve(
        self,
        neighbors,
        neighbor_counts,
        off_diagonal,
        diagonal,
        inv_diagonal,
        rhs,
        *,
        tolerance: float,
        max_iterations: int,
        check_every: int,
    ) -> PCGResult:
        """Solve A x = rhs from the initial guess already in self.x; the solution is left in self.x."""
        n, dev = self.n, self.device
        matrix = [neighbors, neighbor_counts, off_diagonal, diagonal]
        self.status.zero_()  # done = 0 so the first mat-vec runs
        wp.launch(
            K.multiply_pressure_matrix, dim=n, inputs=[*matrix, self.x, self.status], outputs=[self.q], device=dev
        )
        wp.launch(K.residual, dim=n, inputs=[rhs, self.q], outputs=[self.r], device=dev)
        wp.launch(K.start_iteration, dim=n, inputs=[self.r, inv_diagonal], outputs=[self.z, self.p], device=dev)
        self._dot(self.r, self.z, 1)
        self._dot(self.r, self.r, 2)
        self._dot(rhs, rhs, 3)
        wp.launch(
            K.init_scalars,
            dim=1,
            inputs=[self.dots, tolerance, max_iterations],
            outputs=[self.scalars, self.status],
            device=dev,
        )
        host_reads = 0
        launched = 0
        while True:
            for _ in range(check_every):
                self._iterate(matrix, inv_diagonal)
            launched += check_every
            status = self.status.numpy()
            host_reads += 1
            if status[0] != 0 or launched >= max_iterations:
                break
        scalars = self.scalars.numpy()
        iterations = int(status[1])
        reference = float(scalars[2])
        rr = float(scalars[1])
        if reference > 0.0:
            rel = (rr / reference) ** 0.5
        else:
            rel = 0.0 if rr == 0.0 else float("inf")  # b = 0 and r0 = 0: exact at once
        reason = STOP_REASONS.get(int(status[0]), "iteration cap")
        self.last = PCGResult(iterations, rel, reason == "converged", reason, host_reads)
        return self.last

    def _iterate(self, matrix, inv_diagonal) -> None:
        n, dev = self.n, self.device
        wp.launch(
            K.multiply_pressure_matrix, dim=n, inputs=[*matrix, self.p, self.status], outputs=[self.q], device=dev
        )
        self._dot(self.p, self.q, 0)
        wp.launch(K.compute_alpha, dim=1, inputs=[self.dots, self.scalars, self.status], device=dev)
        wp.launch(
            K.update_solution,
            dim=n,
            inputs=[self.scalars, self.status, self.p, self.q, inv_diagonal],
            outputs=[self.x, self.r, self.z],
            device=dev,
        )
        self._dot(self.r, self.z, 1)
        self._dot(self.r, self.r, 2)
        wp.launch(K.compute_beta, dim=1, inputs=[self.dots, self.scalars, self.status], device=dev)
        wp.launch(K.update_direction, dim=n, inputs=[self.scalars, self.status, self.z, self.p], device=dev)
