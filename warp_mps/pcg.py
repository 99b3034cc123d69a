"""Jacobi-preconditioned CG for the pressure Poisson equation (eq. 10), resident on the device.

Every scalar (alpha, beta, dots, the stop flag) stays on the device and iterations launched after the
device has stopped are no-ops, so the iteration count is exact whatever the batching. Three ways to
drive the iterations (`graph`):

- "none": launch each kernel from Python; the host reads the flag every `check_every` iterations.
- "batch": the same, with a batch of `check_every` iterations captured once as a graph and replayed
  (CPU and CUDA): launch overhead drops from ~9 launches per iteration to one replay per batch.
- "while": the whole loop in one graph with a device-side condition (wp.capture_while, a CUDA
  conditional node; on the CPU a recorded loop): one host read per solve.

Measured against warp.optim.linear.cg in docs/benchmarks.md.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import warp as wp

from . import kernels as K

__all__ = ["JacobiPCG", "PCGResult", "GRAPH_MODES"]

log = logging.getLogger(__name__)

STOP_REASONS = {1: "converged", 2: "iteration cap", 3: "breakdown (p.Ap <= 0)"}
GRAPH_MODES = ("none", "batch", "while")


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


class JacobiPCG:
    """Work vectors for systems of a fixed size n; `solve` takes the matrix of kernels.pressure."""

    def __init__(self, n: int, *, device, graph: str = "none", dtype=wp.float32, preconditioner=None):
        if graph not in GRAPH_MODES:
            raise ValueError(f"graph = {graph!r}: allowed values are {', '.join(GRAPH_MODES)}")
        if dtype not in (wp.float32, wp.float64):
            raise ValueError(f"dtype = {dtype!r}: allowed values are wp.float32, wp.float64")
        self.n = n
        self.device = device
        self.graph = graph
        self.dtype = dtype
        self.x = wp.zeros(n, dtype=dtype, device=device)
        self.r = wp.zeros_like(self.x)
        self.z = wp.zeros_like(self.x)
        self.p = wp.zeros_like(self.x)
        self.q = wp.zeros_like(self.x)
        self.dots = wp.zeros(4, dtype=dtype, device=device)
        self.scalars = wp.zeros(6, dtype=dtype, device=device)
        if dtype != wp.float32:
            # the float32 right-hand side and inverse diagonal of the assembly, in the solve's precision
            self._rhs = wp.zeros_like(self.x)
            self._inv_diagonal = wp.zeros_like(self.x)
        self.status = wp.zeros(3, dtype=wp.int32, device=device)
        self.running = wp.zeros(1, dtype=wp.int32, device=device)
        self._dot_views = [self.dots[k : k + 1] for k in range(4)]
        self._graphs: dict = {}
        self.last: PCGResult | None = None
        # None: Jacobi, z = D^-1 r inside the vector kernels. Otherwise an object whose apply(r, z, status)
        # overwrites z = M^-1 r after them on the device (warp_mps.multigrid; issue 5), M symmetric positive
        # definite and a no-op once status[0] != 0.
        self.preconditioner = preconditioner

    def _dot(self, a, b, slot: int) -> None:
        wp.utils.array_inner(a, b, out=self._dot_views[slot])

    def solve(
        self,
        matrix_columns,
        matrix_counts,
        off_diagonal,
        diagonal,
        inv_diagonal,
        rhs,
        *,
        tolerance: float,
        max_iterations: int,
        check_every: int,
    ) -> PCGResult:
        """Solve A x = rhs from the initial guess already in self.x; the solution is left in self.x.

        The matrix arrays must be the same objects from call to call for the graphs to be reused.
        """
        matrix = (matrix_columns, matrix_counts, off_diagonal, diagonal)
        if self.dtype != rhs.dtype:
            wp.launch(K.cast_values, dim=self.n, inputs=[rhs, self._rhs], device=self.device)
            wp.launch(K.cast_values, dim=self.n, inputs=[inv_diagonal, self._inv_diagonal], device=self.device)
            rhs, inv_diagonal = self._rhs, self._inv_diagonal
        self.start(matrix, inv_diagonal, rhs, tolerance=tolerance, max_iterations=max_iterations)
        dev = self.device
        host_reads = 0
        graph = self._graph_or_fallback(matrix, inv_diagonal, check_every)
        if self.graph == "while":
            wp.launch(K.update_running, dim=1, inputs=[self.status], outputs=[self.running], device=dev)
            wp.capture_launch(graph)
            status = self.status.numpy()
            host_reads = 1
        else:
            batch = graph
            launched = 0
            while True:
                if batch is not None:
                    wp.capture_launch(batch)
                else:
                    self._iterations(matrix, inv_diagonal, check_every)
                launched += check_every
                status = self.status.numpy()
                host_reads += 1
                if status[0] != 0 or launched >= max_iterations:
                    break
        scalars = self.scalars.numpy()
        reference = float(scalars[2])
        rr = float(scalars[1])
        if reference > 0.0:
            rel = (rr / reference) ** 0.5
        else:
            rel = 0.0 if rr == 0.0 else float("inf")  # b = 0 and r0 = 0: exact at once
        reason = STOP_REASONS.get(int(status[0]), "iteration cap")
        self.last = PCGResult(int(status[1]), rel, reason == "converged", reason, host_reads)
        return self.last

    def start(self, matrix, inv_diagonal, rhs, *, tolerance: float, max_iterations: int) -> None:
        """r = b - A x, z = M^-1 r, p = z and the scalars, from the guess in self.x (no host read)."""
        n, dev = self.n, self.device
        self.status.zero_()  # running, so the first mat-vec runs
        wp.launch(
            K.multiply_pressure_matrix, dim=n, inputs=[*matrix, self.x, self.status], outputs=[self.q], device=dev
        )
        wp.launch(K.residual, dim=n, inputs=[rhs, self.q], outputs=[self.r], device=dev)
        wp.launch(K.start_iteration, dim=n, inputs=[self.r, inv_diagonal], outputs=[self.z, self.p], device=dev)
        if self.preconditioner is not None:
            self.preconditioner.apply(self.r, self.z, self.status)
            wp.copy(self.p, self.z)
        self._dot(self.r, self.z, 1)
        self._dot(self.r, self.r, 2)
        self._dot(rhs, rhs, 3)
        wp.launch(
            K.init_scalars,
            dim=1,
            inputs=[self.dots, self.dtype(tolerance), max_iterations],
            outputs=[self.scalars, self.status],
            device=dev,
        )

    def _graph(self, mode: str, matrix, inv_diagonal, check_every: int):
        """The captured batch of iterations, or the whole device-side loop, built once per matrix arrays."""
        key = (mode, check_every, id(self.preconditioner), id(inv_diagonal), *(id(a) for a in matrix))
        graph = self._graphs.get(key)
        if graph is None:
            with wp.ScopedCapture(device=self.device, force_module_load=True) as capture:
                if mode == "while":
                    wp.capture_while(
                        self.running, lambda: self._iterations(matrix, inv_diagonal, check_every, track_running=True)
                    )
                else:
                    self._iterations(matrix, inv_diagonal, check_every)
            graph = capture.graph
            self._graphs[key] = graph
        return graph

    def _graph_or_fallback(self, matrix, inv_diagonal, check_every: int):
        """The graph of self.graph's mode; a capture the device cannot do (e.g. no conditional nodes before
        CUDA 12.4) drops to the next simpler mode, once, with a warning."""
        while self.graph != "none":
            try:
                return self._graph(self.graph, matrix, inv_diagonal, check_every)
            except Exception as err:  # noqa: BLE001 - any capture failure: run uncaptured rather than stop
                simpler = "batch" if self.graph == "while" else "none"
                log.warning("CG graph mode %r unavailable on %s (%s): using %r", self.graph, self.device, err, simpler)
                self.graph = simpler
        return None

    def _iterations(self, matrix, inv_diagonal, count: int, *, track_running: bool = False) -> None:
        n, dev = self.n, self.device
        for _ in range(count):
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
            if self.preconditioner is not None:
                self.preconditioner.apply(self.r, self.z, self.status)
            self._dot(self.r, self.z, 1)
            self._dot(self.r, self.r, 2)
            wp.launch(K.compute_beta, dim=1, inputs=[self.dots, self.scalars, self.status], device=dev)
            wp.launch(K.update_direction, dim=n, inputs=[self.scalars, self.status, self.z, self.p], device=dev)
        if track_running:
            wp.launch(K.update_running, dim=1, inputs=[self.status], outputs=[self.running], device=dev)
