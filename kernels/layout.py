"""Slot-major copies of the neighbour list and the pressure matrix, for the benchmark's layout study.

The solver stores the per-particle lists row-major ([particle, slot]): one thread reads its row
contiguously, which suits the CPU, but on a GPU the 32 threads of a warp then read 32 rows max_neighbors
apart per slot. Slot-major ([slot, particle]) makes those reads coalesced. `python -m warp_mps bench` times
the number-density loop and the CG mat-vec on both layouts so the choice rests on a measurement.
"""

from typing import Any

import warp as wp

from .weight import weight

wp.set_module_options({"enable_backward": False})


@wp.kernel
def transpose_rows(rows: wp.array2d(dtype=Any), counts: wp.array[wp.int32], slots: wp.array2d(dtype=Any)):
    """slots[k, i] = rows[i, k] for the stored entries k < counts[i]."""
    i = wp.tid()
    for k in range(counts[i]):
        slots[k, i] = rows[i, k]


@wp.kernel
def compute_number_density_slot_major(
    positions: wp.array[wp.vec3],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    re: float,
    number_density: wp.array[float],
):
    """Eq. 5 as kernels.density.compute_number_density, over a slot-major list neighbors[k, i]."""
    i = wp.tid()
    xi = positions[i]
    n = float(0.0)
    for k in range(neighbor_counts[i]):
        n += weight(wp.length(positions[neighbors[k, i]] - xi), re)
    number_density[i] = n


@wp.kernel
def multiply_pressure_matrix_slot_major(
    matrix_columns: wp.array2d[wp.int32],
    matrix_counts: wp.array[wp.int32],
    off_diagonal: wp.array2d[float],
    diagonal: wp.array[float],
    x: wp.array[float],
    y: wp.array[float],
):
    """y = A x as kernels.pressure.multiply_pressure_matrix, over slot-major entries [k, i]."""
    i = wp.tid()
    s = diagonal[i] * x[i]
    for k in range(matrix_counts[i]):
        s += off_diagonal[k, i] * x[matrix_columns[k, i]]
    y[i] = s
