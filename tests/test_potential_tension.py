"""The inter-particle potential surface tension (issue 9; Kondo, Koshizuka & Takimoto 2007; MPSParams.
surface_tension_model = "potential", warp_mps.potential_tension, kernels.potential_tension).

References:
* Surface energy: cutting a perfect lattice along a plane makes two surfaces; the energy to separate the halves is
  the binding energy P(r_ij) of every pair across the cut, 2 sigma per unit area. The reference here counts it
  directly: a lattice block periodic along the cut (images), the pairs between its two halves enumerated one by one;
  potential_coefficient's C must give back sigma.
* Work of adhesion (Young-Dupre): separating a liquid half-space from a wall half-space of the same lattice costs
  W = sigma (1 + cos theta) per unit area; with C_lw = C (1 + cos theta) / 2 the same pair count gives W.
* Newton's third law: F_ij = -F_ji along r_ij, so the forces on any set of fluid particles (no walls, no other forces)
  sum to zero and so do their moments about any point.
* A particle deep in a perfect lattice feels no net force (the pairs cancel by symmetry).

Tolerances:
* Lattice sums in float64 against float64 pair counts: 1e-12 relative (round-off of ~1e3 terms).
* Net force and torque from the kernel in float32: each pair force is summed once into each of two particles and
  the float32 sum of N terms of size F_max rounds to ~N eps F_max; the bound is 1e-5 of sum |F_i| (eps = 6e-8,
  N ~ 30 neighbours, a margin of 5).
* Interior of a lattice: the pair forces cancel to float32 rounding of ~40 terms: 1e-5 of the largest single pair
  force's acceleration.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSParams, MPSSolver, ParameterError
from warp_mps.potential_tension import (
    PotentialTensionStage,
    cohesive_pressure_per_coefficient,
    lattice_stiffness,
    potential_coefficient,
    potential_energy,
    surface_energy_per_coefficient,
    wall_coefficient,
)
from warp_mps.scenes import Scene

wp.config.log_level = wp.LOG_WARNING

L0 = 1.0e-4  # [m]
SIGMA, RHO = 0.0589, 958.0  # water at 100 C [N/m, kg/m^3]


def params(**kw) -> MPSParams:
    base = dict(particle_spacing=L0, density=RHO, surface_tension=SIGMA, surface_tension_model="potential")
    base.update(kw)
    return MPSParams(**base)


def cut_energy(c_top: float, c_bottom_pair: float, radius: float, rows: int = 8, columns: int = 12) -> float:
    """Energy per unit length [J/m^2 per unit depth] to separate the half-plane y > 0 of a 2D lattice (cell centres
    at (k + 1/2) l0) from y < 0, counted pair by pair: a block of `columns` x `rows` above, its periodic images
    along x, the same below; c_bottom_pair is the coefficient of the pairs across the cut (C, or C_lw for a wall)."""
    ix = (np.arange(columns) + 0.5) * L0
    top = np.array([(x, (j + 0.5) * L0) for x in ix for j in range(rows)])
    bottom = np.array([(x, -(j + 0.5) * L0) for x in ix for j in range(rows)])
    period = columns * L0
    energy = 0.0
    for shift in range(-2, 3):  # images along x: radius < 2 periods
        d = top[:, None, :] - (bottom[None, :, :] + np.array([shift * period, 0.0]))
        r = np.hypot(d[..., 0], d[..., 1]).ravel()
        energy += c_bottom_pair * potential_energy(r, L0, radius).sum()
    assert rows * L0 > radius  # the block is deeper than the potential's reach: nothing is cut off
    return energy / period


@pytest.mark.parametrize("radius_ratio", [2.1, 3.1, 4.0])
def test_coefficient_gives_sigma_as_the_surface_energy_of_a_cut_lattice(radius_ratio):
    p = params(potential_radius=radius_ratio)
    c = potential_coefficient(p)
    w = cut_energy(c, c, radius_ratio * L0)  # = 2 sigma: two surfaces
    assert w / 2.0 == pytest.approx(SIGMA, rel=1e-12)
    # C scales as sigma / l0^2 (2D): the same lattice sum in l0 units
    p2 = p.replace(particle_spacing=2.0 * L0, surface_tension=2.0 * SIGMA)
    assert potential_coefficient(p2) == pytest.approx(c / 2.0, rel=1e-12)


@pytest.mark.parametrize("theta", [30.0, 45.0, 90.0, 135.0])
def test_wall_coefficient_gives_the_young_dupre_work_of_adhesion(theta):
    p = params(contact_angle=theta)
    c = potential_coefficient(p)
    work = cut_energy(c, wall_coefficient(p), p.potential_radius * L0)
    assert work == pytest.approx(SIGMA * (1.0 + math.cos(math.radians(theta))), rel=1e-12)


def test_lattice_relations_are_what_the_model_uses():
    """The diagonal cut (anisotropy of the lattice's surface energy, docs/boiling.md) is the same sum with another
    normal; the cohesive tension T equals the lattice's isotropic virial sum f r / (4 l0^2) (square symmetry)."""
    from warp_mps.potential_tension import lattice_offsets

    s_axis = surface_energy_per_coefficient(2, 3.1, 1.0)
    s_diag = surface_energy_per_coefficient(2, 3.1, 1.0, normal=(1.0, 1.0))
    assert 1.0 < s_diag / s_axis < 1.05  # 1.0254: within the 5 % of the tolerances
    v = lattice_offsets(2, 3.1)
    r = np.linalg.norm(v, axis=1)
    virial = ((r - 1.0) * (3.1 - r) * r).sum() / 4.0
    assert cohesive_pressure_per_coefficient(2, 3.1, 1.0) == pytest.approx(virial, rel=1e-12)
    # the dynamical matrix vanishes at k = 0 (a rigid translation costs nothing) and is symmetric
    assert np.abs(lattice_stiffness((0.0, 0.0), 3.1)).max() == 0.0
    d = lattice_stiffness((0.7, -1.3), 3.1)
    assert d[0, 1] == pytest.approx(d[1, 0], rel=1e-12)


def _free_scene(xy: np.ndarray, kinds=None) -> Scene:
    x = np.zeros((len(xy), 3), np.float32)
    x[:, :2] = xy
    k = np.zeros(len(xy), np.int8) if kinds is None else kinds
    lo, hi = x.min(axis=0) - 10 * L0, x.max(axis=0) + 10 * L0
    lo[2], hi[2] = -L0, L0
    return Scene(
        name="pairs",
        dim=2,
        positions=x,
        velocities=np.zeros_like(x),
        kinds=k,
        domain_lower=lo,
        domain_upper=hi,
        physics=frozenset(),  # no gravity, no viscosity: the explicit stage adds only the pair force
        options=None,
        info={},
    )


def _pair_acceleration(scene: Scene, p: MPSParams, device) -> np.ndarray:
    """a_i [m/s^2] of the potential alone: u* after one explicit stage from rest, / dt."""
    solver = MPSSolver(scene, p, device=device)
    dt = 1.0e-6
    solver._set_time_step(dt)
    solver.grid.build(solver.positions, solver.search_radius)
    solver._list_neighbors()
    solver._apply_explicit_forces()
    solver.surface_tension.apply()
    return solver.velocities_star.numpy()[:, :2].astype(np.float64) / dt


def test_pair_forces_conserve_momentum_and_angular_momentum(device):
    rng = np.random.default_rng(7)
    # a disordered cluster: a jittered lattice patch, spacings 0.7-1.3 l0
    ix = np.arange(-5, 6) * L0
    xy = np.array([(x, y) for x in ix for y in ix]) + rng.uniform(-0.15, 0.15, (121, 2)) * L0
    p = params()
    a = _pair_acceleration(_free_scene(xy), p, device)
    force = a * RHO * L0**2  # equal masses
    scale = np.abs(force).sum()
    assert scale > 0.0
    assert np.abs(force.sum(axis=0)).max() < 1e-5 * scale
    arm = xy - xy.mean(axis=0)
    torque = (arm[:, 0] * force[:, 1] - arm[:, 1] * force[:, 0]).sum()
    assert abs(torque) < 1e-5 * scale * np.abs(arm).max()


def test_no_net_force_inside_a_perfect_lattice_and_an_inward_pull_at_its_edge(device):
    ix = (np.arange(-10, 10) + 0.5) * L0
    xy = np.array([(x, y) for x in ix for y in ix])
    p = params()
    a = _pair_acceleration(_free_scene(xy), p, device)
    c = potential_coefficient(p)
    pair_max = c * (0.5 * (p.potential_radius - 1.0) * L0) ** 2 / (RHO * L0**2)  # max of (r - l0)(r_e - r)
    deep = np.max(np.abs(xy), axis=1) < 5.0 * L0  # farther than r_e = 4 l0 from every edge
    assert np.abs(a[deep]).max() < 1e-5 * pair_max
    # the middle of the top edge is pulled down (inwards); the sum over a column equals T l0 per unit depth
    top = np.isclose(xy[:, 1], ix[-1]) & (np.abs(xy[:, 0]) < 2.0 * L0)
    assert np.all(a[top, 1] < 0.0)
    column = np.isclose(xy[:, 0], 0.5 * L0) & (xy[:, 1] > 0.0)
    pull = -(a[column, 1] * RHO * L0**2).sum() / L0  # [Pa]: the column's pull per unit length of the edge
    tension = c * cohesive_pressure_per_coefficient(2, p.potential_radius, L0)
    assert pull == pytest.approx(tension, rel=1e-4)  # float32 sums; the lattice sum is exact


def test_walls_attract_with_the_contact_angle_coefficient(device):
    """One fluid particle over a flat wall: its acceleration scales with C_lw, i.e. with (1 + cos theta)."""
    ix = (np.arange(-6, 7)) * L0
    wall = np.array([(x, -(j + 0.5) * L0) for x in ix for j in range(4)])
    xy = np.concatenate([[(0.0, 0.5 * L0 + 0.3 * L0)], wall])
    kinds = np.concatenate([[0], np.full(len(wall), 1)]).astype(np.int8)
    acc = {}
    for theta in (45.0, 90.0):
        acc[theta] = _pair_acceleration(_free_scene(xy, kinds), params(contact_angle=theta), device)[0]
    ratio = (1.0 + math.cos(math.radians(45.0))) / (1.0 + math.cos(math.radians(90.0)))
    assert acc[45.0][1] < 0.0  # pulled to the wall
    assert acc[45.0][1] / acc[90.0][1] == pytest.approx(ratio, rel=1e-5)
    assert abs(acc[45.0][0]) < 1e-5 * abs(acc[45.0][1])  # symmetric wall: no sideways pull


def test_parameters_are_validated_and_the_default_allocates_nothing():
    with pytest.raises(ParameterError, match="surface_tension_model"):
        params(surface_tension_model="csf")
    with pytest.raises(ParameterError, match="potential_radius"):
        params(potential_radius=1.0)
    with pytest.raises(ParameterError, match="potential_radius"):
        params(potential_radius=4.5)  # beyond the list's reach, 4.3 l0 at the defaults
    with pytest.raises(ParameterError, match="outermost_surface_rows"):
        params(outermost_surface_rows=True)
    with pytest.raises(ParameterError, match="interface_shifting"):
        params(interface_shifting=0.01)
    # the model is read only with surface_tension > 0: no stage at sigma = 0, either model
    xy = np.array([(0.0, 0.0), (L0, 0.0)])
    s = MPSSolver(_free_scene(xy), MPSParams(particle_spacing=L0, surface_tension_model="potential"), device="cpu")
    assert s.surface_tension is None and s._potential_tension is None
    s = MPSSolver(_free_scene(xy), params(), device="cpu")
    assert isinstance(s.surface_tension, PotentialTensionStage) and s.surface_pressure is None
