"""MAFL: Meshless Advection using Flow-directional Local-grid (paper section 3, Fig. 5).

Paper: "A one-dimensional grid line is generated at each particle in the direction of its velocity vector.
Temporal grid points are located on the grid line. The values at the temporal grid points are interpolated
from those of the neighboring particles. Finally, a one-dimensional difference scheme, for example the
upwind scheme, QUICK, etc., is applied to the local grid."

Here the computing points have moved with the flow (MPS, Lagrangian) to r_i and are then relocated by d_i
(MPS-MAFL, Fig. 6). Relative to the relocated points the fluid moves by -d_i, so the new value at
r_i + d_i is the convected one: phi_t + v . grad phi = 0 with v = -d_i / dt, over one step. The local grid
lies along e = d_i / |d_i| (upstream is +e), spacing ds = max(grid_spacing, |d_i|) so the Courant number
C = |d_i| / ds is at most 1:

    g_k = r_i + k ds e,  k = -1 (D, downstream), 0 (the point itself, C), 1 (U), 2 (UU)

Values at g_{-1}, g_1, g_2 come from a moving-least-squares fit (quadratic; linear, then constant where the
neighbours cannot support it) centred at the grid point over the fluid neighbours of i within fit_radius;
g_0 is the point's own value. A grid point whose fit weights sum to less than support_threshold of a full
lattice neighbourhood's lies outside the fluid (beyond a free surface, inside a wall) and takes the value of
the node next to it on the point's side. Then the 1D flux-form update phi_C <- phi_C - C (f_e - f_w), faces e = C|D
and w = U|C:

    upwind:   f_e = phi_C, f_w = phi_U
    QUICK:    f = 6/8 phi_c + 3/8 phi_d - 1/8 phi_u  (Leonard 1979; c the upstream node of the face)
    QUICKEST: f = (phi_d + phi_c)/2 - C/2 (phi_d - phi_c) - (1 - C^2)/6 (phi_d - 2 phi_c + phi_u)  (Leonard 1979)

Optionally Leonard's ULTIMATE limiter (1991) bounds every face value (face_value). A point with d_i = 0 keeps
its value exactly (Lagrangian points are not touched).
"""

import warp as wp

from .constants import FLUID

wp.set_module_options({"enable_backward": False})

SCHEME_UPWIND = wp.constant(0)
SCHEME_QUICK = wp.constant(1)
SCHEME_QUICKEST = wp.constant(2)

vec10 = wp.types.vector(length=10, dtype=float)
mat10 = wp.types.matrix(shape=(10, 10), dtype=float)


@wp.struct
class MAFLConstants:
    """Constants of the MAFL stage (SI units), filled by warp_mps.mafl."""

    dim: int
    scale: float  # l0 [m]: fit coordinates are offsets / l0, so the normal matrix is O(1) in float32
    grid_spacing: float  # smallest local-grid spacing ds [m]
    fit_radius: float  # radius of the least-squares fit [m]
    scheme: int  # SCHEME_*
    limiter: int  # 1: Leonard's ULTIMATE limiter on every face (no new extrema)
    full_support: float  # sum of fit weights around a point inside a perfect lattice
    support_threshold: float  # a grid point with less than this fraction of full_support lies outside the fluid


@wp.func
def fit_weight(r: float, radius: float):
    """Smooth compact weight (1 - (r/R)^2)^3 of the fit: bounded at r = 0, unlike eq. 4's."""
    if r >= radius:
        return 0.0
    q = r / radius
    t = 1.0 - q * q
    return t * t * t


@wp.func
def fit_basis(d: wp.vec3, dim: int):
    """Monomials up to degree 2 of the offset d (in units of l0), linear ones first: 6 in 2D, 10 in 3D."""
    p = vec10()
    p[0] = 1.0
    p[1] = d[0]
    p[2] = d[1]
    if dim == 2:
        p[3] = d[0] * d[0]
        p[4] = d[0] * d[1]
        p[5] = d[1] * d[1]
    else:
        p[3] = d[2]
        p[4] = d[0] * d[0]
        p[5] = d[1] * d[1]
        p[6] = d[2] * d[2]
        p[7] = d[0] * d[1]
        p[8] = d[0] * d[2]
        p[9] = d[1] * d[2]
    return p


@wp.func
def solve_spd(m: mat10, rhs: vec10, size: int):
    """(z, ok): z = M^-1 rhs for the leading size x size block of SPD M (Cholesky); ok = 0 when M is not SPD to
    working precision there (a pivot below 1e-5 of M_00), telling the caller to drop to a smaller basis."""
    l = mat10()
    z = vec10()
    ok = int(1)
    tol = 1.0e-5 * m[0, 0]
    for a in range(size):
        for b in range(a + 1):
            s = m[a, b]
            for k in range(b):
                s -= l[a, k] * l[b, k]
            if a == b:
                if s <= tol:
                    ok = 0
                    s = 1.0
                l[a, a] = wp.sqrt(s)
            else:
                l[a, b] = s / l[b, b]
    if ok == 0:
        return z, ok
    # forward: L y = rhs; back: L^T z = y
    y = vec10()
    for a in range(size):
        s = rhs[a]
        for k in range(a):
            s -= l[a, k] * y[k]
        y[a] = s / l[a, a]
    for step in range(size):
        a = size - 1 - step
        s = y[a]
        for k in range(a + 1, size):
            s -= l[k, a] * z[k]
        z[a] = s / l[a, a]
    return z, ok


@wp.func
def solve_first_column(m: mat10, size: int):
    """z = M^-1 e_0 (solve_spd); z = 0 (so z[0] = 0) where M is not SPD to working precision."""
    e0 = vec10()
    e0[0] = 1.0
    z, ok = solve_spd(m, e0, size)
    if ok == 0:
        return vec10()
    return z


@wp.func
def interpolate_at(
    c: MAFLConstants,
    xg: wp.vec3,
    i: int,
    positions: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    count: int,
    scalar: wp.array[float],
    vector: wp.array[wp.vec3],
    use_scalar: int,
    use_vector: int,
):
    """Moving-least-squares value of the scalar and vector fields at grid point xg, from fluid point i and its
    fluid neighbours within fit_radius of xg: quadratic, else linear, else the weighted mean. Also returns the
    fit's support sum_j w_j / full_support (about 1 inside the fluid, 1/2 on a plane free surface or wall)."""
    inv = 1.0 / c.scale
    m = mat10()
    wsum = float(0.0)
    for k in range(count + 1):
        j = i
        if k < count:
            j = neighbors[k, i]
        if kinds[j] == FLUID:
            dx = (positions[j] - xg) * inv
            w = fit_weight(wp.length(dx), c.fit_radius * inv)
            if w > 0.0:
                p = fit_basis(dx, c.dim)
                m += wp.outer(p, p) * w
                wsum += w
    size = 6
    if c.dim == 3:
        size = 10
    z = solve_first_column(m, size)
    if z[0] == 0.0:
        z = solve_first_column(m, c.dim + 1)
    s = float(0.0)
    v = wp.vec3(0.0)
    if z[0] == 0.0:
        if wsum <= 0.0:  # no fluid point within fit_radius of xg: the point's own value
            if use_scalar != 0:
                s = scalar[i]
            if use_vector != 0:
                v = vector[i]
            return s, v, 0.0
        z = vec10()
        z[0] = 1.0 / wsum  # the weighted mean
    for k in range(count + 1):
        j = i
        if k < count:
            j = neighbors[k, i]
        if kinds[j] == FLUID:
            dx = (positions[j] - xg) * inv
            w = fit_weight(wp.length(dx), c.fit_radius * inv)
            if w > 0.0:
                a = wp.dot(fit_basis(dx, c.dim), z) * w
                if use_scalar != 0:
                    s += a * scalar[j]
                if use_vector != 0:
                    v += a * vector[j]
    return s, v, wsum / c.full_support


@wp.func
def face_value(scheme: int, limiter: int, courant: float, phi_u: float, phi_c: float, phi_d: float):
    """Value on the face between c (upstream) and d, with u upstream of c (module docstring).

    With `limiter`, Leonard's ULTIMATE (1991) bounds it in normalised variables phi~ = (phi - phi_u) /
    (phi_d - phi_u): upwind (phi_c) where c is a local extremum (phi~_c outside [0, 1]), else phi~_f clipped to
    [phi~_c, min(1, phi~_c / C)], which keeps the explicit update free of new extrema."""
    f = phi_c
    if scheme == SCHEME_QUICK:
        f = 0.75 * phi_c + 0.375 * phi_d - 0.125 * phi_u
    elif scheme == SCHEME_QUICKEST:
        f = (
            0.5 * (phi_d + phi_c)
            - 0.5 * courant * (phi_d - phi_c)
            - (1.0 - courant * courant) / 6.0 * (phi_d - 2.0 * phi_c + phi_u)
        )
    if limiter != 0 and scheme != SCHEME_UPWIND:
        span = phi_d - phi_u
        if span == 0.0:
            return phi_c
        tc = (phi_c - phi_u) / span
        if tc < 0.0 or tc > 1.0:
            return phi_c
        tf = (f - phi_u) / span
        tf = wp.clamp(tf, tc, wp.min(1.0, tc / courant))
        f = phi_u + tf * span
    return f


@wp.func
def convect_value(scheme: int, limiter: int, courant: float, phi_uu: float, phi_u: float, phi_c: float, phi_d: float):
    """phi_C - C (f_e - f_w) on the local grid UU, U, C, D."""
    f_e = face_value(scheme, limiter, courant, phi_u, phi_c, phi_d)
    f_w = face_value(scheme, limiter, courant, phi_uu, phi_u, phi_c)
    return phi_c - courant * (f_e - f_w)


@wp.kernel
def convect_mafl(
    c: MAFLConstants,
    positions: wp.array[wp.vec3],
    displacement: wp.array[wp.vec3],
    kinds: wp.array[wp.int8],
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    use_scalar: int,
    scalar: wp.array[float],
    use_vector: int,
    vector: wp.array[wp.vec3],
    scalar_out: wp.array[float],
    vector_out: wp.array[wp.vec3],
):
    """MAFL convection (paper section 3) of a scalar and/or a vector field for relocation d_i of every fluid
    point i (module docstring); gather from the fields at the Lagrangian positions into the *_out arrays."""
    i = wp.tid()
    if use_scalar != 0:
        scalar_out[i] = scalar[i]
    if use_vector != 0:
        vector_out[i] = vector[i]
    if kinds[i] != FLUID:
        return
    d = displacement[i]
    dist = wp.length(d)
    if dist == 0.0:
        return
    e = d / dist
    ds = wp.max(c.grid_spacing, dist)
    courant = dist / ds
    xi = positions[i]
    count = neighbor_counts[i]
    # Grid points outside the fluid (support below the threshold: beyond a free surface or inside a wall) have
    # no data to fit: they take the value of the grid node next to them on the point's side (zero gradient).
    s_c = float(0.0)
    v_c = wp.vec3(0.0)
    if use_scalar != 0:
        s_c = scalar[i]
    if use_vector != 0:
        v_c = vector[i]
    s_u, v_u, support = interpolate_at(
        c, xi + e * ds, i, positions, kinds, neighbors, count, scalar, vector, use_scalar, use_vector
    )
    if support < c.support_threshold:
        s_u = s_c
        v_u = v_c
    s_uu = s_u
    s_d = s_c
    v_uu = v_u
    v_d = v_c
    if c.scheme != SCHEME_UPWIND:
        s_uu, v_uu, support = interpolate_at(
            c, xi + e * (2.0 * ds), i, positions, kinds, neighbors, count, scalar, vector, use_scalar, use_vector
        )
        if support < c.support_threshold:
            s_uu = s_u
            v_uu = v_u
        s_d, v_d, support = interpolate_at(
            c, xi - e * ds, i, positions, kinds, neighbors, count, scalar, vector, use_scalar, use_vector
        )
        if support < c.support_threshold:
            s_d = s_c
            v_d = v_c
    if use_scalar != 0:
        scalar_out[i] = convect_value(c.scheme, c.limiter, courant, s_uu, s_u, s_c, s_d)
    if use_vector != 0:
        out = wp.vec3(0.0)
        for a in range(3):
            out[a] = convect_value(c.scheme, c.limiter, courant, v_uu[a], v_u[a], v_c[a], v_d[a])
        vector_out[i] = out


@wp.kernel
def compute_relocation(
    kinds: wp.array[wp.int8],
    positions: wp.array[wp.vec3],
    positions_previous: wp.array[wp.vec3],
    fraction: float,
    displacement: wp.array[wp.vec3],
):
    """MPS-MAFL relocation (paper section 3, Fig. 6): d_i = fraction (r_i^n - r_i) for fluid, 0 for walls.

    fraction 0: Lagrangian (no relocation), 1: Eulerian ("relocating to the previous positions")."""
    i = wp.tid()
    d = wp.vec3(0.0)
    if kinds[i] == FLUID and fraction > 0.0:
        d = (positions_previous[i] - positions[i]) * fraction
    displacement[i] = d


@wp.kernel
def relocate_points(
    kinds: wp.array[wp.int8],
    positions_previous: wp.array[wp.vec3],
    displacement: wp.array[wp.vec3],
    fraction: float,
    positions: wp.array[wp.vec3],
):
    """r_i <- r_i + d_i for fluid; Eulerian points (fraction 1) get r_i^n back bit for bit, not r_i + (r^n - r_i)."""
    i = wp.tid()
    if kinds[i] != FLUID:
        return
    if fraction == 1.0:
        positions[i] = positions_previous[i]
    else:
        positions[i] = positions[i] + displacement[i]
