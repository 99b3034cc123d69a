"""Pressure reference of a fluid with no free surface (a closed, filled box).

Eq. 10 has Dirichlet rows (P = 0) only at free-surface particles (eq. 11). Without any, the matrix is a
graph Laplacian, singular with the constants as null space, and its right-hand side is generally not
orthogonal to them: CG does not converge. Pressure in a closed incompressible fluid is defined up to a
constant; fixing P = 0 at one particle (the reference, chosen at the top of the box by the solver) selects
the solution with that constant, and the system is positive definite again.
"""

import warp as wp

from .constants import DUMMY

wp.set_module_options({"enable_backward": False})


@wp.kernel
def count_dirichlet_rows(kinds: wp.array[wp.int8], free_surface: wp.array[wp.uint8], count: wp.array[wp.int32]):
    """count[0] += 1 for every solved-kind particle on the free surface (a P = 0 row of eq. 10)."""
    i = wp.tid()
    if kinds[i] != DUMMY and free_surface[i] != wp.uint8(0):
        wp.atomic_add(count, 0, 1)


@wp.kernel
def pin_pressure_reference(count: wp.array[wp.int32], reference: int, free_surface: wp.array[wp.uint8]):
    """With no Dirichlet row at all, make particle `reference` one (P = 0 there, as at a free surface)."""
    if count[0] == 0:
        free_surface[reference] = wp.uint8(1)
