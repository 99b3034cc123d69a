"""Shared fixtures: the Warp device, a perfect lattice, and a neighbour list built with the library kernel."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
import warp as wp

from warp_mps import kernels

wp.config.log_level = wp.LOG_WARNING

DEVICES = ["cpu"] + (["cuda:0"] if wp.is_cuda_available() else [])


@pytest.fixture(params=DEVICES)
def device(request) -> str:
    """Every test taking `device` runs on the CPU and, where one is present, on the first CUDA device."""
    return request.param


def make_lattice(dim: int, count: int, spacing: float, *, origin: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A perfect square (2D) or cubic (3D) lattice of count^dim points.

    Args:
        dim: 2 or 3.
        count: points per axis.
        spacing: l0 [m].
        origin: coordinate [m] of index 0 on every axis; None centres the lattice on the origin, so half
            of every axis is negative.

    Returns:
        positions (N, 3) float64 [m] (z = 0 in 2D) and integer indices (N, dim).
    """
    if origin is None:
        origin = -0.5 * (count - 1) * spacing
    axes = [np.arange(count)] * dim
    indices = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    positions = np.zeros((len(indices), 3))
    positions[:, :dim] = origin + indices * spacing
    return positions, indices


def grid_dims(points: np.ndarray, radius: float, dim: int) -> tuple[int, int, int]:
    """Hash-grid size as MPSSolver._grid_dims chooses it: one cell per radius of extent, >= 3, z = 1 in 2D."""
    extent = points.max(axis=0) - points.min(axis=0)
    cells = [int(min(max(math.ceil(e / radius) + 1, 3), 256)) for e in extent]
    if dim == 2:
        cells[2] = 1  # all z = 0: one layer of cells, so no cell is visited twice
    return tuple(cells)


def build_neighbor_list(
    points: np.ndarray,
    radius: float,
    device: str,
    max_neighbors: int,
    *,
    dim: int | None = None,
    dims: tuple[int, int, int] | None = None,
    overflow: wp.array | None = None,
) -> tuple[wp.array, wp.array]:
    """Neighbours closer than `radius` [m] from kernels.build_neighbor_list on a wp.HashGrid.

    Args:
        points: (N, 2) or (N, 3) positions [m]; 2-column input (or z all zero) is a 2D set.
        radius: search radius [m] (the grid cell width too, as in the solver).
        device: Warp device.
        max_neighbors: slots per particle.
        dim: 2 or 3; inferred from `points` when None.
        dims: hash-grid cells per axis; None sizes it as the solver does.
        overflow: optional int32 array of length 1 that receives the largest overflowing count.

    Returns:
        (neighbors (max_neighbors, N) int32, slot-major, counts (N,) int32) device arrays.
    """
    points = np.asarray(points, dtype=np.float64)
    if points.shape[1] == 2:
        points = np.concatenate([points, np.zeros((len(points), 1))], axis=1)
    if dim is None:
        dim = 2 if np.all(points[:, 2] == 0.0) else 3
    n = len(points)
    positions = wp.array(points.astype(np.float32), dtype=wp.vec3, device=device)
    grid = wp.HashGrid(*(dims or grid_dims(points, radius, dim)), device=device)
    grid.build(positions, radius)
    neighbors = wp.zeros((max_neighbors, n), dtype=wp.int32, device=device)  # slot-major [slot, particle]
    counts = wp.zeros(n, dtype=wp.int32, device=device)
    if overflow is None:
        overflow = wp.zeros(1, dtype=wp.int32, device=device)
    wp.launch(
        kernels.build_neighbor_list,
        dim=n,
        inputs=[grid.id, positions, radius, max_neighbors],
        outputs=[neighbors, counts, overflow],
        device=device,
    )
    wp.synchronize_device(device)  # the grid is freed on return; the launch must have finished with it
    return neighbors, counts


def neighbor_sets(neighbors: wp.array, counts: wp.array) -> list[list[int]]:
    """Host copy of the list: particle i's neighbour indices, in stored order (duplicates kept)."""
    nb, c = neighbors.numpy().T, counts.numpy()
    return [nb[i, : c[i]].tolist() for i in range(len(c))]


@pytest.fixture
def lattice() -> Callable[..., tuple[np.ndarray, np.ndarray]]:
    """make_lattice(dim, count, spacing, *, origin=None)."""
    return make_lattice


@pytest.fixture
def neighbor_list() -> Callable[..., tuple[wp.array, wp.array]]:
    """build_neighbor_list(points, radius, device, max_neighbors, *, dim=None, dims=None, overflow=None)."""
    return build_neighbor_list


@pytest.fixture
def host_neighbors() -> Callable[[wp.array, wp.array], list[list[int]]]:
    """neighbor_sets(neighbors, counts): the list on the host, one Python list per particle."""
    return neighbor_sets
