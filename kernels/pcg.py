"""Jacobi-preconditioned conjugate gradients (Hestenes & Stiefel; Saad, Iterative Methods, alg. 9.1),
as vector kernels whose scalars live on the device so the loop needs no host synchronisation.

scalars: [0] r.z, [1] r.r, [2] reference r.r (b.b, or r0.r0 when b = 0), [3] alpha, [4] beta, [5] tol^2;
dots (filled by wp.utils.array_inner): [0] p.q, [1] r.z new, [2] r.r new, [3] b.b;
status (int): [0] 0 running / 1 converged / 2 stopped at the cap / 3 breakdown (p.q <= 0),
[1] iterations, [2] max iterations. The device alone decides convergence; the host reads the reason.

Generic in the precision of the vectors (float32, or float64 for params.cg_precision = "float64"): every
vector, dot and scalar of one solve has the same type; literals are cast with type(v)(...).
"""

from typing import Any

import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.kernel
def start_iteration(
    r: wp.array(dtype=Any),
    inv_diagonal: wp.array(dtype=Any),
    z: wp.array(dtype=Any),
    p: wp.array(dtype=Any),
):
    """z = M^-1 r, p = z."""
    i = wp.tid()
    zi = inv_diagonal[i] * r[i]
    z[i] = zi
    p[i] = zi


@wp.kernel
def residual(b: wp.array(dtype=Any), ax: wp.array(dtype=Any), r: wp.array(dtype=Any)):
    """r = b - A x."""
    i = wp.tid()
    r[i] = b[i] - ax[i]


@wp.kernel
def init_scalars(
    dots: wp.array(dtype=Any),
    tolerance: Any,
    max_iterations: int,
    scalars: wp.array(dtype=Any),
    status: wp.array[wp.int32],
):
    """Store r.z, r.r and the reference ||b||^2; converged at once if the warm start meets the tolerance.

    With b = 0 (the solution is P = 0) ||b|| cannot serve: the reference is then ||r0||^2, so the
    tolerance is relative to the initial residual instead of never being met.
    """
    scalars[0] = dots[1]
    scalars[1] = dots[2]
    reference = dots[3]
    if reference <= type(reference)(0.0):
        reference = dots[2]
    scalars[2] = reference
    scalars[5] = tolerance * tolerance
    status[1] = 0
    status[2] = max_iterations
    state = int(0)
    if dots[2] <= scalars[5] * reference:
        state = 1
    elif max_iterations <= 0:
        state = 2
    status[0] = state


@wp.kernel
def compute_alpha(dots: wp.array(dtype=Any), scalars: wp.array(dtype=Any), status: wp.array[wp.int32]):
    """alpha = r.z / p.q; p.q <= 0 (A not positive definite on p, or p = 0) is a breakdown: stop."""
    if status[0] != 0:
        return
    pq = dots[0]
    zero = type(pq)(0.0)
    if pq > zero:
        scalars[3] = scalars[0] / pq
    else:
        scalars[3] = zero
        status[0] = 3


@wp.kernel
def update_solution(
    scalars: wp.array(dtype=Any),
    status: wp.array[wp.int32],
    p: wp.array(dtype=Any),
    q: wp.array(dtype=Any),
    inv_diagonal: wp.array(dtype=Any),
    x: wp.array(dtype=Any),
    r: wp.array(dtype=Any),
    z: wp.array(dtype=Any),
):
    """x += alpha p, r -= alpha q, z = M^-1 r."""
    if status[0] != 0:
        return
    i = wp.tid()
    alpha = scalars[3]
    x[i] = x[i] + alpha * p[i]
    ri = r[i] - alpha * q[i]
    r[i] = ri
    z[i] = inv_diagonal[i] * ri


@wp.kernel
def compute_beta(dots: wp.array(dtype=Any), scalars: wp.array(dtype=Any), status: wp.array[wp.int32]):
    """Count the iteration, test ||r|| <= tol ||b|| and the cap, beta = r.z new / r.z."""
    if status[0] != 0:
        return
    status[1] = status[1] + 1
    rz_new = dots[1]
    scalars[1] = dots[2]
    zero = type(rz_new)(0.0)
    beta = zero
    if scalars[0] != zero:
        beta = rz_new / scalars[0]
    scalars[4] = beta
    scalars[0] = rz_new
    if dots[2] <= scalars[5] * scalars[2]:
        status[0] = 1
    elif status[1] >= status[2]:
        status[0] = 2


@wp.kernel
def update_direction(
    scalars: wp.array(dtype=Any),
    status: wp.array[wp.int32],
    z: wp.array(dtype=Any),
    p: wp.array(dtype=Any),
):
    """p = z + beta p."""
    if status[0] != 0:
        return
    i = wp.tid()
    p[i] = z[i] + scalars[4] * p[i]


@wp.kernel
def update_running(status: wp.array[wp.int32], running: wp.array[wp.int32]):
    """running[0] = 1 while the CG has not stopped: the condition of a device-side loop (wp.capture_while)."""
    flag = int(0)
    if status[0] == 0:
        flag = 1
    running[0] = flag


@wp.kernel
def cast_values(source: wp.array(dtype=Any), target: wp.array(dtype=Any)):
    """target = source in target's precision (float32 <-> float64 for the mixed-precision solve)."""
    i = wp.tid()
    target[i] = type(target[i])(source[i])
