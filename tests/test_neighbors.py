"""kernels.build_neighbor_list against brute force: every other particle closer than the radius, once.

Reference: all pairs with |r_j - r_i| < radius (strict, as the kernel's `dot(d, d) < radius^2`), from a
numpy distance matrix on the same float32 positions.
"""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp

F32_ULP = float(np.finfo(np.float32).eps)  # 2^-23: spacing of float32 numbers in [1, 2)

# Radii and offsets are dyadic (few mantissa bits), so positions, differences and squared distances of
# the boundary pairs below are exact in float32 whatever the order of operations or FMA contraction:
# the pair at exactly the radius has dot(d, d) == radius^2 bit for bit.
RADIUS = {2: 0.625, 3: 0.75}
# |v| == radius: (3/8, 4/8) -> 5/8 in 2D; (1/4, 1/2, 1/2) -> 3/4 in 3D (the (1, 2, 2, 3) quadruple).
BOUNDARY_OFFSETS = {
    2: [(0.625, 0.0, 0.0), (0.0, -0.625, 0.0), (-0.375, 0.5, 0.0), (0.375, -0.5, 0.0)],
    3: [(0.75, 0.0, 0.0), (0.0, 0.0, -0.75), (0.25, -0.5, 0.5), (-0.25, 0.5, -0.5)],
}


def random_points(dim: int, rng: np.random.Generator) -> np.ndarray:
    """Uniform points in a box straddling zero (mostly negative coordinates), ~20-30 neighbours each."""
    count, side = {2: (400, 5.0), 3: (800, 3.8)}[dim]
    points = np.zeros((count, 3))
    points[:, :dim] = -3.7 + side * rng.random((count, dim))
    return points


def boundary_pairs(dim: int, base: tuple[float, float, float]) -> tuple[np.ndarray, list[tuple[int, int, bool]]]:
    """A centre point with partners at exactly the radius (excluded) and at radius (1 - 1e-6) (included).

    Returns the points and (i, j, expected_neighbour) for each pair.
    """
    centre = np.array(base)
    points = [centre]
    pairs = []
    for v in BOUNDARY_OFFSETS[dim]:
        v = np.array(v)
        points.append(centre + v)
        pairs.append((0, len(points) - 1, False))
        points.append(centre + v * (1.0 - 1.0e-6))
        pairs.append((0, len(points) - 1, True))
    return np.array(points), pairs


def float32_sq_distances(points32: np.ndarray) -> np.ndarray:
    """|r_j - r_i|^2 in float64 of the float32 positions (differences of float32 near 1 are exact in float64)."""
    p = points32.astype(np.float64)
    d = p[None, :, :] - p[:, None, :]
    return (d * d).sum(axis=-1)


def check_against_brute_force(points: np.ndarray, radius: float, lists: list[list[int]]) -> set[tuple[int, int]]:
    """Assert the lists equal brute force outside a +-8 ulp band around radius^2; return the pairs in the band.

    Inside the band the kernel's float32 dot(d, d) (rounded, maybe FMA-contracted) and the exact value
    can fall on different sides of radius^2; the explicit boundary pairs cover that band exactly.
    """
    p32 = points.astype(np.float32)
    d2 = float32_sq_distances(p32)
    r2 = float(np.float32(radius) * np.float32(radius))
    band = 8 * F32_ULP * r2
    n = len(points)
    np.fill_diagonal(d2, np.inf)
    ambiguous = set()
    for i in range(n):
        got = lists[i]
        assert len(got) == len(set(got)), f"particle {i}: duplicate neighbours {sorted(got)} (a cell visited twice)"
        assert i not in got, f"particle {i} lists itself"
        sure_in = set(np.flatnonzero(d2[i] < r2 - band).tolist())
        maybe = set(np.flatnonzero(np.abs(d2[i] - r2) <= band).tolist())
        ambiguous |= {(min(i, j), max(i, j)) for j in maybe}
        got_set = set(got)
        missing = sure_in - got_set
        extra = got_set - sure_in - maybe
        assert not missing, f"particle {i}: missing neighbours {sorted(missing)} (r = {np.sqrt(d2[i, list(missing)])})"
        assert not extra, f"particle {i}: extra neighbours {sorted(extra)} (r = {np.sqrt(d2[i, list(extra)])})"
    return ambiguous


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("tiny_grid", [False, True], ids=["solver-grid", "3-cell-grid"])
def test_neighbor_sets_equal_brute_force(device, neighbor_list, host_neighbors, dim, tiny_grid):
    # The 3-cell grid hashes many far-apart cells onto each bucket: the distance test must reject them,
    # and a query spanning the whole grid must still visit each bucket once.
    rng = np.random.default_rng(1234 + dim)
    radius = RADIUS[dim]
    cloud = random_points(dim, rng)
    base = (-2.5, -1.75, 0.0) if dim == 2 else (-2.5, -1.75, -0.5)
    special, pairs = boundary_pairs(dim, base)
    # Keep random points away from the special cluster so its expected sets are just the listed pairs.
    far = np.linalg.norm(cloud - np.array(base), axis=1) > 2.0 * radius
    points = np.concatenate([special, cloud[far]])

    # Preconditions in float32, the kernel's arithmetic (see BOUNDARY_OFFSETS).
    p32 = points.astype(np.float32)
    d2 = float32_sq_distances(p32)
    r2 = float(np.float32(radius)) ** 2
    for i, j, inside in pairs:
        if inside:
            assert d2[i, j] < r2 * (1.0 - 1.0e-6), f"pair ({i}, {j}) not clearly inside in float32: {d2[i, j]} vs {r2}"
        else:
            assert d2[i, j] == r2, f"pair ({i}, {j}) not exactly at the radius in float32: {d2[i, j]} vs {r2}"

    dims = ((3, 3, 1) if dim == 2 else (3, 3, 3)) if tiny_grid else None
    neighbors, counts = neighbor_list(points, radius, device, 128, dim=dim, dims=dims)
    lists = host_neighbors(neighbors, counts)

    for i, j, inside in pairs:
        assert (j in lists[i]) == inside, f"pair at r = {np.sqrt(d2[i, j])!r} (radius {radius}): listed = {not inside}"
        assert (i in lists[j]) == inside, "neighbour relation not symmetric for a boundary pair"
    assert sorted(lists[0]) == [j for _, j, inside in pairs if inside]

    ambiguous = check_against_brute_force(points, radius, lists)
    # The band is ~1e-6 of r^2 wide: among the random points (those after the special cluster) pairs in
    # it must be rare, or the comparison would leave much unchecked.
    random_ambiguous = [pair for pair in ambiguous if pair[0] >= len(special)]
    assert len(random_ambiguous) <= 2, f"{len(random_ambiguous)} random pairs within 8 ulp of the radius"
    assert {pair for pair in ambiguous if pair[0] == 0} == {(0, j) for _, j, inside in pairs if not inside}
    mean = counts.numpy().mean()
    assert mean > 10, f"mean neighbour count {mean:.1f}: the random set is too sparse to test much"


@pytest.mark.parametrize("dim", [2, 3])
def test_lattice_neighbor_counts(device, lattice, neighbor_list, host_neighbors, dim):
    # On a perfect lattice at negative coordinates the interior count is the shell count (12 / 32 at
    # r_e = 2.1 l0, test_lattice_constants), and the relation is symmetric.
    l0 = 0.0073
    points, idx = lattice(dim, 9, l0, origin=-3.7)
    neighbors, counts = neighbor_list(points, 2.1 * l0, device, 64)
    lists = host_neighbors(neighbors, counts)
    interior = np.all((idx >= 3) & (idx <= 5), axis=1)
    c = counts.numpy()
    expected = {2: 12, 3: 32}[dim]
    assert np.all(c[interior] == expected), f"interior counts {np.unique(c[interior])}, expected {expected}"
    for i, got in enumerate(lists):
        assert len(got) == len(set(got)), f"particle {i}: duplicate neighbours"
        for j in got:
            assert i in lists[j], f"{j} is a neighbour of {i} but not the reverse"


def test_overflow_flag(device, lattice, neighbor_list):
    # 2D lattice, radius 2.1 l0: interior particles have 12 neighbours (the true maximum).
    points, _ = lattice(2, 7, 0.01)
    overflow = wp.zeros(1, dtype=wp.int32, device=device)
    _, counts = neighbor_list(points, 0.021, device, 12, overflow=overflow)
    assert int(overflow.numpy()[0]) == 0, "overflow set with exactly enough slots"
    assert counts.numpy().max() == 12

    overflow.zero_()
    _, counts = neighbor_list(points, 0.021, device, 5, overflow=overflow)
    # overflow[0] records the largest true count; the stored counts are capped at the slot count.
    assert int(overflow.numpy()[0]) == 12, f"overflow = {int(overflow.numpy()[0])}, expected the true count 12"
    c = counts.numpy()
    assert np.all(c == 5), f"stored counts {np.unique(c)}, expected all capped at 5 (even a corner has 5)"
