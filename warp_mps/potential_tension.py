"""Surface tension by an inter-particle potential (issue 9, items 2, 3 and 5; MPSParams.surface_tension_model =
"potential"): the model of Kondo, Koshizuka & Takimoto (2007, "Surface tension model using inter-particle potential
force in moving particle semi-implicit method", Trans. JSCES 2007.20070021), kernels.potential_tension.

A pairwise force F_ij = C (r - r_0)(r_e - r) e_ij in the explicit stage (r_0 = l0 in the source; 2.2 l0 by default
here, MPSParams.potential_zero), C set from sigma by the surface energy of a cut perfect lattice
(potential_coefficient, computed here from the lattice as params.lattice_constants computes n0),
C_lw = C (1 + cos theta) / 2 at the walls (Young-Dupre). The free-surface rows of eq. 10 keep P = 0 (or a bubble's
p_b): the capillary pressure is carried by the pressure field that eq. 10 builds against the pull of the surface
layer. docs/boiling.md, "Inter-particle potential".

Calibration (MPSParams.potential_calibration). Kondo et al. set C so that the surface *energy* of the cut lattice is
sigma ("energy", the default). The Laplace jump of a drop at rest is set by the surface *stress*, the mechanical
tension (Kirkwood-Buff): by the virial theorem the total stress of a free body at rest integrates to zero, so the
interior's mean normal stress times the area balances the line integral of the surface stress, dP = <gamma> / R.
For a fluid whose molecules rearrange freely the two are equal; for particles held in a lattice-like order they
are not (Shuttleworth 1950, Proc. Phys. Soc. A 63, 444: gamma = sigma + d sigma / d strain): here gamma is 0.720 of
the axis's surface energy along a lattice axis, 1.026 along the diagonal, 0.901 averaged over the orientations a
round drop exposes (surface_stress_per_coefficient, mean_surface_stress_per_coefficient). "stress" sets C so that
this average is sigma (C 1.109x the energy's). The bulk tension T = C cohesive_pressure_per_coefficient scales with C
(cohesive_tension); the tension of the configuration itself, which drifts from the lattice's as the particles
rearrange, is virial_tension. The walls keep C_lw = C (1 + cos theta) / 2: a common factor on every pair force
leaves the shape at rest (and so the contact angle) unchanged, only the ratio C_lw / C sets it. Measured at water's
viscosity (docs/boiling.md): "stress" reads the jump within 5 % once, at R/l0 = 32 with 1e-5 s steps (0.91 with
8e-6 s, 1.08 at 24, 1.16 at 16; T, 13-28 sigma/R there, is known to ~1 %), and the 45 deg contact angle's area
measure 5-7.5 deg off; "energy" stays the default.

One launch per step on device arrays, graph-safe.
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp

from .kernels import potential_tension as KP
from .params import lattice_offsets

__all__ = [
    "PotentialTensionStage",
    "lattice_offsets",
    "potential_energy",
    "potential_coefficient",
    "wall_coefficient",
    "pair_force",
    "balanced_zero",
    "lattice_stiffness",
    "surface_energy_per_coefficient",
    "surface_stress_per_coefficient",
    "mean_surface_stress_per_coefficient",
    "cohesive_tension",
    "virial_tension",
    "cohesive_pressure_per_coefficient",
]


def potential_energy(r, zero: float, radius: float):
    """Kondo et al.'s pair binding energy P(r) / C = (1/3)(r - 3/2 r_0 + 1/2 r_e)(r - r_e)^2 for r < r_e, else 0
    [m^3], r_0 = `zero` (l0 in their model); numpy, elementwise. -d/dr of it is the kernel's force
    (r - r_0)(r_e - r)."""
    r = np.asarray(r, dtype=np.float64)
    e = (r - 1.5 * zero + 0.5 * radius) * (r - radius) ** 2 / 3.0
    return np.where(r < radius, e, 0.0)


def pair_force(r, zero: float, radius: float):
    """(r - r_0)(r_e - r) for r < r_e, else 0 [m^2]: the kernel's F_ij / C (kernels.potential_tension.potential_force);
    numpy, elementwise."""
    r = np.asarray(r, dtype=np.float64)
    return np.where(r < radius, (r - zero) * (radius - r), 0.0)


def balanced_zero(dim: int, radius_ratio: float) -> float:
    """r_0 / l0 at which a perfect lattice's virial sum_v (|v| - r_0)(r_e - |v|) |v| vanishes: with the force's zero
    there the lattice is in equilibrium under the potential alone (no bulk stress). Not a run option: tried with the
    P = 0 surface rows of eq. 11, the surface layer is pushed out and the drop expands (docs/boiling.md)."""
    v = lattice_offsets(dim, radius_ratio, 1.0)
    r = np.linalg.norm(v, axis=1)
    return float((r * r * (radius_ratio - r)).sum() / (r * (radius_ratio - r)).sum())


def lattice_stiffness(wavevector, radius_ratio: float, zero: float = 1.0) -> np.ndarray:
    """The 2x2 dynamical matrix D(k) / C [l0 units] of the square lattice of unit spacing under the pair force
    C (r - r_0)(r_e - r) alone: m omega^2 a = D(k) a for a plane wave u = a exp(i k.x). Linearising the force on
    i from j, d F / d u_j = C [f'(r) e e^T + f(r)/r (I - e e^T)], and summing over the offsets v:
    D(k) = sum_v [f' e e^T + f/r (I - e e^T)] (1 - cos k.v). A negative eigenvalue is a mode that grows at
    sqrt(-lambda C l0 / m) without pressure or viscosity (the attractive pairs beyond (r_e + r_0) / 2 soften)."""
    v = lattice_offsets(2, radius_ratio, 1.0)
    r = np.linalg.norm(v, axis=1)
    e = v / r[:, None]
    f = pair_force(r, zero, radius_ratio)
    fp = radius_ratio + zero - 2.0 * r
    ee = np.einsum("mi,mj->mij", e, e)
    k = (fp[:, None, None] * ee + (f / r)[:, None, None] * (np.eye(2)[None] - ee)).astype(np.float64)
    return (k * (1.0 - np.cos(v @ np.asarray(wavevector, dtype=np.float64)))[:, None, None]).sum(axis=0)


def _unit_normal(dim: int, normal) -> np.ndarray:
    """The cut's unit normal: `normal` normalised, or the last lattice axis if None."""
    if normal is None:
        n = np.zeros(dim)
        n[-1] = 1.0
        return n
    n = np.asarray(normal, dtype=np.float64)[:dim]
    return n / np.linalg.norm(n)


def surface_energy_per_coefficient(
    dim: int, radius_ratio: float, spacing: float, normal=None, zero: float | None = None
) -> float:
    """sigma / C of a perfect lattice cut along the plane of unit `normal` (default: a lattice axis) [m^(4-d)].

    Cutting the lattice makes two surfaces; the pairs that cross the cut lose their binding energy P(r). Per unit
    area, |v.n| / l0^d pairs of offset v cross, so 2 sigma = (1/2) sum_v P(|v|) |v.n| / l0^d (each pair counted
    once, the sum running over v and -v): sigma = C sum_v P(|v|)/C |v.n| / (4 l0^d)."""
    v = lattice_offsets(dim, radius_ratio, spacing)
    n = _unit_normal(dim, normal)
    r = np.linalg.norm(v, axis=1)
    e = potential_energy(r, spacing if zero is None else zero, radius_ratio * spacing)
    return float((e * np.abs(v @ n)).sum() / (4.0 * spacing**dim))


def surface_stress_per_coefficient(
    dim: int, radius_ratio: float, spacing: float, normal=None, zero: float | None = None
) -> float:
    """gamma / C: the Kirkwood-Buff surface stress of a perfect lattice cut along the plane of unit `normal` (default
    a lattice axis) [m^(4-d)], the mechanical tension of the cut surface (the excess of the tangential over the normal
    stress, integrated across it; Kirkwood & Buff 1949, Irving & Kirkwood 1950).

    The pair stress of a lattice region is S = (1/A) sum_pairs C f(r) v v^T / r (tension > 0, f = (r - r_0)(r_e - r)),
    isotropic in the bulk. Cutting removes the pairs that cross the plane, |v.n| / l0^d of offset v per unit area, each
    of which the half-sums of the particles left had counted with weight 1/2: gamma = -(C / (4 l0^d)) sum_v |v.n|
    f(|v|) (|v_t|^2 / (d - 1) - (v.n)^2) / |v| (v_t the tangential part: in 3D the mean of the two tangential
    stresses). For a fluid (pairs free to rearrange) gamma equals the surface energy; for particles held in a lattice
    it need not (Shuttleworth 1950): 0.720 of surface_energy_per_coefficient along an axis at the defaults,
    1.037 of it along the diagonal (the energy is nearly isotropic, the stress is not)."""
    v, r, f = _lattice_pair_forces(dim, radius_ratio, spacing, zero)
    return _cut_stress(v, r, f, _unit_normal(dim, normal), dim, spacing)


def _lattice_pair_forces(dim: int, radius_ratio: float, spacing: float, zero: float | None):
    """(offsets v, |v|, pair_force f(|v|) per unit C) of the perfect lattice within r_e = radius_ratio spacing."""
    v = lattice_offsets(dim, radius_ratio, spacing)
    r = np.linalg.norm(v, axis=1)
    return v, r, pair_force(r, spacing if zero is None else zero, radius_ratio * spacing)


def _cut_stress(v, r, f, n, dim: int, spacing: float) -> float:
    """surface_stress_per_coefficient's sum for the unit normal n, over the lattice pairs (v, r, f)."""
    vn = v @ n
    tangential = (r * r - vn * vn) / (dim - 1)
    return float(-(np.abs(vn) * f * (tangential - vn * vn) / r).sum() / (4.0 * spacing**dim))


def mean_surface_stress_per_coefficient(
    radius_ratio: float, spacing: float, zero: float | None = None, samples: int = 2048
) -> float:
    """<gamma> / C [m^2]: surface_stress_per_coefficient of the square lattice averaged over the cut's orientation
    (2D), the tension that a round drop's Laplace jump follows. By the virial theorem a body at rest with a free
    boundary has zero total stress, int sigma dA = 0; its trace splits into the interior's mean normal stress,
    -2 dP pi R^2, and the surface's line tension, the integral of gamma(theta) ds = 2 pi R <gamma>: dP = <gamma> / R
    (up to O(l0 / R)). The average runs over theta in [0, pi/4] (the lattice's symmetry), midpoint rule of `samples`
    points (gamma(theta) has kinks where a lattice offset lies in the cut, so the rule is second order: 1e-8
    relative at 2048). 0.901 of the axis's surface energy at the defaults (r_e = 4 l0, r_0 = 2.2 l0)."""
    theta = (np.arange(samples) + 0.5) * (0.25 * math.pi / samples)
    v, r, f = _lattice_pair_forces(2, radius_ratio, spacing, zero)  # once, not per orientation
    return float(
        np.mean([_cut_stress(v, r, f, _unit_normal(2, (math.sin(t), math.cos(t))), 2, spacing) for t in theta])
    )


def cohesive_pressure_per_coefficient(
    dim: int, radius_ratio: float, spacing: float, zero: float | None = None
) -> float:
    """T / C [m^(3-d)]: the pull per unit area that the pairs across a plane of a perfect lattice exert on each other
    (the Irving-Kirkwood normal stress of the potential, along a lattice axis), sum_v f(|v|) (v.n)^2 / |v| / (2 l0^d),
    f = (r - r_0)(r_e - r) (r_0 = `zero`, default l0). Under a flat free surface eq. 10's pressure must carry it (the
    surface layer is pulled in by T): the interior pressure of a flat layer, from which a drop's Laplace jump
    sigma / R is measured."""
    v = lattice_offsets(dim, radius_ratio, spacing)
    r = np.linalg.norm(v, axis=1)
    f = pair_force(r, spacing if zero is None else zero, radius_ratio * spacing)
    return float((f * v[:, -1] ** 2 / r).sum() / (2.0 * spacing**dim))


def potential_coefficient(params) -> float:
    """C of the fluid-fluid pairs [N/m^3 in 2D, N/m^2 in 3D]: sigma over the lattice's surface energy per unit C
    (params.potential_calibration = "energy": surface_energy_per_coefficient along a lattice axis, Kondo et al.) or
    over its orientation-averaged surface stress ("stress": mean_surface_stress_per_coefficient, 2D only); r_e =
    potential_radius l0, r_0 = potential_zero l0. With the curvature model, the potential's share of sigma
    (params.potential_share) only."""
    l0 = params.particle_spacing
    zero = params.potential_zero * l0
    sigma = params.surface_tension
    if params.surface_tension_model == "curvature":  # the hybrid: the potential carries potential_share of sigma
        sigma *= params.potential_share
    if params.potential_calibration == "stress":
        if params.dim != 2:
            raise ValueError('potential_calibration = "stress" is computed for 2D lattices only')
        return sigma / mean_surface_stress_per_coefficient(params.potential_radius, l0, zero=zero)
    return sigma / surface_energy_per_coefficient(params.dim, params.potential_radius, l0, zero=zero)


def cohesive_tension(params) -> float:
    """T [Pa]: the bulk's cohesive tension C cohesive_pressure_per_coefficient for the run's C (either calibration),
    the interior pressure of a flat layer at rest, from which a drop's Laplace jump is measured."""
    l0 = params.particle_spacing
    return potential_coefficient(params) * cohesive_pressure_per_coefficient(
        params.dim, params.potential_radius, l0, zero=params.potential_zero * l0
    )


def virial_tension(positions, kinds, params, which=None) -> np.ndarray:
    """The pair tension of the actual configuration, T_i = C sum_j f(r_ij) r_ij / (2 d l0^d) [Pa] (the isotropic
    part of the pair stress, each particle of volume l0^d, half of each pair's virial to each; fluid neighbours j),
    at the particles `which` (bool mask or indices; all fluid when None); host-side (scipy cKDTree), for tools and
    tests. On a perfect lattice it is cohesive_tension; in a drop whose particles rearranged it is the tension the
    interior's eq. 10 pressure actually carries."""
    from scipy.spatial import cKDTree

    l0 = params.particle_spacing
    x = np.asarray(positions, dtype=np.float64)[:, : params.dim]
    fluid = np.asarray(kinds) == 0
    if which is None:
        idx = np.flatnonzero(fluid)
    else:
        which = np.asarray(which)
        idx = np.flatnonzero(which) if which.dtype == bool else which.astype(np.int64)
    xf = x[fluid]
    radius = params.potential_radius * l0
    zero = params.potential_zero * l0
    c = potential_coefficient(params)
    out = np.empty(len(idx))
    for k, near in enumerate(cKDTree(xf).query_ball_point(x[idx], radius)):
        d = np.linalg.norm(xf[near] - x[idx[k]], axis=1)
        d = d[d > 0.0]
        out[k] = c * (pair_force(d, zero, radius) * d).sum() / (2.0 * params.dim * l0**params.dim)
    return out


def wall_coefficient(params, contact_angle: float | None = None) -> float:
    """C_lw = C (1 + cos theta) / 2 (Young-Dupre: the fluid-wall work of adhesion sigma (1 + cos theta) against the
    fluid's work of cohesion 2 sigma, on the same lattice); theta = params.contact_angle unless given [deg]."""
    theta = params.contact_angle if contact_angle is None else contact_angle
    return potential_coefficient(params) * 0.5 * (1.0 + math.cos(math.radians(theta)))


class PotentialTensionStage:
    """The pair force of Kondo et al. 2007 into u*, r* after the explicit stage (MPSSolver, surface_tension_model =
    "potential"). The walls of Scene.contact_walls take the contact angle's C_lw, the others the 90 deg value C / 2."""

    def __init__(self, solver):
        from .surface_tension import contact_wall_mask

        self.solver = solver
        p = solver.params
        mass = p.density * p.particle_spacing**p.dim  # [kg] (2D: per unit depth)
        self.coefficient = potential_coefficient(p)
        """C [N/m^3] (2D) of the fluid-fluid pairs."""
        self._fluid = self.coefficient / mass
        self._wall = wall_coefficient(p) / mass
        self._other_wall = wall_coefficient(p, 90.0) / mass
        self.contact_walls = contact_wall_mask(solver.scene, solver.particle_count, device=solver.device)
        self._diagnostics = None  # outermost flags and normals of interface(), allocated at first use

    def apply(self) -> None:
        s, p = self.solver, self.solver.params
        wp.launch(
            KP.apply_potential_tension,
            dim=s.particle_count,
            inputs=[
                s.positions,
                s.kinds,
                self.contact_walls,
                s.neighbors,
                s.neighbor_counts,
                p.potential_zero * p.particle_spacing,
                p.potential_radius * p.particle_spacing,
                self._fluid,
                self._wall,
                self._other_wall,
                s._time_step,
            ],
            outputs=[s.positions_star, s.velocities_star],
            device=s.device,
        )

    def detect_interface(self) -> None:
        """Nothing: the potential needs no interface detection (the solver calls this for either model)."""

    def _diagnostic_arrays(self):
        s = self.solver
        if self._diagnostics is None:
            n = s.particle_count
            self._diagnostics = (
                wp.zeros(n, dtype=wp.uint8, device=s.device),
                wp.zeros(n, dtype=wp.vec3, device=s.device),
            )
        return self._diagnostics

    def interface(self) -> tuple[wp.array, wp.array]:
        """(outermost, normals) of the current particles for diagnostics (the cone test and colour normals of
        kernels.surface_tension, at r^{n+1} with the last step's lists and eq. 11 flags); not used by the model."""
        from .surface_tension import launch_interface_detection, surface_tension_constants

        s = self.solver
        outermost, normals = self._diagnostic_arrays()
        launch_interface_detection(
            surface_tension_constants(s.params),
            s.positions,
            s.kinds,
            s.free_surface,
            s.neighbors,
            s.neighbor_counts,
            normals,
            outermost,
            device=s.device,
        )
        return outermost, normals

    @property
    def outermost(self) -> wp.array:
        """The outermost flags of interface() (diagnostics; runs the detection)."""
        return self.interface()[0]

    @property
    def normals(self) -> wp.array:
        """The colour normals of interface() (diagnostics; runs the detection)."""
        return self.interface()[1]
