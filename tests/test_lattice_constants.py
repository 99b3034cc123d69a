"""n0 (eq. 5) and lambda (eq. 9) on a perfect lattice against shells summed by hand.

A shell is the set of lattice offsets v (integer vectors, in units of l0) sharing |v|^2; it is written
here as (|v|^2, multiplicity) with the offsets that produce it, so the reference does not depend on
lattice_sums. Every term of a shell has the same r, so n0 = sum_shells m w(r), lambda = sum m r^2 w / n0,
w(r) = r_e / r - 1 for r < r_e (eq. 4; a point at exactly r_e has w = 0 either way).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from warp_mps import MPSParams, lattice_constants
from warp_mps.params import lattice_sums

# 2D, |v|^2 < 2.1^2 = 4.41
SHELLS_2D_2_1 = [
    (1, 4),  # (+-1, 0), (0, +-1)
    (2, 4),  # (+-1, +-1)
    (4, 4),  # (+-2, 0), (0, +-2)
]
# 2D, |v|^2 < 3.1^2 = 9.61 (the textbook preset's Laplacian radius)
SHELLS_2D_3_1 = SHELLS_2D_2_1 + [
    (5, 8),  # (+-2, +-1), (+-1, +-2)
    (8, 4),  # (+-2, +-2)
    (9, 4),  # (+-3, 0), (0, +-3)
]
# 2D, |v|^2 < 16: the paper's Laplacian radius; (+-4, 0) sits at exactly r_e and has w = 0
SHELLS_2D_4_0 = SHELLS_2D_3_1 + [
    (10, 8),  # (+-3, +-1), (+-1, +-3)
    (13, 8),  # (+-3, +-2), (+-2, +-3)
]
# 2D, |v|^2 < 4.5^2 = 20.25: the default neighbour-list radius (r_e 4.0 + skin 0.5)
SHELLS_2D_4_5 = SHELLS_2D_4_0 + [
    (16, 4),  # (+-4, 0), (0, +-4)
    (17, 8),  # (+-4, +-1), (+-1, +-4)
    (18, 4),  # (+-3, +-3)
    (20, 8),  # (+-4, +-2), (+-2, +-4)
]
# 3D, |v|^2 < 4.41
SHELLS_3D_2_1 = [
    (1, 6),  # (+-1, 0, 0) and permutations
    (2, 12),  # (+-1, +-1, 0): 3 positions of the zero x 4 signs
    (3, 8),  # (+-1, +-1, +-1)
    (4, 6),  # (+-2, 0, 0)
]
# 3D, |v|^2 < 16 (7 and 15 are not sums of three squares)
SHELLS_3D_4_0 = SHELLS_3D_2_1 + [
    (5, 24),  # (+-2, +-1, 0): 6 orderings x 4 signs
    (6, 24),  # (+-2, +-1, +-1): 3 orderings x 8 signs
    (8, 12),  # (+-2, +-2, 0)
    (9, 30),  # (+-2, +-2, +-1): 3 x 8 = 24, plus (+-3, 0, 0): 6
    (10, 24),  # (+-3, +-1, 0): 6 x 4
    (11, 24),  # (+-3, +-1, +-1): 3 x 8
    (12, 8),  # (+-2, +-2, +-2)
    (13, 24),  # (+-3, +-2, 0): 6 x 4
    (14, 48),  # (+-3, +-2, +-1): 6 x 8
]
# 3D, |v|^2 < 20.25: the default neighbour-list radius
SHELLS_3D_4_5 = SHELLS_3D_4_0 + [
    (16, 6),  # (+-4, 0, 0)
    (17, 48),  # (+-4, +-1, 0): 6 x 4, plus (+-3, +-2, +-2): 3 x 8
    (18, 36),  # (+-4, +-1, +-1): 3 x 8, plus (+-3, +-3, 0): 3 x 4
    (19, 24),  # (+-3, +-3, +-1): 3 x 8
    (20, 24),  # (+-4, +-2, 0): 6 x 4
]

CASES = {
    (2, 2.1): SHELLS_2D_2_1,
    (2, 3.1): SHELLS_2D_3_1,
    (2, 4.0): SHELLS_2D_4_0,
    (2, 4.5): SHELLS_2D_4_5,
    (3, 2.1): SHELLS_3D_2_1,
    (3, 4.0): SHELLS_3D_4_0,
    (3, 4.5): SHELLS_3D_4_5,
}


def shell_sums(shells: list[tuple[int, int]], re: float) -> tuple[int, float, float]:
    """(count, n0, lambda [l0^2]) summed shell by shell, in float64."""
    count = sum(m for _, m in shells)
    n0 = sum(m * (re / math.sqrt(r2) - 1.0) for r2, m in shells)
    second_moment = sum(m * r2 * (re / math.sqrt(r2) - 1.0) for r2, m in shells)
    return count, n0, second_moment / n0


@pytest.mark.parametrize(("dim", "re"), list(CASES))
def test_lattice_sums_match_hand_summed_shells(dim, re):
    count, n0, lam = shell_sums(CASES[(dim, re)], re)
    got_count, got_n0, got_lam = lattice_sums(dim, re)
    assert got_count == count, f"{dim}D r_e = {re} l0: {got_count} lattice neighbours, shells give {count}"
    # Same float64 terms summed in another order: agreement to a few ulp of the sum.
    np.testing.assert_allclose(got_n0, n0, rtol=1e-13, err_msg=f"n0, {dim}D r_e = {re} l0")
    np.testing.assert_allclose(got_lam, lam, rtol=1e-13, err_msg=f"lambda / l0^2, {dim}D r_e = {re} l0")


def test_published_2d_values():
    # 2D r_e = 2.1 l0, the paper's gradient radius: 4 (1.1) + 4 (2.1/sqrt2 - 1) + 4 (0.05) = 6.5397 and
    # lambda = 4 (1.1 + 2 (2.1/sqrt2 - 1) + 4 (0.05)) / n0 = 1.3884 l0^2, the values quoted by the MPS
    # literature to 4 decimals (so the tolerance is half a unit of the 4th decimal).
    count, n0, lam = shell_sums(SHELLS_2D_2_1, 2.1)
    assert count == 12
    assert abs(n0 - 6.5397) <= 5e-5, f"n0 = {n0:.6f}, expected 6.5397 +- 5e-5"
    assert abs(lam - 1.3884) <= 5e-5, f"lambda = {lam:.6f} l0^2, expected 1.3884 +- 5e-5"
    got_count, got_n0, got_lam = lattice_sums(2, 2.1)
    assert got_count == 12
    assert abs(got_n0 - 6.5397) <= 5e-5, f"lattice_sums n0 = {got_n0:.6f}, expected 6.5397 +- 5e-5"
    assert abs(got_lam - 1.3884) <= 5e-5, f"lattice_sums lambda = {got_lam:.6f} l0^2, expected 1.3884 +- 5e-5"


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("spacing", [0.0073, 0.02, 1.0])
def test_lattice_constants_scale_with_spacing(dim, spacing):
    # n0 is a sum of w(r/l0) and is dimensionless, independent of l0; lambda is a second moment, so it
    # scales as l0^2 (eq. 9). The search-radius count is for r_e 4.0 + skin 0.5 = 4.5 l0.
    params = MPSParams(dim=dim, particle_spacing=spacing)
    lat = lattice_constants(params)
    shells = {2: (SHELLS_2D_2_1, SHELLS_2D_4_0, SHELLS_2D_4_5), 3: (SHELLS_3D_2_1, SHELLS_3D_4_0, SHELLS_3D_4_5)}[dim]
    _, n0_21, _ = shell_sums(shells[0], 2.1)
    _, n0_40, lam_40 = shell_sums(shells[1], 4.0)
    # Relative 1e-12: float64 sums of at most 250 terms, and l0^2 scaling by one rounding each way.
    np.testing.assert_allclose(lat.n0_number_density, n0_21, rtol=1e-12, err_msg="n0 of eq. 5 (r_e 2.1)")
    np.testing.assert_allclose(lat.n0_gradient, n0_21, rtol=1e-12, err_msg="n0 of eq. 6 (r_e 2.1)")
    np.testing.assert_allclose(lat.n0_laplacian, n0_40, rtol=1e-12, err_msg="n0 of eq. 8 (r_e 4.0)")
    np.testing.assert_allclose(
        lat.lambda_laplacian, lam_40 * spacing**2, rtol=1e-12, err_msg=f"lambda [m^2] at l0 = {spacing} m"
    )
    search_count = sum(m for _, m in shells[2])
    assert lat.neighbor_count_search == search_count, (
        f"{lat.neighbor_count_search} lattice neighbours within 4.5 l0, shells give {search_count}"
    )


def test_lambda_ratio_between_spacings():
    # Two runs differing only in l0: lambda_2 / lambda_1 = (l0_2 / l0_1)^2 exactly up to float64 rounding.
    a = lattice_constants(MPSParams(particle_spacing=0.01))
    b = lattice_constants(MPSParams(particle_spacing=0.03))
    np.testing.assert_allclose(b.lambda_laplacian / a.lambda_laplacian, 9.0, rtol=1e-12)
    assert b.n0_laplacian == pytest.approx(a.n0_laplacian, rel=1e-14)
