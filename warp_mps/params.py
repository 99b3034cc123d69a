"""Run parameters (one frozen dataclass, SI units) and the lattice constants derived from them."""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "MPSParams",
    "LatticeConstants",
    "PRESETS",
    "lattice_constants",
    "ParameterError",
    "MAFL_SCHEMES",
    "PRESSURE_SOURCES",
    "PRESSURE_PRECONDITIONERS",
    "SURFACE_TENSION_MODELS",
    "POTENTIAL_CALIBRATIONS",
]


MAFL_SCHEMES = ("upwind", "quick", "quickest")
"""1D schemes of the MAFL local grid (issue 7), in the order of their kernel codes (kernels.mafl)."""


PRESSURE_SOURCES = ("density", "hs", "ecs", "mixed")
"""Values of MPSParams.pressure_source (issue 8)."""


PRESSURE_PRECONDITIONERS = ("jacobi", "multigrid")
"""Values of MPSParams.pressure_preconditioner (issue 5)."""


SURFACE_TENSION_MODELS = ("curvature", "potential")
"""Values of MPSParams.surface_tension_model (issue 9): engineer A's curvature, Kondo et al. 2007's potential."""
POTENTIAL_CALIBRATIONS = ("energy", "stress")
"""Values of MPSParams.potential_calibration (issue 9, item 2): C from the cut lattice's surface energy (Kondo et al.
2007) or from its orientation-averaged surface stress (warp_mps.potential_tension)."""


class ParameterError(ValueError):
    """A parameter or scene option outside its allowed range; the message names field, value and range."""


def _check_range(name: str, value: float, lo: float | None = None, hi: float | None = None, *, open_lo=False):
    if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r}: must be a finite number")
    bad_lo = lo is not None and (value <= lo if open_lo else value < lo)
    bad_hi = hi is not None and value > hi
    if bad_lo or bad_hi:
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        bracket = "(" if open_lo else "["
        raise ParameterError(f"{name} = {value!r}: allowed range is {bracket}{lo_s}, {hi_s}]")


@dataclass(frozen=True, kw_only=True)
class MPSParams:
    """Physical and numerical parameters of one run (SI units).

    Defaults: the paper's operators and constants (r_e = 2.1 l0 / 4.0 l0, beta = 0.97, eqs. 4-11) with
    the stabilisers of the MPS textbook code (minimum-pressure gradient, P >= 0, source relaxation 0.2,
    the collision model). The literal paper scheme is the preset "paper": measured here, it diverges in
    still water and in the dam break within 0.1 s (docs/validation.md).
    """

    dim: int = 2
    """Space dimension d (2 or 3)."""
    particle_spacing: float = 0.0073
    """Initial lattice spacing l0 [m]."""
    density: float = 1000.0
    """Fluid density rho [kg/m^3]."""
    kinematic_viscosity: float = 1.0e-6
    """nu [m^2/s] (water at 20 C)."""
    gravity: float = 9.81
    """Magnitude of gravity [m/s^2], acting along -y."""
    radius_number_density: float = 2.1
    """r_e / l0 of the number density (eq. 5, paper 2.3)."""
    radius_gradient: float = 2.1
    """r_e / l0 of the gradient (eq. 6, paper 2.3)."""
    radius_laplacian: float = 4.0
    """r_e / l0 of the Laplacian (eq. 8), viscosity and pressure Poisson (paper 2.3)."""
    surface_threshold: float = 0.97
    """beta: a particle is on the free surface where n* < beta n0 (eq. 11)."""
    courant: float = 0.1
    """Courant number C: dt = min(time_step_max, C l0 / max |u|). With the relaxed source of eq. 10 the
    dam-break front still moves with dt at C = 0.2 (docs/validation.md): 0.1 is the default."""
    time_step_max: float = 1.0e-3
    """Largest time step [s] (also the first step's, when the fluid is at rest)."""
    fixed_time_step: float = 0.0
    """If > 0, every step uses this dt [s] and the Courant rule is off."""
    cg_tolerance: float = 1.0e-6
    """Relative residual ||b - A P|| / ||b|| at which the pressure CG stops."""
    cg_max_iterations: int = 2000
    """Iteration cap of the pressure CG."""
    cg_check_every: int = 8
    """CG iterations launched between host reads of the convergence flag."""
    cg_graph: str = "auto"
    """How the CG iterations are driven (warp_mps.pcg): "none", "batch" (a captured graph of cg_check_every
    iterations), "while" (the whole loop on the device, one host read per solve; on CUDA with Warp 1.19 the
    dot products allocate inside the conditional body, so it falls back to "batch"), or "auto" = "batch"."""
    cg_precision: str = "float32"
    """Precision of the CG vectors, dots and scalars: "float32", or "float64" (the float32 matrix entries are
    cast to float64 in the mat-vec): lifts the float32 floor of the true residual (~2e-5) for tolerances
    below it. The particle state stays float32 (positions relative to a local origin, MPSSolver.origin)."""
    stage_graphs: bool = True
    """Capture the fixed-shape stages before and after the pressure solve (neighbour list to assembly;
    pressure store, correction and health reduction) once as two graphs and replay them every step (CPU and
    CUDA); False launches each kernel from Python. Bit-identical either way."""
    cg_fail_on_cap: bool = False
    """True: a CG stopped by the cap (not the tolerance) is an error; False: it is counted in the step stats."""
    relaxation: float = 0.2
    """Multiplier of the source term of eq. 10 (paper: 1; the MPS textbook code: 0.2)."""
    compressibility: float = 0.0
    """Artificial compressibility [1/Pa] added to the diagonal of eq. 10 (0 = paper; textbook 0.45e-9)."""
    minimum_pressure_gradient: bool = True
    """Replace P_i by the neighbourhood minimum in eq. 6, so every pair repels (Koshizuka & Oka 1996;
    the MPS textbook code); False: eq. 6 with P_i as this paper writes it."""
    clamp_negative_pressure: bool = True
    """Set negative pressures to 0 after the solve (MPS textbook code; not in the paper)."""
    collision: bool = True
    """Apply the short-range collision model after the explicit stage (MPS textbook code; not in the paper)."""
    collision_distance: float = 0.5
    """Collision distance / l0 (textbook: 0.5)."""
    restitution: float = 0.2
    """Coefficient of restitution e of the collision model (textbook: 0.2)."""
    neighbor_skin: float = 0.5
    """Extra search radius / l0 of the per-step neighbour list, covering the motion r -> r* of one step."""
    neighbor_capacity_factor: float = 1.6
    """Neighbour-list slots per particle, as a multiple of the count on a perfect lattice."""
    max_speed: float = 100.0
    """Fluid speed [m/s] above which the run is stopped as diverged."""

    # -- issue 7: energy equation (eq. 3) and MPS-MAFL (paper section 3); used only by scenes that declare
    # 'temperature' or a relocation policy (warp_mps.thermal, warp_mps.mafl) -----------------------------
    thermal_conductivity: float = 0.598
    """k of eq. 3 [W/(m K)] (water at 20 C)."""
    specific_heat: float = 4182.0
    """C_p of eq. 3 [J/(kg K)] (water at 20 C); rho is `density`."""
    heat_source: float = 0.0
    """S of eq. 3: volumetric heat source in the fluid [W/m^3]."""
    thermal_wall: str = "fixed"
    """How a fixed-temperature wall particle enters eq. 8 for a fluid neighbour i: "fixed" (its T_w) or "mirror"
    (2 T_w - T_i, as the paper's no-slip wall mirrors velocity: 5-7x smaller half-space error, docs/mafl.md)."""
    mafl_scheme: str = "quickest"
    """1D scheme on the MAFL local grid (kernels.mafl): "upwind" (first order), "quickest" (QUICK faces with
    Leonard's time-accurate terms, third order) or "quick" (QUICK's steady faces with one explicit Euler step:
    anti-diffusive, -C/2 |u| l0, so unstable for pure convection; kept to show it, docs/mafl.md)."""
    mafl_limiter: bool = True
    """Leonard's ULTIMATE limiter on the QUICK / QUICKEST faces: no new extrema (monotone convection of steps)."""
    mafl_grid_spacing: float = 1.0
    """Spacing of the MAFL local grid / l0 (the grid widens to the relocation distance where that is larger,
    so the Courant number on it stays <= 1)."""
    mafl_interpolation_radius: float = 2.1
    """Radius / l0 of the moving-least-squares fit that gives the values at the local grid points."""
    no_slip_wall: str = "mirror"
    """Wall or dummy velocity seen by the viscosity of a fluid neighbour: "mirror" (2 u_w - u_i, paper 2.5) or
    "linear" (u_w - (d_j / d_i)(u_i - u_w), Morris et al. 1997; needs Scene.wall_depth, e.g. the channel)."""
    relocation_fraction: float = 1.0
    """theta of the "ale" relocation: points go back theta of their Lagrangian displacement (0: Lagrangian,
    1: Eulerian)."""
    # -- issue 8: quiet pressure options (docs/pressure_noise.md, warp_mps.pressure_options). The defaults are
    # the scheme above; each option is opt-in and allocates or launches nothing while at its default.
    pressure_source: str = "density"
    """Source of the pressure Poisson equation: "density" (eq. 10, times `relaxation`), "hs" (the higher-order
    source rho/(n0 dt) Dn/Dt of Khayyer & Gotoh 2009), "ecs" (hs plus the error-compensating terms of Khayyer &
    Gotoh 2011) or "mixed" (velocity divergence plus mixed_source_weight times eq. 10's, Tanaka & Masunaga 2010)."""
    mixed_source_weight: float = 0.01
    """gamma of the "mixed" source: weight of the number-density term (n* - n0)/n0 next to the velocity
    divergence (Tanaka & Masunaga 2010 used gamma << 1; 0 = divergence only)."""
    higher_order_laplacian: bool = False
    """Pressure Poisson equation with the higher-order Laplacian of Khayyer & Gotoh 2010 (weight r_e / r^3,
    2D only) instead of eq. 8's."""
    cmps_gradient: bool = False
    """The antisymmetric, momentum-conserving pressure gradient of CMPS (Khayyer & Gotoh 2008) instead of eq. 6;
    with minimum_pressure_gradient it subtracts the neighbourhood minima of both particles."""
    particle_shifting: float = 0.0
    """A of the particle shift dr_i = -A l0^2 grad(n)_i / n0 after each step (Fickian shifting of Lind et al.
    2012 on the number density, |dr| <= 0.2 l0, free-surface particles not shifted); 0 = off."""
    velocity_filter: float = 0.0
    """EPS of a grid-scale velocity filter after each correction, u_i += EPS sum_j w (1/S_i + 1/S_j)/2 (u_j - u_i) over
    the fluid neighbours within eq. 5's r_e, S the sum of w (kernels.correction.filter_laplacian; momentum kept
    exactly, surface rows damped as the interior); 0 = off.
    Session 8: the paper's operator pair leaves still water under gravity a column-alternating mode of slightly
    negative gain (growing ~3.7 % a step at relaxation 0.2, tools/projection_gain.py), which no density source
    restores. The filter damps it by ~EPS a step and a smooth flow of wavenumber k by ~EPS (k l0)^2 (an artificial
    viscosity of ~EPS l0^2 / dt at the grid scale).
    Session 9 (docs/stability.md): for still or slow scenes only. It quiets still water (pressure scatter 12.5 -> 2 %)
    but a sloshing wave runs 18-23 % fast with it and the dam break's column drains late; and damping cannot make
    the mode neutral (a creep of 0.1-0.8 % a step remains in the linearised step)."""
    surface_gradient_matrix: bool = False
    """Issue 9, session 11: with bubbles or surface tension, eq. 6 at free-surface particles (with their own P_i)
    through the corrective matrix M_i = d / n0 sum_j w r_ij r_ij^T / |r_ij|^2 (Randles & Libersky 1996; Khayyer &
    Gotoh 2011), exact for a linear P on the one-sided neighbourhood (kernels.correction.correct_particle).
    Eq. 6's sum sees about half of the normal gradient there, which leaves a bubble's roof held by half of rho g.
    Measured (docs/boiling.md, session 11): the static drop at water's viscosity with the filter +1.46 % (+1.67 %
    without), but neither the free rise, the 2D Taylor bubble nor the sessile drop at water's viscosity is rescued;
    in the nucleate boiling scene the bubble grows faster with it (R_eq +27 % at 40 ms on the means of 3 runs each
    way; a 4th run falls inside the range without). Scenes without bubbles or surface tension keep eq. 6 (the
    option has no effect there)."""
    velocity_filter_order: int = 1
    """1: the filter above, u += EPS L u; 2: u -= EPS L (L u), L the same pair operator (a hyperviscosity). Session 9:
    on a still lattice tank (tools/projection_gain.py) order 2 at EPS 0.3 damps the column-alternating mode as order 1
    at 0.3 does, and takes ~10x less of a smooth flow (4e-4 against 5e-3 a step at a wavelength of 32 l0)."""
    # -- issue 9 (engineer A): surface tension and contact angle (warp_mps.surface_tension, kernels.surface_tension).
    # Off at surface_tension = 0: nothing is allocated or launched. 2D only.
    surface_tension: float = 0.0
    """sigma [N/m] of the liquid's free surface (water at 100 C: 0.0589): the Dirichlet value of a free-surface row
    is sigma kappa (Young-Laplace, kappa > 0 where the liquid is convex); 0 = off."""
    contact_angle: float = 90.0
    """Static contact angle theta [deg] at walls, measured in the liquid (kernels.surface_tension: the normal of a
    contact-line particle is set to theta, the wall adhesion of Brackbill et al. 1992); 90 = no contact-angle
    condition (the measured normal is kept)."""
    curvature_fit_radius: float = 4.0
    """Radius / l0 of the colour normal and of the turning-angle fit that gives the curvature."""
    curvature_smoothing_radius: float = 4.0
    """Radius / l0 of the average of the curvature over the surface neighbours (0 = none)."""
    contact_line_band: float = 2.0
    """Height / l0 above the wall surface within which a surface particle takes the contact-angle normal."""
    outermost_surface_rows: bool = False
    """Make the outermost fluid particles (the cone test of kernels.surface_tension) free-surface rows of eq. 10
    too, besides eq. 11's: helps a drop at low viscosity, harms a rising vapour bubble (docs/boiling.md); off."""
    # -- issue 9 (engineer B): vapour bubbles and phase change (docs/boiling.md; warp_mps.phase_change,
    # warp_mps.bubbles); read only by scenes that declare 'phase_change' or 'bubbles' ------------------------
    saturation_temperature: float = 373.15
    """T_sat [K] of the liquid at the ambient pressure: the interface and vapour temperature (water, 1 atm)."""
    latent_heat: float = 2.257e6
    """h_fg [J/kg]: latent heat of evaporation at T_sat (water, 1 atm)."""
    vapour_gas_constant: float = 461.5
    """R_v [J/(kg K)] of the vapour as an ideal gas, p_b = m_v R_v T_sat / V_b (steam)."""
    ambient_pressure: float = 101325.0
    """p_0 [Pa]: absolute pressure over the open free surface, the zero of the (gauge) pressure P."""
    bubble_cell_ratio: float = 0.5
    """Cell size / l0 of the grid on which the bubbles (voids in the liquid) are found (warp_mps.bubbles)."""
    bubble_cover_radius: float = 0.75
    """Radius / l0 around each particle taken as liquid or wall on that grid: more than 1/sqrt(2), the farthest
    a point of a perfect lattice lies from a particle, so the liquid has no holes."""
    bubble_minimum_area: float = 2.0
    """Smallest void [l0^d] that is a bubble; smaller holes (particle disorder) count as liquid."""
    bubble_stiffness: float = 1000.0
    """K [Pa]: bulk modulus the bubbles' breathing sees, p_b = p_h + K (V_eq - V_b) / V_eq, V_eq = m_v R_v T_sat / p_h,
    p_h the hydrostatic pressure at the bubble's centroid (warp_mps.bubbles). The vapour's own, p_b ~ 1e5 Pa, makes
    an explicitly coupled breathing mode too stiff for the step; the equilibrium volume is the ideal gas's."""
    # -- issue 9 (engineer C): the nucleate boiling scene (warp_mps.boiling, docs/boiling.md). Read only with
    # 'phase_change'; the default (0) is engineer B's interface rule.
    interface_release_time: float = 0.0
    """tau [s]: an interface particle gives up its excess over T_sat as latent heat at the rate rho C_p l0^d
    (T_i - T_sat) / tau, i.e. a fraction min(1, dt / tau) per step (kernels.phase_change); 0 = all at once, the
    particle held at T_sat (engineer B's rule). tau = l0^2 / (2 alpha) is the conduction across the half spacing
    between a particle's centre and the interface (flux 2 k (T_i - T_sat) / l0 per interface length l0)."""
    interface_thermal_mirror: bool = False
    """Issue 9, session 10 (opt-in): eq. 3's pairs that the vapour has no particles for, within r_e of an interface
    particle, enter as the mirror 2 T_sat - T_i, and the heat they take goes to the nearest interface particle
    (kernels.phase_change.interface_mirror_heat; docs/boiling.md, "The interface's conduction"). Off: those pairs
    are missing, a contact resistance of ~2 l0 at r_e = 4 l0 (the Stefan problem's lag)."""
    # -- issue 9, session 4: surface tension at water's own viscosity (docs/boiling.md, "Water's own viscosity").
    # Read only with surface_tension > 0; at 0 nothing is allocated or launched.
    interface_shifting: float = 0.0
    """A of the surface-aware particle shift after each step, dr_i = -A l0^2 grad(n)_i / n0 with only its tangential
    part at the interface (Lind et al. 2012; kernels.surface_tension.compute_interface_shift), |dr| <= 0.2 l0;
    0 = off. Needs surface_tension > 0; not with particle_shifting (issue 8's, which moves the particles under
    the surface across it)."""
    # -- issue 9 (engineer C, second slice): vapour kept through l0-scale fragmentation (warp_mps.bubbles). Read only
    # with 'bubbles'. The default was engineer B's rule (False) until session 14: it leaks vapour wherever a roof
    # sheds slivers (27 % of a void's vapour in 67 ms under a 6 mm roof, docs/boiling.md, "A liquid layer on vapour").
    bubble_keep_fragment_vapour: bool = True
    """True: the part of a bubble's void that became a hole smaller than bubble_minimum_area (a particle crossing a
    small bubble cuts off a sliver, counted as liquid) gives its share of the vapour to the bubble's other parts
    instead of venting it; the share that opened into the atmosphere still vents. False: both vent (B's rule). At
    R = 3 l0 (the nucleate scene's start) such slivers carried away 15 % of the vapour in 2 ms (docs/boiling.md)."""
    # -- issue 9 (items 2, 3, 5): the inter-particle potential surface tension (Kondo, Koshizuka & Takimoto 2007;
    # warp_mps.potential_tension, kernels.potential_tension). Read only with surface_tension > 0; the default
    # "curvature" is engineer A's model above, unchanged.
    surface_tension_model: str = "curvature"
    """How surface_tension acts: "curvature" (sigma kappa as the Dirichlet value of eq. 10's surface rows, above) or
    "potential" (a pairwise force F_ij = C (r - r_0)(r_e - r) along r_ij between fluid particles and, with
    C (1 + cos contact_angle) / 2 (Young-Dupre), between fluid and wall particles, in the explicit stage; C from sigma
    by the surface energy of a cut perfect lattice, warp_mps.potential_tension.potential_coefficient)."""
    potential_radius: float = 4.0
    """r_e / l0 of the inter-particle potential (the force vanishes beyond it); must lie within the neighbour list's
    reach (search radius less 2 courant)."""
    potential_zero: float = 2.2
    """r_0 / l0, where the pair force (r - r_0)(r_e - r) changes sign (repulsive below, attractive above). Kondo et
    al. 2007 put it at 1 (l0); then the square lattice has modes of negative stiffness (clumping, and at r_e <= 3.1
    l0 shear), which eq. 10 does not hold at P = 0 surface rows: a drop at water's viscosity does not settle. At r_e
    = 4 l0, r_0 = 2.1-2.35 l0 both branches are stable and the lattice still pulls together (T > 0);
    tools/potential_stability.py, docs/boiling.md."""
    potential_calibration: str = "energy"
    """What sigma sets in the potential's coefficient C: "energy" (Kondo et al. 2007: the surface energy of a perfect
    lattice cut along an axis equals sigma) or "stress" (the Kirkwood-Buff surface stress of the cut lattice, averaged
    over the cut's orientation, equals sigma: the mechanical tension that a round drop's Laplace jump follows; 1.109x
    the energy's C at the defaults). The walls keep C_lw = C (1 + cos contact_angle) / 2 under either.
    warp_mps.potential_tension.potential_coefficient, docs/boiling.md."""
    potential_share: float = 0.0
    """Issue 9, session 13: with surface_tension_model "curvature", the share of sigma carried by the pair potential
    (its C set from share x sigma, walls C_lw as above), the rest by the curvature's Dirichlet value (1 - share) sigma
    kappa; 0 = the curvature model alone. Why (docs/boiling.md, "A liquid layer on vapour"): the curvature estimate
    restores no shape shorter than ~5 l0, so under gravity a bubble's roof rains at the particle scale, where
    surface tension holds every wavelength below 2 pi sqrt(sigma / (rho g)); a pair potential pulls at the particle
    scale, and a restoring acceleration share x sigma k^2 / rho above g k needs only share >~ rho g / (sigma k^2) at
    k = 2 pi / (4 l0) (0.4 % at l0 = 0.25 mm, 26 % at 2 mm). The long waves keep the curvature's jump, which is
    within 2 % where the potential's is 3-19 % off."""
    # -- issue 9, session 7: tension inside the liquid (docs/boiling.md, "What shoots a particle"). Read only with
    # clamp_negative_pressure False; at False nothing is launched.
    clamp_interior_negative_pressure: bool = False
    """With clamp_negative_pressure False: set negative pressures to 0 at the rows that are not free-surface rows,
    keeping the surface rows' (negative) Dirichlet values, e.g. a concave surface's sigma kappa < 0. Why: the
    density source of eq. 10 puts tensions of ~20 sigma / R into thin liquid (sheets, droplets), which pull particles
    together until they are shot apart; the textbook clamp removes them but also the concave surface's values."""
    # -- issue 5: multigrid preconditioner of the pressure CG (warp_mps.multigrid, docs/multigrid.md). The default
    # "jacobi" is the path above, bit-identical; the multigrid fields are read only with "multigrid".
    pressure_preconditioner: str = "jacobi"
    """Preconditioner M of the pressure CG: "jacobi" (M = diag A) or "multigrid" (one symmetric V-cycle of
    aggregation multigrid on a cell grid, Galerkin coarse operators rebuilt every step)."""
    multigrid_cell_ratio: float = 2.0
    """Side of the level-1 aggregation cells / l0 (2: ~4 particles per aggregate in 2D, ~8 in 3D)."""
    multigrid_sweeps: int = 1
    """Damped-Jacobi sweeps before and after each coarse correction of the V-cycle (the same number: M is symmetric)."""
    multigrid_jacobi_weight: float = 0.9
    """omega of the damped-Jacobi smoother; (0, 1] keeps omega lambda_max(D^-1 A) < 2, so M is positive definite."""
    multigrid_over_correction: float = 1.6
    """alpha: the coarse correction of each level is scaled by it (unsmoothed aggregation under-corrects smooth
    errors; Notay 2010's over-correction); 1 = the plain Galerkin correction."""
    multigrid_coarsest_cells: int = 64
    """Cells are merged 2 x 2 (x 2) until a level has at most this many; that level is solved exactly (dense
    float64 Cholesky, one device thread: m^2 operations per CG iteration, m^3 / 6 per step)."""

    def __post_init__(self):
        if not isinstance(self.dim, int) or isinstance(self.dim, bool) or self.dim not in (2, 3):
            raise ParameterError(f"dim = {self.dim!r}: allowed values are 2, 3")
        _check_range("particle_spacing", self.particle_spacing, 0.0, None, open_lo=True)
        _check_range("density", self.density, 0.0, None, open_lo=True)
        _check_range("kinematic_viscosity", self.kinematic_viscosity, 0.0, 10.0)
        _check_range("gravity", self.gravity, 0.0, 1000.0)
        for name in ("radius_number_density", "radius_gradient", "radius_laplacian"):
            _check_range(name, getattr(self, name), 1.0, 10.0, open_lo=True)
        _check_range("surface_threshold", self.surface_threshold, 0.5, 1.0)
        _check_range("courant", self.courant, 0.0, 1.0, open_lo=True)
        _check_range("time_step_max", self.time_step_max, 0.0, 1.0, open_lo=True)
        _check_range("fixed_time_step", self.fixed_time_step, 0.0, 1.0)
        _check_range("cg_tolerance", self.cg_tolerance, 0.0, 0.1, open_lo=True)
        _check_range("cg_max_iterations", self.cg_max_iterations, 1, 10**7)
        _check_range("cg_check_every", self.cg_check_every, 1, 10**4)
        if self.cg_precision not in ("float32", "float64"):
            raise ParameterError(f"cg_precision = {self.cg_precision!r}: allowed values are float32, float64")
        if self.cg_graph not in ("auto", "none", "batch", "while"):
            raise ParameterError(f"cg_graph = {self.cg_graph!r}: allowed values are auto, none, batch, while")
        _check_range("relaxation", self.relaxation, 0.0, 2.0, open_lo=True)
        _check_range("compressibility", self.compressibility, 0.0, 1.0e-3)
        _check_range("collision_distance", self.collision_distance, 0.0, 1.0, open_lo=True)
        _check_range("restitution", self.restitution, 0.0, 1.0)
        _check_range("neighbor_skin", self.neighbor_skin, 0.0, 5.0)
        _check_range("neighbor_capacity_factor", self.neighbor_capacity_factor, 1.0, 10.0)
        _check_range("max_speed", self.max_speed, 0.0, None, open_lo=True)
        # issue 8: quiet pressure options
        for name in ("higher_order_laplacian", "cmps_gradient"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(f"{name} = {getattr(self, name)!r}: allowed values are True, False")
        if self.pressure_source not in PRESSURE_SOURCES:
            raise ParameterError(
                f"pressure_source = {self.pressure_source!r}: allowed values are {', '.join(PRESSURE_SOURCES)}"
            )
        _check_range("mixed_source_weight", self.mixed_source_weight, 0.0, 1.0)
        _check_range("particle_shifting", self.particle_shifting, 0.0, 10.0)
        _check_range("velocity_filter", self.velocity_filter, 0.0, 0.5)
        if self.velocity_filter_order not in (1, 2):
            raise ParameterError(f"velocity_filter_order = {self.velocity_filter_order!r}: allowed values are 1, 2")
        if self.higher_order_laplacian and self.dim != 2:
            raise ParameterError(
                f"higher_order_laplacian = True: 2D only (in 3D the HL weight d2w/dr2 + 2/r dw/dr of eq. 4's w "
                f"vanishes), dim = {self.dim}"
            )
        # issue 9 (engineer A): surface tension
        _check_range("surface_tension", self.surface_tension, 0.0, 10.0)
        _check_range("contact_angle", self.contact_angle)  # finite
        if not 0.0 < self.contact_angle < 180.0:
            raise ParameterError(f"contact_angle = {self.contact_angle!r}: allowed range is (0, 180) deg")
        _check_range("curvature_fit_radius", self.curvature_fit_radius, 2.0, 10.0)
        _check_range("curvature_smoothing_radius", self.curvature_smoothing_radius, 0.0, 10.0)
        _check_range("contact_line_band", self.contact_line_band, 0.5, 10.0)
        if not isinstance(self.outermost_surface_rows, bool):
            raise ParameterError(
                f"outermost_surface_rows = {self.outermost_surface_rows!r}: allowed values are True, False"
            )
        if self.surface_tension > 0.0:
            if self.dim != 2:
                raise ParameterError(f"surface_tension = {self.surface_tension!r}: 2D only (the curvature), dim = 3")
            reach = self.search_radius_ratio - 2.0 * self.courant  # pairs the per-step list holds at r*
            for name in ("curvature_fit_radius", "curvature_smoothing_radius"):
                if getattr(self, name) > reach:
                    raise ParameterError(
                        f"{name} = {getattr(self, name)!r}: must be <= {reach:g} l0 with surface tension on, the "
                        "neighbour list's reach (search radius less 2 courant; raise neighbor_skin)"
                    )
        # issue 9 (engineer B)
        _check_range("saturation_temperature", self.saturation_temperature, 0.0, 1.0e4, open_lo=True)
        _check_range("latent_heat", self.latent_heat, 0.0, 1.0e8, open_lo=True)
        _check_range("vapour_gas_constant", self.vapour_gas_constant, 0.0, 1.0e5, open_lo=True)
        _check_range("ambient_pressure", self.ambient_pressure, 0.0, 1.0e9, open_lo=True)
        _check_range("bubble_cell_ratio", self.bubble_cell_ratio, 0.1, 1.0)
        _check_range("bubble_cover_radius", self.bubble_cover_radius, 0.71, 1.5)
        _check_range("bubble_minimum_area", self.bubble_minimum_area, 0.0, 1.0e6)
        _check_range("bubble_stiffness", self.bubble_stiffness, 0.0, 1.0e9, open_lo=True)
        # issue 9 (engineer C)
        _check_range("interface_release_time", self.interface_release_time, 0.0, 1.0e3)
        # issue 9, session 4
        _check_range("interface_shifting", self.interface_shifting, 0.0, 10.0)
        if self.interface_shifting > 0.0 and self.surface_tension <= 0.0:
            raise ParameterError(
                f"interface_shifting = {self.interface_shifting!r}: needs surface_tension > 0 (the interface normals)"
            )
        if self.interface_shifting > 0.0 and self.particle_shifting > 0.0:
            raise ParameterError(
                f"interface_shifting = {self.interface_shifting!r} with particle_shifting = "
                f"{self.particle_shifting!r}: choose one shift"
            )
        if not isinstance(self.bubble_keep_fragment_vapour, bool):
            raise ParameterError(
                f"bubble_keep_fragment_vapour = {self.bubble_keep_fragment_vapour!r}: allowed values are True, False"
            )
        # issue 9 (items 2, 3, 5): inter-particle potential surface tension
        if self.surface_tension_model not in SURFACE_TENSION_MODELS:
            raise ParameterError(
                f"surface_tension_model = {self.surface_tension_model!r}: allowed values are "
                + ", ".join(repr(m) for m in SURFACE_TENSION_MODELS)
            )
        if self.potential_calibration not in POTENTIAL_CALIBRATIONS:
            raise ParameterError(
                f"potential_calibration = {self.potential_calibration!r}: allowed values are "
                + ", ".join(repr(m) for m in POTENTIAL_CALIBRATIONS)
            )
        _check_range("potential_radius", self.potential_radius, 1.5, 6.0)
        _check_range("potential_zero", self.potential_zero, 0.5, 6.0)
        if self.potential_zero >= self.potential_radius:
            raise ParameterError(
                f"potential_zero = {self.potential_zero!r}: must be below potential_radius = {self.potential_radius!r}"
            )
        _check_range("potential_share", self.potential_share, 0.0, 1.0)
        if self.potential_share >= 1.0:
            raise ParameterError(
                f"potential_share = {self.potential_share!r}: must be below 1 (all of sigma in the potential is "
                'surface_tension_model = "potential")'
            )
        if self.potential_share > 0.0 and self.surface_tension_model != "curvature":
            raise ParameterError(
                f"potential_share = {self.potential_share!r}: a share of the curvature model's sigma, not with "
                f"surface_tension_model = {self.surface_tension_model!r}"
            )
        hybrid = self.surface_tension_model == "curvature" and self.potential_share > 0.0
        if self.surface_tension > 0.0 and (self.surface_tension_model == "potential" or hybrid):
            reach = self.search_radius_ratio - 2.0 * self.courant
            if self.potential_radius > reach:
                raise ParameterError(
                    f"potential_radius = {self.potential_radius!r}: must be <= {reach:g} l0, the neighbour list's "
                    "reach (search radius less 2 courant; raise neighbor_skin)"
                )
            for name in ("outermost_surface_rows", "interface_shifting"):
                if not hybrid and getattr(self, name):
                    raise ParameterError(
                        f"{name} = {getattr(self, name)!r}: an option of the curvature model, not with "
                        'surface_tension_model = "potential"'
                    )
        # issue 5: multigrid preconditioner
        if self.pressure_preconditioner not in PRESSURE_PRECONDITIONERS:
            raise ParameterError(
                f"pressure_preconditioner = {self.pressure_preconditioner!r}: allowed values are "
                f"{', '.join(PRESSURE_PRECONDITIONERS)}"
            )
        _check_range("multigrid_cell_ratio", self.multigrid_cell_ratio, 1.0, 4.0)
        if not isinstance(self.multigrid_sweeps, int) or isinstance(self.multigrid_sweeps, bool):
            raise ParameterError(f"multigrid_sweeps = {self.multigrid_sweeps!r}: must be an integer")
        _check_range("multigrid_sweeps", self.multigrid_sweeps, 1, 8)
        _check_range("multigrid_jacobi_weight", self.multigrid_jacobi_weight, 0.0, 1.0, open_lo=True)
        _check_range("multigrid_over_correction", self.multigrid_over_correction, 0.5, 3.0)
        if not isinstance(self.multigrid_coarsest_cells, int) or isinstance(self.multigrid_coarsest_cells, bool):
            raise ParameterError(f"multigrid_coarsest_cells = {self.multigrid_coarsest_cells!r}: must be an integer")
        _check_range("multigrid_coarsest_cells", self.multigrid_coarsest_cells, 1, 1024)
        # issue 7
        _check_range("thermal_conductivity", self.thermal_conductivity, 0.0, 1.0e4)
        _check_range("specific_heat", self.specific_heat, 0.0, 1.0e6, open_lo=True)
        _check_range("heat_source", self.heat_source, -1.0e12, 1.0e12)
        if self.mafl_scheme not in MAFL_SCHEMES:
            raise ParameterError(f"mafl_scheme = {self.mafl_scheme!r}: allowed values are {', '.join(MAFL_SCHEMES)}")
        _check_range("mafl_grid_spacing", self.mafl_grid_spacing, 0.25, 2.0)
        _check_range("mafl_interpolation_radius", self.mafl_interpolation_radius, 1.5, 3.0)
        _check_range("relocation_fraction", self.relocation_fraction, 0.0, 1.0)
        if self.thermal_wall not in ("fixed", "mirror"):
            raise ParameterError(f"thermal_wall = {self.thermal_wall!r}: allowed values are fixed, mirror")
        if self.no_slip_wall not in ("mirror", "linear"):
            raise ParameterError(f"no_slip_wall = {self.no_slip_wall!r}: allowed values are mirror, linear")
        for name in (
            "cg_fail_on_cap",
            "minimum_pressure_gradient",
            "clamp_negative_pressure",
            "clamp_interior_negative_pressure",
            "collision",
            "stage_graphs",
            "mafl_limiter",
            "interface_thermal_mirror",
            "surface_gradient_matrix",
        ):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(f"{name} = {getattr(self, name)!r}: allowed values are True, False")
        for name in ("cg_max_iterations", "cg_check_every"):
            if not isinstance(getattr(self, name), int):
                raise ParameterError(f"{name} = {getattr(self, name)!r}: must be an integer")
        # The neighbour list is built once per step at r^n and reused at r*: two particles may close
        # in by at most 2 C l0 in one step, which the skin must cover.
        if self.fixed_time_step == 0.0 and 2.0 * self.courant > self.neighbor_skin:
            raise ParameterError(
                f"courant = {self.courant!r}: must be <= neighbor_skin / 2 = {self.neighbor_skin / 2:g} "
                "(raise neighbor_skin for a larger Courant number)"
            )

    @property
    def search_radius_ratio(self) -> float:
        """Radius / l0 of the per-step neighbour list: the largest r_e plus the skin."""
        return max(self.radius_number_density, self.radius_gradient, self.radius_laplacian) + self.neighbor_skin

    def replace(self, **changes: Any) -> MPSParams:
        return dataclasses.replace(self, **changes)

    def to_json(self) -> str:
        return json.dumps(dataclasses.asdict(self), sort_keys=True)

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]


PRESETS: dict[str, dict[str, Any]] = {
    # The defaults: paper radii and beta, textbook pressure stabilisers.
    "default": {},
    # Koshizuka & Oka as written: eq. 6 with P_i, eq. 10 unrelaxed, no clamp (unstable, see the class docstring).
    "paper": {
        "relaxation": 1.0,
        "minimum_pressure_gradient": False,
        "clamp_negative_pressure": False,
        "collision": False,
    },
    # MPS textbook code (Koshizuka, Shibata & Murotani; MPS-Basic): r_e 2.1/2.1/3.1 and artificial compressibility.
    "textbook": {"radius_laplacian": 3.1, "compressibility": 0.45e-9},
}


@dataclass(frozen=True)
class LatticeConstants:
    """n0 and lambda (eqs. 5, 9) summed over a perfect lattice of spacing l0 in d dimensions."""

    n0_number_density: float
    n0_gradient: float
    n0_laplacian: float
    lambda_laplacian: float
    """[m^2]"""
    neighbor_count_search: int
    """Lattice neighbours within the neighbour-list radius (sizes the list)."""
    details: dict = field(default_factory=dict, compare=False)


def cube_offsets(dim: int, half_width: int) -> np.ndarray:
    """The integer offsets of the (2 half_width + 1)^dim cube around a cell or lattice point, zero included,
    (M, dim) int64, in C (ij) order."""
    axes = [np.arange(-half_width, half_width + 1)] * dim
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)


def lattice_offsets(dim: int, radius_ratio: float, spacing: float = 1.0) -> np.ndarray:
    """Offsets v != 0 of the square/cubic lattice of `spacing` with |v| < radius_ratio spacing, (M, dim) [m]."""
    v = cube_offsets(dim, int(math.ceil(radius_ratio)) + 1).astype(np.float64)
    r = np.linalg.norm(v, axis=1)
    return v[(r > 0) & (r < radius_ratio)] * spacing


def lattice_sums(dim: int, re_ratio: float, spacing: float = 1.0) -> tuple[int, float, float]:
    """(neighbour count, n0, lambda [spacing^2]) of eqs. 5 and 9 on a square/cubic lattice."""
    r = np.linalg.norm(lattice_offsets(dim, re_ratio), axis=1) * spacing
    w = re_ratio * spacing / r - 1.0
    n0 = float(w.sum())
    lam = float((r**2 * w).sum() / n0)
    return len(r), n0, lam


def lattice_constants(params: MPSParams) -> LatticeConstants:
    """The constants of eqs. 5-9 for the run's dimension and spacing, computed once per run."""
    l0 = params.particle_spacing
    _, n0_nd, _ = lattice_sums(params.dim, params.radius_number_density, l0)
    _, n0_gr, _ = lattice_sums(params.dim, params.radius_gradient, l0)
    _, n0_lap, lam = lattice_sums(params.dim, params.radius_laplacian, l0)
    count, _, _ = lattice_sums(params.dim, params.search_radius_ratio, l0)
    return LatticeConstants(n0_nd, n0_gr, n0_lap, lam, count)
