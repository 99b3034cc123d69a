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
* Surface stress (potential_calibration = "stress"): the Irving-Kirkwood stress of a slab of the lattice, periodic
  along its surfaces, summed pair by pair, gamma = (1 / 2L) sum_pairs C f (d_t^2 - d_n^2) / r over both surfaces
  (the bulk's stress is isotropic, so only the surfaces contribute); the orientation average against scipy's
  adaptive quadrature of the same function.

Tolerances:
* Lattice sums in float64 against float64 pair counts: 1e-12 relative (round-off of ~1e3 terms).
* The orientation average (midpoint rule of 2048 points on a function with kinks, second order) against quad:
  1e-7 relative (the rule's own error is 1e-8).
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
    cohesive_tension,
    lattice_stiffness,
    mean_surface_stress_per_coefficient,
    pair_force,
    potential_coefficient,
    potential_energy,
    surface_energy_per_coefficient,
    surface_stress_per_coefficient,
    virial_tension,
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


def cut_energy(c_bottom_pair: float, zero: float, radius: float, rows: int = 8, columns: int = 12) -> float:
    """Energy per unit length [J/m^2 per unit depth] to separate the half-plane y > 0 of a 2D lattice (cell centres
    at (k + 1/2) l0) from y < 0, counted pair by pair: a block of `columns` x `rows` above, its periodic images
    along x, the same below; c_bottom_pair is the coefficient of the pairs across the cut (C, or C_lw for a wall),
    zero the force's zero r_0 [m]."""
    ix = (np.arange(columns) + 0.5) * L0
    top = np.array([(x, (j + 0.5) * L0) for x in ix for j in range(rows)])
    bottom = np.array([(x, -(j + 0.5) * L0) for x in ix for j in range(rows)])
    period = columns * L0
    energy = 0.0
    for shift in range(-2, 3):  # images along x: radius < 2 periods
        d = top[:, None, :] - (bottom[None, :, :] + np.array([shift * period, 0.0]))
        r = np.hypot(d[..., 0], d[..., 1]).ravel()
        energy += c_bottom_pair * potential_energy(r, zero, radius).sum()
    assert rows * L0 > radius  # the block is deeper than the potential's reach: nothing is cut off
    return energy / period


@pytest.mark.parametrize("radius_ratio, zero", [(2.1, 1.0), (3.1, 1.0), (4.0, 1.0), (4.0, 2.2)])
def test_coefficient_gives_sigma_as_the_surface_energy_of_a_cut_lattice(radius_ratio, zero):
    p = params(potential_radius=radius_ratio, potential_zero=zero)
    c = potential_coefficient(p)
    w = cut_energy(c, zero * L0, radius_ratio * L0)  # = 2 sigma: two surfaces
    assert w / 2.0 == pytest.approx(SIGMA, rel=1e-12)
    # C scales as sigma / l0^2 (2D): the same lattice sum in l0 units
    p2 = p.replace(particle_spacing=2.0 * L0, surface_tension=2.0 * SIGMA)
    assert potential_coefficient(p2) == pytest.approx(c / 2.0, rel=1e-12)


@pytest.mark.parametrize("theta", [30.0, 45.0, 90.0, 135.0])
def test_wall_coefficient_gives_the_young_dupre_work_of_adhesion(theta):
    p = params(contact_angle=theta)
    work = cut_energy(wall_coefficient(p), p.potential_zero * L0, p.potential_radius * L0)
    assert work == pytest.approx(SIGMA * (1.0 + math.cos(math.radians(theta))), rel=1e-12)


def slab_surface_stress(normal, radius: float, zero: float, depth: float = 12.0, periods: int = 6) -> float:
    """gamma / C [l0^2] of the unit square lattice (cells (i + 1/2, j + 1/2)) cut along the lattice plane of integer
    `normal` (a, b): the pairs of the slab 0 < x.n < depth, periodic along the tangent t (period periods sqrt(a^2 +
    b^2), a lattice vector), each counted once: (1 / 2L) sum f (d.t^2 - d.n^2) / r, two surfaces."""
    n = np.asarray(normal, dtype=np.float64)
    n /= np.linalg.norm(n)
    t = np.array([-n[1], n[0]])
    length = periods * math.hypot(*normal)
    m = int(depth + length) + 8
    g = np.array([(i + 0.5, j + 0.5) for i in range(-m, m) for j in range(-m, m)])
    s, u = g @ n, g @ t
    eps = 1e-9  # lattice points lie exactly on the slab's bounding lines: keep one copy of each
    pts = g[(s > eps) & (s < depth - eps) & (u > -eps) & (u < length - eps)]
    total = 0.0
    for shift in range(-3, 4):  # images along t: radius < 3 periods
        d = pts[None, :, :] + shift * length * t - pts[:, None, :]
        r = np.hypot(d[..., 0], d[..., 1])
        ok = r > eps
        rs = np.where(ok, r, 1.0)
        total += 0.5 * np.where(ok, pair_force(rs, zero, radius) * ((d @ t) ** 2 - (d @ n) ** 2) / rs, 0.0).sum()
    assert depth > 2.0 * radius  # a bulk between the two surfaces
    return total / (2.0 * length)


@pytest.mark.parametrize("radius_ratio, zero", [(4.0, 2.2), (3.1, 1.0)])
def test_surface_stress_is_the_kirkwood_buff_stress_of_a_cut_lattice(radius_ratio, zero):
    for normal in [(0, 1), (1, 1), (1, 2)]:
        reference = slab_surface_stress(normal, radius_ratio, zero)
        got = surface_stress_per_coefficient(2, radius_ratio, 1.0, normal=normal, zero=zero)
        assert got == pytest.approx(reference, rel=1e-12), normal
    # the stress is not the energy (Shuttleworth): 0.720 of it along the axis at the defaults, docs/boiling.md
    if (radius_ratio, zero) == (4.0, 2.2):
        energy = surface_energy_per_coefficient(2, 4.0, 1.0, zero=2.2)
        assert surface_stress_per_coefficient(2, 4.0, 1.0, zero=2.2) / energy == pytest.approx(0.7201, abs=1e-4)


def test_stress_calibration_makes_the_mean_surface_stress_sigma():
    """potential_calibration = "stress": C times the orientation-averaged surface stress (scipy's quad over the cut's
    angle, an independent integrator) is sigma; T and the walls' C_lw scale with C, and the energy calibration
    is Kondo's (the axis's surface energy is sigma)."""
    from scipy.integrate import quad

    p_energy, p_stress = params(), params(potential_calibration="stress")
    c = potential_coefficient(p_stress)
    zero, radius = p_stress.potential_zero * L0, p_stress.potential_radius

    def gamma(theta):
        return surface_stress_per_coefficient(2, radius, L0, normal=(math.sin(theta), math.cos(theta)), zero=zero)

    kinks = [math.atan2(a, b) for a in range(0, 5) for b in range(1, 5) if 0.0 < math.atan2(a, b) < math.pi / 4]
    mean = quad(gamma, 0.0, math.pi / 4, points=sorted(set(kinks)), limit=200, epsabs=0.0, epsrel=1e-11)[0]
    mean /= math.pi / 4
    assert c * mean == pytest.approx(SIGMA, rel=1e-7)
    assert mean_surface_stress_per_coefficient(radius, L0, zero=zero) == pytest.approx(mean, rel=1e-7)
    c_energy = potential_coefficient(p_energy)
    assert c_energy * surface_energy_per_coefficient(2, radius, L0, zero=zero) == pytest.approx(SIGMA, rel=1e-12)
    assert c / c_energy == pytest.approx(1.1094, abs=1e-4)  # docs/boiling.md
    assert cohesive_tension(p_stress) / cohesive_tension(p_energy) == pytest.approx(c / c_energy, rel=1e-12)
    assert wall_coefficient(p_stress) / c == pytest.approx(wall_coefficient(p_energy) / c_energy, rel=1e-12)
    with pytest.raises(ParameterError, match="potential_calibration"):
        params(potential_calibration="surface")


def test_virial_tension_of_a_perfect_lattice_is_the_cohesive_tension():
    """virial_tension (the T the tools read from the particles) on the interior of a lattice patch, float64."""
    ix = (np.arange(-8, 8) + 0.5) * L0
    xy = np.array([(x, y) for x in ix for y in ix])
    x = np.zeros((len(xy), 3))
    x[:, :2] = xy
    deep = np.max(np.abs(xy), axis=1) < 3.0 * L0  # farther than r_e from every edge
    for cal in ("energy", "stress"):
        p = params(potential_calibration=cal)
        t = virial_tension(x, np.zeros(len(x), np.int8), p, deep)
        assert np.allclose(t, cohesive_tension(p), rtol=1e-12, atol=0.0)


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


def test_no_net_force_inside_a_perfect_lattice_and_the_tension_at_its_edge(device):
    ix = (np.arange(-10, 10) + 0.5) * L0
    xy = np.array([(x, y) for x in ix for y in ix])
    p = params()
    a = _pair_acceleration(_free_scene(xy), p, device)
    c = potential_coefficient(p)
    pair_max = c * (0.5 * (p.potential_radius - p.potential_zero) * L0) ** 2 / (RHO * L0**2)  # max of f(r)
    deep = np.max(np.abs(xy), axis=1) < 5.0 * L0  # farther than r_e = 4 l0 from every edge
    assert np.abs(a[deep]).max() < 1e-5 * pair_max
    # a column under the top edge is pulled in as a whole by the tension T (per unit length of edge); with r_0 > l0
    # its outermost particle alone is pushed out, the deeper ones pulled in
    column = np.isclose(xy[:, 0], 0.5 * L0) & (xy[:, 1] > 0.0)
    pull = -(a[column, 1] * RHO * L0**2).sum() / L0  # [Pa]: the column's pull per unit length of the edge
    tension = c * cohesive_pressure_per_coefficient(2, p.potential_radius, L0, zero=p.potential_zero * L0)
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
    with pytest.raises(ParameterError, match="potential_zero"):
        params(potential_zero=4.0)  # at r_e: no attraction left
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


def test_default_potential_has_no_unstable_lattice_mode_and_kondos_has():
    """The choice of r_e = 4 l0, r_0 = 2.2 l0 (MPSParams): the dynamical matrix of the square lattice under the
    potential alone is positive semi-definite over the Brillouin zone; with r_0 = l0 (Kondo et al.) it has negative
    eigenvalues (clumping modes that a Dirichlet surface row does not resist; docs/boiling.md). Grid of 31 x 31
    wavevectors; the smallest eigenvalue is 0.09 C l0 at the default, -16 C l0 with r_0 = l0 (bound: 0)."""
    ks = np.linspace(-math.pi, math.pi, 31)
    p = MPSParams()

    def smallest(radius, zero):
        return min(np.linalg.eigvalsh(lattice_stiffness((kx, ky), radius, zero))[0] for kx in ks for ky in ks)

    assert smallest(p.potential_radius, p.potential_zero) > -1e-9  # round-off of the k = 0 row
    assert smallest(p.potential_radius, 1.0) < -1.0


def _drop_run(
    resolution: float, end_time: float, device, radius: float = 1.0e-3, calibration: str = "energy", share: float = 0.0
) -> dict:
    """The Laplace drop (R = 1 mm unless given, water at 100 C with its own viscosity, zero gravity) under the
    potential (or, with share > 0, the curvature model with that potential_share of sigma in it), steps of 1e-5 s
    (0.4 of the capillary limit at l0 = 62.5 um; an adaptive step moves eq. 10's density-source pressure, ~1/dt^2,
    by +-70 % of sigma/R each time the step changes); frames every 1 ms, averages over t >= 5 ms."""
    from warp_mps.surface_tension import static_drop

    p = MPSParams(
        particle_spacing=radius / resolution,
        density=RHO,
        kinematic_viscosity=2.94e-7,
        surface_tension=SIGMA,
        surface_tension_model="curvature" if share > 0.0 else "potential",
        potential_share=share,
        potential_calibration=calibration,
        fixed_time_step=1.0e-5,
    )
    solver = MPSSolver(static_drop(p, radius), p, device=device)
    pressures, scatter = [], []
    for k in range(1, int(round(end_time / 1.0e-3)) + 1):
        solver.advance_to(k * 1.0e-3)
        snap = solver.snapshot()
        x = snap["positions"][:, :2].astype(np.float64)
        r = np.linalg.norm(x - x.mean(axis=0), axis=1)
        outer = solver.surface_tension.outermost.numpy().astype(bool)
        scatter.append(r[outer].std() / r[outer].mean())
        if solver.time >= 5.0e-3 - 1e-12:
            inner = ~snap["free_surface"].astype(bool) & (r < 0.5 * radius)
            pressures.append(float(snap["pressure"][inner].mean()))
    from scipy.spatial import cKDTree

    counts = np.array([len(c) for c in cKDTree(x).query_ball_point(x, 2.1 * p.particle_spacing)]) - 1
    tension = cohesive_tension(p)
    return {
        "jump": (np.mean(pressures) - tension) / (SIGMA / radius),
        "scatter": max(scatter),
        "strays": int((counts < 3).sum()),
    }


def check_drop(out: dict, scatter: float) -> None:
    """A circle at rest is the exact solution: no particle leaves the drop (each keeps >= 3 fluid neighbours within
    2.1 l0), the outermost radii scatter by less than `scatter`; the interior pressure is the flat surface's cohesive
    tension T plus a jump between 0 and sigma/R (+5 %): the model's own jump is 0.81 sigma/R at R/l0 = 16
    (docs/boiling.md: the lattice's surface stress is not its surface energy), short of the issue's 5 %, which this
    does not claim."""
    assert out["strays"] == 0
    assert out["scatter"] < scatter
    assert 0.0 < out["jump"] < 1.05


def test_laplace_drop_at_water_viscosity_holds_together_with_the_cohesive_pressure(device):
    """10 ms (2.5 capillary times); scatter below 0.03: the starting lattice disc's 0.016 at R/l0 = 16 and as much
    again for the particles' rearrangement (0.020 measured)."""
    check_drop(_drop_run(16.0, 0.01, device), scatter=0.03)


@pytest.mark.slow
def test_laplace_drop_at_water_viscosity_for_100_ms(device):
    """The long run of docs/boiling.md (57 s on a CPU): 100 ms, 25 capillary times. Scatter below 0.1: an m = 2
    deformation r = R + a cos 2 theta reads a / (R sqrt 2), so a < 0.14 R (measured up to 0.058 at 83 ms); the drops
    that broke up read 0.15-0.53."""
    check_drop(_drop_run(16.0, 0.1, device), scatter=0.1)


@pytest.mark.slow
def test_laplace_jump_with_the_stress_calibration(device):
    """Issue 9, item 2 with potential_calibration = "stress": R = 2 mm, R/l0 = 32 (l0 = 62.5 um), water's own
    viscosity, steps of 1e-5 s, 100 ms (~6 min on a CPU). The jump (P_in - T) / (sigma/R) is read against the
    lattice's T, which the flat layer and the drops' intercepts confirm only to ~1 % (docs/boiling.md): 1 % of T is
    0.28 sigma/R at this size, the 5-100 ms mean's block standard error 0.12; in quadrature 0.30, the tolerance.
    Measured 1.005 here, 0.913 with 8e-6 s steps: the issue's 5 % is not held robustly, and not claimed. The drop
    stays in one piece and round (scatter below 0.05: measured 0.017 at most, the starting disc's 0.008 and its
    rearrangement)."""
    out = _drop_run(32.0, 0.1, device, radius=2.0e-3, calibration="stress")
    assert out["strays"] == 0
    assert out["scatter"] < 0.05
    assert abs(out["jump"] - 1.0) < 0.30


@pytest.mark.slow
def test_the_hybrid_holds_the_laplace_jump_at_water_viscosity(device):
    """Issue 9, item 2 with potential_share = 0.3, the share that holds the stable roof (docs/boiling.md, "A liquid
    layer on vapour"): R/l0 = 16, water's own viscosity, no velocity filter, steps of 1e-5 s, 100 ms (~2 min on a
    CPU). The jump (P_in - T) / (sigma/R), T the lattice's cohesive tension of the potential's share (226 Pa,
    3.8 sigma/R, known to ~1 %: 0.04 sigma/R), within the issue's 5 %. Measured 1.0096 (0.2: 1.0555). Not robust
    to the step: tools/laplace_test.py's adaptive step (at most the capillary limit, 2.5e-5 s) reads 0.945 (0.2: 0.999).
    The curvature model alone breaks up at this viscosity by 27 ms; the drop stays round (scatter below 0.05:
    measured 0.025)."""
    out = _drop_run(16.0, 0.1, device, share=0.3)
    assert out["strays"] == 0
    assert out["scatter"] < 0.05
    assert abs(out["jump"] - 1.0) < 0.05


@pytest.mark.slow
def test_contact_angle_45_at_water_viscosity(device):
    """Issue 9, item 3 with the potential: the 90 deg half-disc of tools/contact_angle.py (R0 = 1 mm, R0/l0 = 12,
    water's own viscosity, zero gravity) relaxes to the cap of the set 45 deg; the cap, area and fit angles, each
    averaged over frames every 1 ms for 20-40 ms, within the issue's 5 deg (measured 43.5 / 41.1 / 42.4 deg; 10 s).
    The contact angle enters only through C_lw = C (1 + cos theta) / 2."""
    import importlib.util
    import pathlib

    spec = importlib.util.spec_from_file_location(
        "contact_angle", pathlib.Path(__file__).parents[1] / "tools" / "contact_angle.py"
    )
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    from warp_mps.surface_tension import sessile_drop

    p = MPSParams(
        particle_spacing=1.0e-3 / 12.0,
        density=RHO,
        kinematic_viscosity=2.94e-7,
        surface_tension=SIGMA,
        contact_angle=45.0,
        clamp_negative_pressure=False,
        surface_tension_model="potential",
        fixed_time_step=1.0e-5,
    )
    solver = MPSSolver(sessile_drop(p, 1.0e-3), p, device=device)
    late = []
    for k in range(1, 41):
        solver.advance_to(k * 1.0e-3)
        if k >= 20:
            late.append(tool.measure(solver))
    for key in ("cap", "area", "fit"):
        assert abs(np.mean([m[key] for m in late]) - 45.0) < 5.0, key
