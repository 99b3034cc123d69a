"""The particle interaction models (eqs. 6-8) are exact on a perfect lattice for the fields they target.

Why, with S_j = sum over the lattice offsets v = r_j - r_i of a particle whose r_e-neighbourhood is
complete (at least r_e from the lattice edge), w_v = w(|v|):

* The lattice is invariant under v -> -v, so every odd moment sum_v w_v v, sum_v w_v v_a v_b v_c ... is 0.
* It is invariant under swapping axes and flipping one axis, so the second moment tensor
  sum_v w_v v v^T / |v|^2 is isotropic, c I, and its trace sum_v w_v = n0 gives c = n0 / d.
* Gradient (eq. 6), phi = a.x + b: phi_j - phi_i = a.v, so <grad phi> = d/n0 sum_v w_v (v v^T / |v|^2) a
  = d/n0 (n0/d) a = a.
* Divergence (eq. 7), u = M x + c: u_j - u_i = M v, so <div u> = d/n0 sum_v w_v v^T M v / |v|^2
  = d/n0 tr(M (n0/d) I) = tr(M).
* Laplacian (eq. 8), phi = |x|^2: phi_j - phi_i = 2 x_i.v + |v|^2. The first term is odd in v and sums to 0;
  the second sums to sum_v w_v |v|^2 = lambda n0 by the definition of lambda (eq. 9, on the same lattice
  and r_e). So <lap phi> = 2d / (lambda n0) * lambda n0 = 2d, the exact Laplacian of |x|^2 in d dimensions.

These identities need n0 and lambda of the same r_e and lattice as the sum, which is what lattice_sums gives.

Float32: the spacing is a power of two and the lattice is centred on the origin, so positions, offsets,
|v|^2 and the test fields are exact in float32 (few mantissa bits) and the lattice is perfect in float32
too; what remains is the rounding of each term (sqrt, r_e / r, - 1, products, quotients: at most
ROUNDINGS_PER_TERM of them) and of the K-term sum. The first-order bound used per particle is
    |error| <= scale * (K + ROUNDINGS_PER_TERM) * u * sum_j T_j + 4 u |exact|,
u = 2^-24, T_j a majorant of term j with w replaced by r_e / r (w's own rounding error is ~u r_e / r,
largest where w -> 0), the last part for n0, lambda and d/n0 passed and combined in float32.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import warp as wp

from warp_mps import kernels
from warp_mps.params import lattice_sums

U32 = 2.0**-24  # float32 unit round-off
ROUNDINGS_PER_TERM = 8
L0 = 2.0**-6  # 0.015625 m: a realistic spacing that is exact in binary


def lattice_case(dim, re_ratio, lattice, neighbor_list, host_neighbors, device):
    """Lattice, neighbour lists (radius r_e) and the interior particles (full neighbourhood)."""
    margin = math.ceil(re_ratio)
    interior_per_axis = 3
    count = 2 * margin + interior_per_axis
    points, idx = lattice(dim, count, L0)
    re = re_ratio * L0
    expected_count, n0, lam = lattice_sums(dim, re_ratio, L0)
    neighbors, counts = neighbor_list(points, re, device, expected_count + 8, dim=dim)
    interior = np.flatnonzero(np.all((idx >= margin) & (idx < count - margin), axis=1))
    c = counts.numpy()
    # A complete neighbourhood is the premise of exactness: the full shell count of test_lattice_constants.
    assert np.all(c[interior] == expected_count), f"interior counts {np.unique(c[interior])} != {expected_count}"
    return points, neighbors, counts, interior, re, n0, lam, host_neighbors(neighbors, counts)


def term_majorants(points, lists, i, re, kind, field=None):
    """sum_j T_j for particle i (see the module docstring)."""
    xi = points[i]
    total = 0.0
    for j in lists[i]:
        v = points[j] - xi
        r = float(np.linalg.norm(v))
        if kind == "gradient":  # |(phi_j - phi_i) w v_k / r^2| <= |dphi| (re/r) / r
            total += abs(field[j] - field[i]) * (re / r) / r
        elif kind == "divergence":  # |(u_j - u_i).v w / r^2| <= |du| (re/r) / r
            total += float(np.linalg.norm(field[j] - field[i])) * (re / r) / r
        else:  # |(phi_j - phi_i) w| <= |dphi| re/r
            total += abs(field[j] - field[i]) * (re / r)
    return total


def bound(scale, count, majorant, exact):
    return scale * (count + ROUNDINGS_PER_TERM) * U32 * majorant + 4.0 * U32 * abs(exact)


DIMS_AND_RADII = [(2, 2.1), (2, 4.0), (3, 2.1), (3, 4.0)]


@pytest.mark.parametrize(("dim", "re_ratio"), DIMS_AND_RADII)
def test_gradient_of_linear_field_is_exact(device, lattice, neighbor_list, host_neighbors, dim, re_ratio):
    points, neighbors, counts, interior, re, n0, _, lists = lattice_case(
        dim, re_ratio, lattice, neighbor_list, host_neighbors, device
    )
    a = np.array([0.75, -1.25, 0.5 if dim == 3 else 0.0])  # dyadic: a.x + b exact in float32
    b = 0.375
    phi = points @ a + b
    assert np.all(phi.astype(np.float32) == phi), "test field not exact in float32"
    out = wp.zeros(len(points), dtype=wp.vec3, device=device)
    wp.launch(
        kernels.evaluate_gradient,
        dim=len(points),
        inputs=[
            wp.array(points.astype(np.float32), dtype=wp.vec3, device=device),
            wp.array(phi.astype(np.float32), dtype=float, device=device),
            neighbors,
            counts,
            re,
            dim,
            n0,
        ],
        outputs=[out],
        device=device,
    )
    grad = out.numpy().astype(np.float64)
    for i in interior:
        majorant = term_majorants(points, lists, i, re, "gradient", phi)
        for k in range(3):
            tol = bound(dim / n0, len(lists[i]), majorant, a[k])
            err = abs(grad[i, k] - a[k])
            assert err <= tol, f"particle {i}: grad_{k} = {grad[i, k]!r}, exact {a[k]}, |error| {err:.3g} > {tol:.3g}"


@pytest.mark.parametrize(("dim", "re_ratio"), DIMS_AND_RADII)
def test_divergence_of_linear_velocity_is_exact(device, lattice, neighbor_list, host_neighbors, dim, re_ratio):
    points, neighbors, counts, interior, re, n0, _, lists = lattice_case(
        dim, re_ratio, lattice, neighbor_list, host_neighbors, device
    )
    m = np.array([[0.5, -0.25, 1.5], [2.0, -1.75, 0.125], [-0.5, 0.75, 1.25]])
    shift = np.array([0.25, -3.0, 1.0])
    u = points @ m.T + shift  # u = M x + c; in 2D only the x-y block of M can reach the r_ij.u sums
    assert np.all(u.astype(np.float32) == u), "test field not exact in float32"
    exact = float(np.trace(m[:dim, :dim]))
    out = wp.zeros(len(points), dtype=float, device=device)
    wp.launch(
        kernels.evaluate_divergence,
        dim=len(points),
        inputs=[
            wp.array(points.astype(np.float32), dtype=wp.vec3, device=device),
            wp.array(u.astype(np.float32), dtype=wp.vec3, device=device),
            neighbors,
            counts,
            re,
            dim,
            n0,
        ],
        outputs=[out],
        device=device,
    )
    div = out.numpy().astype(np.float64)
    for i in interior:
        tol = bound(dim / n0, len(lists[i]), term_majorants(points, lists, i, re, "divergence", u), exact)
        err = abs(div[i] - exact)
        assert err <= tol, f"particle {i}: div u = {div[i]!r}, exact tr(M) = {exact}, |error| {err:.3g} > {tol:.3g}"


@pytest.mark.parametrize(("dim", "re_ratio"), DIMS_AND_RADII)
def test_laplacian_of_quadratic_field_is_exact(device, lattice, neighbor_list, host_neighbors, dim, re_ratio):
    points, neighbors, counts, interior, re, n0, lam, lists = lattice_case(
        dim, re_ratio, lattice, neighbor_list, host_neighbors, device
    )
    phi = (points**2).sum(axis=1)
    assert np.all(phi.astype(np.float32) == phi), "test field not exact in float32"
    exact = 2.0 * dim
    out = wp.zeros(len(points), dtype=float, device=device)
    wp.launch(
        kernels.evaluate_laplacian,
        dim=len(points),
        inputs=[
            wp.array(points.astype(np.float32), dtype=wp.vec3, device=device),
            wp.array(phi.astype(np.float32), dtype=float, device=device),
            neighbors,
            counts,
            re,
            dim,
            n0,
            lam,
        ],
        outputs=[out],
        device=device,
    )
    lap = out.numpy().astype(np.float64)
    scale = 2.0 * dim / (lam * n0)
    for i in interior:
        tol = bound(scale, len(lists[i]), term_majorants(points, lists, i, re, "laplacian", phi), exact)
        err = abs(lap[i] - exact)
        assert err <= tol, f"particle {i}: lap phi = {lap[i]!r}, exact 2d = {exact}, |error| {err:.3g} > {tol:.3g}"


@pytest.mark.parametrize("dim", [2, 3])
def test_laplacian_needs_matching_lambda(device, lattice, neighbor_list, host_neighbors, dim):
    # Control: the exactness above is not a tautology of the test. With lambda of another radius
    # (2.1 l0 instead of 4.0 l0) eq. 8 is off by the ratio of the two lambdas, far beyond round-off.
    points, neighbors, counts, interior, re, n0, lam, _ = lattice_case(
        dim, 4.0, lattice, neighbor_list, host_neighbors, device
    )
    _, _, lam_other = lattice_sums(dim, 2.1, L0)
    phi = (points**2).sum(axis=1)
    out = wp.zeros(len(points), dtype=float, device=device)
    wp.launch(
        kernels.evaluate_laplacian,
        dim=len(points),
        inputs=[
            wp.array(points.astype(np.float32), dtype=wp.vec3, device=device),
            wp.array(phi.astype(np.float32), dtype=float, device=device),
            neighbors,
            counts,
            re,
            dim,
            n0,
            lam_other,
        ],
        outputs=[out],
        device=device,
    )
    # float32 relative error here is ~1e-6 (the bound above), negligible against lam / lam_other - 1 ~ 1.
    np.testing.assert_allclose(out.numpy()[interior], 2.0 * dim * lam / lam_other, rtol=1e-4)
