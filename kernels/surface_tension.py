"""Interface curvature of the free surface and the Laplace pressure sigma kappa (issue 9), 2D.

Curvature: a weighted least-squares parabola fitted to the free-surface particles around each one, in the
frame of its normal (the local height-function fit of interface-tracking methods, e.g. Cummins, Francois &
Kothe 2005; used for particle surfaces by, among others, Zhang 2010's MPS surface tension):
    eta(xi) = a + b xi + c xi^2,  kappa_fit = -2 c / (1 + b^2)^(3/2)
(kappa > 0 where the liquid is convex). The outermost particle centres lie half a spacing inside the interface
(a lattice fills cells whose centres are (k + 1/2) l0 from its edge, as the scenes' walls), so the interface is
the curve parallel to the fit at delta = l0 / 2 outward, whose curvature is kappa_fit / (1 + delta kappa_fit).

Contact angle (wall adhesion): at a surface particle whose interface point x_s lies within a band of a wall,
the curvature is that of the circular arc through x_s, with the particle's normal n_s there, that meets the
wall at the set angle theta (measured in the liquid). A circle has n_s = kappa (x - c), so along it
n_s . n_w = kappa h(x) + cos(theta), h the height above the wall: kappa = (n_s . n_w - cos theta) / h. This is
exact for a cap at equilibrium (every particle sees kappa = 1/R) and, away from it, turns the unbalanced Young
force sigma (cos theta_actual - cos theta) into a pressure at the contact line (as the wall-adhesion normal of
Brackbill, Kothe & Zemach 1992 does for CSF).

The Dirichlet value of a surface row is then P_i = sigma kappa_i (Young-Laplace), added to surface_pressure.
Every kernel gathers (writes its own particle only).
"""

import warp as wp

from .constants import DUMMY, FLUID, WALL, MPSConstants
from .weight import gradient_pair, weight

wp.set_module_options({"enable_backward": False})


@wp.struct
class SurfaceTensionConstants:
    """Constants of the curvature fit and the Laplace pressure (warp_mps.surface_tension fills them)."""

    radius: float  # fit radius [m]: surface neighbours within it enter the parabola fit
    offset: float  # delta [m]: the interface lies this far outside the outermost particle centres (l0 / 2)
    sigma: float  # surface tension [N/m]
    curvature_limit: float  # |kappa| cap [1/m] (a fit over too few points must not blow the pressure up)
    contact_enabled: int  # 1: the contact-angle arc at particles near a wall
    cos_contact: float  # cos(theta) of the set contact angle
    contact_band: float  # [m] interface points closer than this to the wall surface use the arc
    wall_offset: float  # [m] the wall surface lies this far outside the wall particles' centres (l0 / 2)
    smoothing_radius: float  # [m] radius of the curvature average over surface neighbours (0 = none)


@wp.func
def fit_weight(r: float, radius: float):
    """(1 - (r/R)^2)^2: smooth, 1 at the particle itself, 0 at the fit radius."""
    if r >= radius:
        return 0.0
    q = r / radius
    s = 1.0 - q * q
    return s * s


@wp.func
def is_liquid_surface(kind: wp.int8, free_surface: wp.uint8):
    return kind == FLUID and free_surface != wp.uint8(0)


@wp.kernel
def compute_interface_normal(
    c: SurfaceTensionConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    normals: wp.array[wp.vec3],
):
    """First guess of the outward unit normal of every fluid particle: minus the gradient of the liquid colour
    sum_j w(r_ij) (fluid neighbours only); 0 for walls. Computed for all fluid particles, not only eq. 11's
    surface: a surface layer compressed above n* >= beta n0 is still the interface the fit needs (measured: with
    the flagged particles alone the fit lost its points at a compressed stretch and the drop broke up). The
    parabola fit refines it (its slope b); deep inside it is noise, which the cone test of flag_outermost rejects."""
    i = wp.tid()
    if kinds[i] != FLUID:
        normals[i] = wp.vec3(0.0)
        return
    xi = positions[i]
    g = wp.vec3(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] == FLUID:
            d = positions[j] - xi
            r = wp.length(d)
            w = fit_weight(r, c.radius)
            if w > 0.0 and r > 0.0:
                g += d * (w / r)
    length = wp.length(g)
    if length > 0.0:
        normals[i] = -g / length
    else:
        normals[i] = wp.vec3(0.0)


@wp.kernel
def flag_outermost(
    c: SurfaceTensionConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    guess_normals: wp.array[wp.vec3],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    outermost: wp.array[wp.uint8],
):
    """outermost = 1 for a fluid particle with no fluid neighbour in the 45-degree cone along its normal within
    2 l0 (the scan-cone test of Marrone et al. 2010, simplified): the particles on the interface itself, not the
    ones a spacing below it that eq. 11 flags too."""
    i = wp.tid()
    outermost[i] = wp.uint8(0)
    n = guess_normals[i]
    if kinds[i] != FLUID or wp.length(n) == 0.0:
        return
    t = wp.vec3(-n[1], n[0], 0.0)
    xi = positions[i]
    l0 = 2.0 * c.offset
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] == FLUID:
            d = positions[j] - xi
            e = wp.dot(d, n)
            if e > 0.35 * l0 and e < 2.0 * l0 and wp.abs(wp.dot(d, t)) < e:
                return
    outermost[i] = wp.uint8(1)


@wp.kernel
def compute_interface_curvature(
    c: SurfaceTensionConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    guess_normals: wp.array[wp.vec3],
    outermost: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    curvature: wp.array[float],
    normals: wp.array[wp.vec3],
    contact: wp.array[wp.uint8],
    fitted: wp.array[wp.uint8],
):
    """kappa [1/m] of the interface at each liquid surface particle (module docstring: parabola fit, offset to
    the interface, contact-angle arc near walls), the refined outward normal, contact = 1 where the arc was
    used, fitted = 1 where kappa was found (too few outermost neighbours: 0, and the smoothing fills it in).
    0 / zero vector / 0 for every other particle."""
    i = wp.tid()
    curvature[i] = 0.0
    contact[i] = wp.uint8(0)
    fitted[i] = wp.uint8(0)
    normals[i] = guess_normals[i]
    n = guess_normals[i]
    if not is_liquid_surface(kinds[i], free_surface[i]) or wp.length(n) == 0.0:
        return
    t = wp.vec3(-n[1], n[0], 0.0)
    xi = positions[i]
    # weighted normal equations of eta = a + b xi + c xi^2 over the surface neighbours and i itself
    m = wp.mat33(0.0)
    v = wp.vec3(0.0)
    used = int(0)
    if outermost[i] != wp.uint8(0):
        m += wp.outer(wp.vec3(1.0, 0.0, 0.0), wp.vec3(1.0, 0.0, 0.0))  # i at (0, 0), weight 1
        used = 1
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if outermost[j] != wp.uint8(0):
            d = positions[j] - xi
            w = fit_weight(wp.length(d), c.radius)
            if w > 0.0:
                s = wp.dot(d, t)
                e = wp.dot(d, n)
                basis = wp.vec3(1.0, s, s * s)
                m += wp.outer(basis, basis) * w
                v += basis * (w * e)
                used += 1
    if used < 4:  # a parabola needs three points and a spare; an isolated droplet keeps kappa = 0
        return
    # scale-free conditioning test on the xi^2 moment (all points nearly at one xi: no curvature information)
    if wp.determinant(m) <= 1.0e-6 * m[0, 0] * m[1, 1] * m[2, 2]:
        return
    coef = wp.inverse(m) * v
    b = coef[1]
    q = 1.0 + b * b
    kappa_fit = -2.0 * coef[2] / (q * wp.sqrt(q))
    ns = (n - t * b) / wp.sqrt(q)  # outward normal of the fitted curve at xi = 0
    normals[i] = ns
    # the parallel curve delta outward (guard 1 + delta kappa > 0: a fit radius below delta is no curve)
    kappa = kappa_fit / wp.max(1.0 + c.offset * kappa_fit, 0.25)
    if c.contact_enabled != 0:
        # wall normal from the wall and dummy neighbours (into the fluid), height from the nearest wall particle
        gw = wp.vec3(0.0)
        for k in range(neighbor_counts[i]):
            j = neighbors[k, i]
            if kinds[j] == WALL or kinds[j] == DUMMY:
                d = xi - positions[j]
                r = wp.length(d)
                w = fit_weight(r, c.radius)
                if w > 0.0 and r > 0.0:
                    gw += d * (w / r)
        if wp.length(gw) > 0.0:
            nw = wp.normalize(gw)
            xs = xi + ns * c.offset  # the interface point
            h = float(1.0e30)
            for k in range(neighbor_counts[i]):
                j = neighbors[k, i]
                if kinds[j] == WALL:
                    h = wp.min(h, wp.dot(xs - positions[j], nw) - c.wall_offset)
            if h < c.contact_band:
                h = wp.max(h, c.offset)
                kappa = (wp.dot(ns, nw) - c.cos_contact) / h
                contact[i] = wp.uint8(1)
    curvature[i] = wp.clamp(kappa, -c.curvature_limit, c.curvature_limit)
    fitted[i] = wp.uint8(1)


@wp.kernel
def compute_turning_curvature(
    c: SurfaceTensionConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    guess_normals: wp.array[wp.vec3],
    outermost: wp.array[wp.uint8],
    contact: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    curvature: wp.array[float],
    fitted: wp.array[wp.uint8],
):
    """kappa = d(theta)/ds at liquid surface particles away from walls: the least-squares slope of the turning
    angle of the colour normal, theta_j - theta_i, against the arc length s_j = (x_j - x_i).t_i over the surface
    neighbours (eq. 11 flags or outermost) within the fit radius, the normal-divergence curvature of the
    continuum-surface-force model (Brackbill, Kothe & Zemach 1992, kappa = -div(n)) taken along the surface,
    then moved out to the interface as kappa / (1 + delta kappa). Linear in the normals: the steps of a
    lattice surface average out (module docstring; docs/boiling.md gives its lattice errors). Contact-line
    particles (contact = 1) keep the arc's kappa of compute_interface_curvature."""
    i = wp.tid()
    if contact[i] != wp.uint8(0):
        return
    curvature[i] = 0.0
    fitted[i] = wp.uint8(0)
    n = guess_normals[i]
    if not is_liquid_surface(kinds[i], free_surface[i]) or wp.length(n) == 0.0:
        return
    t = wp.vec3(-n[1], n[0], 0.0)
    xi = positions[i]
    # weighted linear regression theta = a + kappa s, with i itself at (0, 0), weight 1
    sw = float(1.0)
    ss = float(0.0)
    sss = float(0.0)
    sa = float(0.0)
    ssa = float(0.0)
    used = int(1)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] == FLUID and (free_surface[j] != wp.uint8(0) or outermost[j] != wp.uint8(0)):
            nj = guess_normals[j]
            if wp.dot(nj, n) > 0.5:  # the same side of the liquid (not the far face of a thin sheet)
                d = positions[j] - xi
                w = fit_weight(wp.length(d), c.radius)
                if w > 0.0:
                    s = wp.dot(d, t)
                    a = wp.atan2(wp.dot(nj, t), wp.dot(nj, n))
                    sw += w
                    ss += w * s
                    sss += w * s * s
                    sa += w * a
                    ssa += w * s * a
                    used += 1
    det = sw * sss - ss * ss
    if used < 3 or det <= 1.0e-6 * sw * sss:
        return  # no spread along the surface: no slope (the smoothing fills the value in)
    kappa = (sw * ssa - ss * sa) / det
    kappa = kappa / wp.max(1.0 + c.offset * kappa, 0.25)
    curvature[i] = wp.clamp(kappa, -c.curvature_limit, c.curvature_limit)
    fitted[i] = wp.uint8(1)


@wp.kernel
def add_laplace_pressure(
    c: SurfaceTensionConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    curvature: wp.array[float],
    fitted: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    surface_pressure: wp.array[float],
):
    """surface_pressure_i += sigma kappa_i (Young-Laplace) at liquid surface rows, kappa averaged (weight
    fit_weight) over the fitted surface neighbours within smoothing_radius and i itself where fitted. A row with
    no fitted value in reach keeps 0: the gas pressure alone."""
    i = wp.tid()
    if not is_liquid_surface(kinds[i], free_surface[i]):
        return
    total = float(0.0)
    weights = float(0.0)
    if fitted[i] != wp.uint8(0):
        total = curvature[i]
        weights = 1.0
    if c.smoothing_radius > 0.0 or weights == 0.0:
        reach = wp.max(c.smoothing_radius, c.radius)  # no own fit: the neighbours' within the fit radius
        xi = positions[i]
        for k in range(neighbor_counts[i]):
            j = neighbors[k, i]
            if fitted[j] != wp.uint8(0):
                w = fit_weight(wp.length(positions[j] - xi), reach)
                if w > 0.0:
                    total += w * curvature[j]
                    weights += w
    if weights > 0.0:
        surface_pressure[i] = surface_pressure[i] + c.sigma * total / weights


@wp.kernel
def apply_pressure_gradient_interface(
    c: MPSConstants,
    positions_star: wp.array[wp.vec3],
    velocities_star: wp.array[wp.vec3],
    pressure: wp.array[float],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    time_step: wp.array[float],
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """kernels.correction.apply_pressure_gradient (eq. 6) with the minimum-pressure P_i replaced by P_i itself at
    free-surface particles, when the surface carries sigma kappa.

    Eq. 6's differences P_j - P_i give no force for a uniform pressure, whatever its level; the neighbourhood
    minimum (the textbook stabiliser, kept in the interior) would make a surface particle blind to its own
    Dirichlet value: a bump (high sigma kappa) would not be pulled back, only its neighbours pushed off, and the
    surface roughens (measured: the drop breaks up within 6 ms). A surface particle therefore keeps P_i.
    """
    i = wp.tid()
    xi = positions_star[i]
    vi = velocities_star[i]
    if kinds[i] != FLUID:
        positions[i] = xi
        velocities[i] = vi
        return
    count = neighbor_counts[i]
    re = c.radius_gradient
    p_i = pressure[i]
    if c.minimum_pressure_gradient != 0 and free_surface[i] == wp.uint8(0):
        for k in range(count):
            j = neighbors[k, i]
            if kinds[j] != DUMMY and wp.length(positions_star[j] - xi) < re:
                p_i = wp.min(p_i, pressure[j])
    grad = wp.vec3(0.0)
    for k in range(count):
        j = neighbors[k, i]
        if kinds[j] != DUMMY:
            r_ij = positions_star[j] - xi
            w = weight(wp.length(r_ij), re)
            if w > 0.0:
                grad += gradient_pair(p_i, pressure[j], r_ij, w)
    grad = grad * (float(c.dim) / c.n0_gradient)
    dt = time_step[0]
    du = grad * (-dt / c.density)
    velocities[i] = vi + du
    positions[i] = xi + du * dt
