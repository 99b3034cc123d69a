"""Other-layout copies of the neighbour list and the pressure matrix, for the benchmark's layout study.

Row-major ([particle, slot]): one thread reads its row contiguously, which suits the CPU, but the 32
threads of a GPU warp then read 32 rows max_neighbors apart per slot. Slot-major ([slot, particle]) makes
those reads coalesced. The solver's neighbour list and pressure matrix are slot-major (chosen by this
study: docs/benchmarks.md); `python -m warp_mps bench` times the number-density loop and the CG mat-vec
on row-major copies beside them.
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
def transpose_slots(slots: wp.array2d(dtype=Any), counts: wp.array[wp.int32], rows: wp.array2d(dtype=Any)):
    """rows[i, k] = slots[k, i] for the stored entries k < counts[i]."""
    i = wp.tid()
    for k in range(counts[i]):
        rows[i, k] = slots[k, i]


@wp.kernel
def compute_number_density_row_major(
    positions: wp.array[wp.vec3],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    re: float,
    number_density: wp.array[float],
):
    """Eq. 5 as kernels.density.compute_number_density, over a row-major list neighbors[i, k]."""
    i = wp.tid()
    xi = positions[i]
    n = float(0.0)
    for k in range(neighbor_counts[i]):
        n += weight(wp.length(positions[neighbors[i, k]] - xi), re)
    number_density[i] = n


@wp.kernel
def multiply_pressure_matrix_row_major(
    matrix_columns: wp.array2d[wp.int32],
    matrix_counts: wp.array[wp.int32],
    off_diagonal: wp.array2d[float],
    diagonal: wp.array[float],
    x: wp.array[float],
    y: wp.array[float],
):
    """y = A x as kernels.pressure.multiply_pressure_matrix, over row-major entries [i, k]."""
    i = wp.tid()
    s = diagonal[i] * x[i]
    for k in range(matrix_counts[i]):
        s += off_diagonal[i, k] * x[matrix_columns[i, k]]
    y[i] = s
