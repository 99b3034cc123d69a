"""Interface curvature of the free surface and the Laplace pressure sigma kappa (issue 9), 2D.

Normals: minus the gradient of a colour sum_j w(r_ij) over fluid neighbours (walls at half weight), the
smoothed-colour normal of the continuum-surface-force model (Brackbill, Kothe & Zemach 1992, "CSF").

Curvature: kappa = -div(n) taken along the surface, i.e. d(theta)/ds, the rate at which the normal turns with
arc length: the least-squares slope of theta_j - theta_i against s_j = (x_j - x_i).t_i over the surface
neighbours within the fit radius (kappa > 0 where the liquid is convex). It is linear in the normals, so the
one-spacing steps of a lattice surface average out instead of biasing it (a parabola fitted to the particle
positions was tried first: +9 % mean error at R = 32 l0 and a non-zero mean on tilted flat lattice surfaces,
docs/boiling.md). The outermost particle centres lie half a spacing inside the interface (a lattice fills the
cells whose centres are (k + 1/2) l0 from its edge, like the scenes' walls), so kappa is moved to the interface,
the parallel curve at delta = l0/2 outward: kappa / (1 + delta kappa).

Contact angle (wall adhesion, Brackbill et al. 1992, section 2.3): at a surface particle within a band of a
wall the normal is not measured but set to the contact angle theta (in the liquid),
    n = n_w cos(theta) + t_w sin(theta),
n_w the wall normal (into the fluid) and t_w the wall tangent pointing out of the liquid; the turning-angle
curvature of its neighbours then sees the bend between the measured interface and the set angle: a drop
steeper than theta gets kappa < 0 at its foot (low pressure, it spreads), a flatter one kappa > 0. At
equilibrium the set and measured normals agree and kappa = 1/R up to the contact line.

The Dirichlet value of a surface row is then P_i = sigma kappa_i (Young-Laplace), added to surface_pressure.
Every kernel gathers (writes its own particle only).
"""

import warp as wp

from .constants import DUMMY, FLUID, WALL
from .weight import MIN_DISTANCE_RATIO

wp.set_module_options({"enable_backward": False})


@wp.struct
class SurfaceTensionConstants:
    """Constants of the curvature and the Laplace pressure (warp_mps.surface_tension fills them)."""

    radius: float  # fit radius [m]: colour normal and turning-angle fit
    offset: float  # delta [m]: the interface lies this far outside the outermost particle centres (l0 / 2)
    sigma: float  # surface tension [N/m]
    curvature_limit: float  # |kappa| cap [1/m] (a fit over too few points must not blow the pressure up)
    contact_enabled: int  # 1: the contact-angle normal at particles near a wall
    cos_contact: float  # cos(theta) of the set contact angle
    sin_contact: float  # sin(theta)
    contact_band: float  # [m] particles closer than this to the wall surface take the contact-angle normal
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
    """Outward unit normal of every fluid particle: minus the gradient of the colour sum_j w(r_ij), fluid
    neighbours with weight 1 and wall or dummy ones 1/2; 0 for walls. Counted as gas, a wall would tilt the
    normal of a contact-line particle into the wall (measured: 40 deg at a 90 deg contact); counted as liquid,
    away from it. Computed for all fluid particles, not only eq. 11's surface: a surface layer compressed to
    n* >= beta n0 is still the interface the curvature needs (measured: without it the fits lost their points
    at a compressed stretch and the drop broke up). Deep inside it is noise, which flag_outermost rejects."""
    i = wp.tid()
    if kinds[i] != FLUID:
        normals[i] = wp.vec3(0.0)
        return
    xi = positions[i]
    g = wp.vec3(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        d = positions[j] - xi
        r = wp.length(d)
        w = fit_weight(r, c.radius)
        if w > 0.0 and r > 0.0:
            if kinds[j] == FLUID:
                g += d * (w / r)
            else:
                g += d * (0.5 * w / r)  # a wall counts half: neither gas (normal into it) nor liquid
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
    """outermost = 1 for a fluid particle with no neighbour (fluid or wall) in the 45-degree cone along its
    normal within 2 l0 (the scan-cone test of Marrone et al. 2010, simplified): the particles on the interface
    itself, not the ones a spacing below it that eq. 11 flags too."""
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
        d = positions[j] - xi
        e = wp.dot(d, n)
        # a wall blocks a narrower cone (27 deg): a contact-line particle, normal along the wall, stays outermost,
        # a bottom-row particle, normal into the wall (the half-weight colour), does not
        spread = 1.0
        if kinds[j] != FLUID:
            spread = 0.5
        if e > 0.35 * l0 and e < 2.0 * l0 and wp.abs(wp.dot(d, t)) < spread * e:
            return  # a fluid or wall particle ahead: not on the liquid-gas interface
    outermost[i] = wp.uint8(1)


@wp.kernel
def flag_interface_rows(kinds: wp.array[wp.int8], outermost: wp.array[wp.uint8], free_surface: wp.array[wp.uint8]):
    """free_surface = 1 also at outermost fluid particles (MPSParams.outermost_surface_rows): a stretch of surface
    compressed to n* >= beta n0 (eq. 11 misses it) is still the interface, and as an unknown of eq. 10 with no gas
    side its particles are pushed out by the interior's pressure noise through eq. 6 (measured: at water's
    viscosity such particles left the drop at the lattice's 45 deg diagonals, 7 ms into the Laplace test)."""
    i = wp.tid()
    if kinds[i] == FLUID and outermost[i] != wp.uint8(0):
        free_surface[i] = wp.uint8(1)


@wp.kernel
def impose_contact_angle(
    c: SurfaceTensionConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    outermost: wp.array[wp.uint8],
    guess_normals: wp.array[wp.vec3],
    contact_walls: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    normals: wp.array[wp.vec3],
    contact: wp.array[wp.uint8],
):
    """normals = guess_normals, except at surface particles (eq. 11 flags or outermost) within contact_band of a
    wall surface, which take n_w cos(theta) + t_w sin(theta) (module docstring) and contact = 1. The wall normal
    is the direction from the wall and dummy neighbours to i, the height the distance to the nearest wall
    particle along it less wall_offset. Only walls with contact_walls[j] != 0 count (Scene.contact_walls: e.g. the
    heated bottom of a boiling pool, not its side walls)."""
    i = wp.tid()
    n = guess_normals[i]
    normals[i] = n
    contact[i] = wp.uint8(0)
    if c.contact_enabled == 0 or kinds[i] != FLUID or wp.length(n) == 0.0:
        return
    if free_surface[i] == wp.uint8(0) and outermost[i] == wp.uint8(0):
        return
    xi = positions[i]
    gw = wp.vec3(0.0)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if (kinds[j] == WALL or kinds[j] == DUMMY) and contact_walls[j] != wp.uint8(0):
            d = xi - positions[j]
            r = wp.length(d)
            w = fit_weight(r, c.radius)
            if w > 0.0 and r > 0.0:
                gw += d * (w / r)
    if wp.length(gw) == 0.0:
        return
    nw = wp.normalize(gw)
    h = float(1.0e30)
    for k in range(neighbor_counts[i]):
        j = neighbors[k, i]
        if kinds[j] == WALL and contact_walls[j] != wp.uint8(0):
            h = wp.min(h, wp.dot(xi - positions[j], nw) - c.wall_offset)
    if h >= c.contact_band:
        return
    # only where the interface meets the wall: a particle whose measured normal is within half the set angle of
    # the wall normal lies on top of a film or a flat foot, not at the contact line (measured: imposing the angle
    # there too tore a spreading drop's thin edge apart)
    if wp.dot(n, nw) >= 0.5 * (1.0 + c.cos_contact):
        return
    tw = n - nw * wp.dot(n, nw)  # along the wall, out of the liquid
    if wp.length(tw) == 0.0:
        return  # the normal along the wall normal: a film on the wall, not a contact line
    tw = wp.normalize(tw)
    normals[i] = nw * c.cos_contact + tw * c.sin_contact
    contact[i] = wp.uint8(1)


@wp.kernel
def compute_turning_curvature(
    c: SurfaceTensionConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    normals: wp.array[wp.vec3],
    outermost: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    curvature: wp.array[float],
    fitted: wp.array[wp.uint8],
):
    """kappa [1/m] at liquid surface particles (eq. 11 flags): the least-squares slope of the normals' turning
    angle theta_j - theta_i against the arc length s_j = (x_j - x_i).t_i over i and its surface neighbours
    (flagged or outermost) within the fit radius, moved out to the interface as kappa / (1 + delta kappa)
    (module docstring). fitted = 1 where found; a particle with no spread of neighbours along the surface keeps
    fitted = 0 and gets the neighbours' value in add_laplace_pressure."""
    i = wp.tid()
    curvature[i] = 0.0
    fitted[i] = wp.uint8(0)
    n = normals[i]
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
            nj = normals[j]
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
        return
    kappa = (sw * ssa - ss * sa) / det
    kappa = kappa / wp.max(1.0 + c.offset * kappa, 0.25)
    curvature[i] = wp.clamp(kappa, -c.curvature_limit, c.curvature_limit)
    fitted[i] = wp.uint8(1)


@wp.func
def smoothed_curvature(
    c: SurfaceTensionConstants,
    i: int,
    positions: wp.array[wp.vec3],
    curvature: wp.array[float],
    fitted: wp.array[wp.uint8],
    contact: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
):
    """(kappa averaged with weight fit_weight over the fitted neighbours within smoothing_radius and i itself,
    weight sum). A contact-line particle keeps its own kappa (the wall condition stays at the wall) and the others
    leave contact-line values out; a particle without its own fit takes its neighbours' within the fit radius."""
    total = float(0.0)
    weights = float(0.0)
    if fitted[i] != wp.uint8(0):
        total = curvature[i]
        weights = 1.0
    own_contact = contact[i] != wp.uint8(0)
    if (c.smoothing_radius > 0.0 and not own_contact) or weights == 0.0:
        # the average's own radius; a particle without its own fit borrows from as far as the fit reaches too
        reach = c.smoothing_radius
        if weights == 0.0:
            reach = wp.max(c.smoothing_radius, c.radius)
        xi = positions[i]
        for k in range(neighbor_counts[i]):
            j = neighbors[k, i]
            if fitted[j] != wp.uint8(0) and (contact[j] != wp.uint8(0)) == own_contact:
                w = fit_weight(wp.length(positions[j] - xi), reach)
                if w > 0.0:
                    total += w * curvature[j]
                    weights += w
    return total, weights


@wp.kernel
def add_laplace_pressure(
    c: SurfaceTensionConstants,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    curvature: wp.array[float],
    fitted: wp.array[wp.uint8],
    contact: wp.array[wp.uint8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    surface_pressure: wp.array[float],
):
    """surface_pressure_i += sigma kappa_i (Young-Laplace) at liquid surface rows, kappa smoothed over the
    surface neighbours (smoothed_curvature); a row with no fitted value in reach adds 0 (the gas pressure alone)."""
    i = wp.tid()
    if not is_liquid_surface(kinds[i], free_surface[i]):
        return
    total, weights = smoothed_curvature(c, i, positions, curvature, fitted, contact, neighbors, neighbor_counts)
    if weights > 0.0:
        surface_pressure[i] = surface_pressure[i] + c.sigma * total / weights


@wp.kernel
def compute_interface_shift(
    re: float,
    diffusion: float,
    shift_max: float,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    free_surface: wp.array[wp.uint8],
    outermost: wp.array[wp.uint8],
    normals: wp.array[wp.vec3],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    shift: wp.array[wp.vec3],
):
    """Surface-aware Fickian shift (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231, eqs. 8 and 12):
    dr_i = -D grad(n)_i (eq. 5's n over all neighbours within r_e, so walls push back too), D = diffusion
    [m^2 / number density], and at the interface (eq. 11 flags, outermost particles and fluid particles with an
    outermost neighbour within r_e) only its tangential part, (I - n n) dr with the colour normal n: the particles
    spread evenly along the surface and under it, none is moved across it (the surface's own grad n points inward
    and would pull it in). |dr| <= shift_max. Walls and dummies are not moved."""
    i = wp.tid()
    dr = wp.vec3(0.0)
    if kinds[i] == FLUID:
        xi = positions[i]
        g = wp.vec3(0.0)
        near = free_surface[i] != wp.uint8(0) or outermost[i] != wp.uint8(0)
        for k in range(neighbor_counts[i]):
            j = neighbors[k, i]
            r_ij = positions[j] - xi
            r = wp.length(r_ij)
            if r < re:
                rr = wp.max(r, MIN_DISTANCE_RATIO * re)  # eq. 4's distance floor
                g += r_ij * (re / (rr * rr * rr))
                if kinds[j] == FLUID and outermost[j] != wp.uint8(0):
                    near = True
        dr = g * (-diffusion)
        n = normals[i]
        if near and wp.length(n) > 0.0:
            dr = dr - n * wp.dot(n, dr)
        length = wp.length(dr)
        if length > shift_max:
            dr = dr * (shift_max / length)
    shift[i] = dr
