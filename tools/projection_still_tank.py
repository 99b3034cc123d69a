"""A still tank stepped by a small independent numpy MPS (gravity, eq. 10, eq. 6; no viscosity or collisions), with
eq. 10's matrix either the paper's Laplacian (eq. 8, r_e = 4 l0; eq. 6 with the minimum pressure, P >= 0) or the
exact projection D G of tools/projection_gain.py (the density response of the gradient applied; eq. 6 with P_i,
r_e = 2.1 l0 throughout). Session 8, docs/boiling.md "Where the still tank's motion is": does the D G step keep
still water still where the paper's grows its column-alternating mode?

    PYTHONPATH=$PWD python tools/projection_still_tank.py --matrix laplacian --end-time 0.2
    PYTHONPATH=$PWD python tools/projection_still_tank.py --matrix exact --surface-deficit drop --end-time 0.2

Water 958 kg/m^3, l0 = 2 mm, tank --width x --depth lattice cells, walls 4 layers (the first solved), dt fixed.
Prints max |u| and the pressure over the middle third of the depth against rho g (h - y) every --every steps.
"""

import argparse
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from warp_mps.params import MPSParams, lattice_constants

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--matrix", choices=("laplacian", "exact"), default="laplacian")
parser.add_argument(
    "--gradient",
    choices=("paper", "adjoint", "adjoint-walls"),
    default="paper",
    help="with --matrix laplacian: eq. 6 with the minimum pressure (paper), or c D^T P, the adjoint of eq. 5's "
    "density response (sum_j (P_i + P_j) r_e r_ij / r^3, dummies and surface rows at P_j = 0; c = d / sum r_e / r "
    "on the lattice), for which the linearised projection has no negative gain; adjoint-walls: the same sum with each "
    "dummy at its nearest wall row's P (the hydrostatic balance at the walls; no longer exactly the adjoint)",
)
parser.add_argument("--width", type=int, default=20)
parser.add_argument("--depth", type=int, default=75)
parser.add_argument("--dt", type=float, default=2.0e-4)
parser.add_argument("--end-time", type=float, default=0.2)
parser.add_argument("--relaxation", type=float, default=0.2)
parser.add_argument("--every", type=int, default=100)
parser.add_argument(
    "--velocity-filter",
    type=float,
    default=0.0,
    metavar="EPS",
    help="after the correction, u_i += EPS sum_j w (u_j - u_i) / sum_j w over fluid neighbours (r_e = 2.1 l0)",
)
parser.add_argument(
    "--surface-deficit",
    choices=("keep", "drop"),
    default="keep",
    help="the n* deficit of rows next to a surface row: in eq. 10's source (keep, the paper's) or max(n* - n0, 0)",
)
args = parser.parse_args()

L0, RHO, G_ACC = 0.002, 958.0, 9.81
p = MPSParams(particle_spacing=L0)
lat = lattice_constants(p)
RE_N, RE_G, RE_L = 2.1 * L0, 2.1 * L0, (4.0 if args.matrix == "laplacian" else 2.1) * L0
N0 = lat.n0_number_density
N0_G = lat.n0_gradient
if args.matrix == "laplacian":
    COEF = 2.0 * 2 / (lat.lambda_laplacian * lat.n0_laplacian)
layers = 4
cells, kinds = [], []
for ix in range(-layers, args.width + layers):
    for iy in range(-layers, args.depth + 6):
        inside_x, inside_y = 0 <= ix < args.width, 0 <= iy < args.depth
        if inside_x and inside_y:
            cells.append((ix, iy)), kinds.append(0)
        elif not (inside_x and iy >= args.depth):
            out = max(-ix - 1, ix - args.width, -iy - 1)
            cells.append((ix, iy)), kinds.append(1 if out == 0 else 2)
x = (np.array(cells, float) + 0.5) * L0
kinds = np.array(kinds)
fluid = kinds == 0
v = np.zeros_like(x)
reach = max(RE_N, RE_G, RE_L)


def weight(r, re):
    return np.where(r < re, re / np.maximum(r, 1e-12) - 1.0, 0.0)


def density_response(i, j, d, r, unknown, uidx, nu, n):
    """D: dn_i = sum_j w'(r) r_hat . (dx_j - dx_i) over the unknown rows, w' = -r_e / r^2; only fluid moves."""
    sel = (r < RE_N) & unknown[i]
    di, dj, dd, dr = i[sel], j[sel], d[sel], r[sel]
    g = (-RE_N / dr**2)[:, None] * dd / dr[:, None]
    rows, cols, vals = [], [], []
    for axis in (0, 1):
        for who, sign in ((dj, 1.0), (di, -1.0)):
            keep = kinds[who] == 0
            rows.append(uidx[di][keep]), cols.append(2 * who[keep] + axis), vals.append(sign * g[keep, axis])
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nu, 2 * n))


# c of the adjoint gradient: c D^T P is exact for a linear P on the lattice, c = d / sum_j r_e / r_j
_lattice = np.array([(a, b) for a in range(-3, 4) for b in range(-3, 4) if (a, b) != (0, 0)], float)
_lr = np.linalg.norm(_lattice, axis=1)
ADJOINT_C = 2.0 / np.where(_lr < RE_N / L0, (RE_N / L0) / _lr, 0.0).sum()


DUMMY = np.flatnonzero(kinds == 2)
NEAREST_WALL = np.flatnonzero(kinds == 1)[cKDTree(x[kinds == 1]).query(x[DUMMY])[1]]


def step(x, v, dt):
    v = v.copy()
    v[fluid, 1] -= G_ACC * dt
    xs = x + v * dt * fluid[:, None]
    pairs = cKDTree(xs).query_pairs(reach, output_type="ndarray")
    i, j = np.concatenate([pairs[:, 0], pairs[:, 1]]), np.concatenate([pairs[:, 1], pairs[:, 0]])
    d = xs[j] - xs[i]
    r = np.linalg.norm(d, axis=1)
    n = np.bincount(i, weights=weight(r, RE_N), minlength=len(xs))
    unknown = (kinds != 2) & (n >= p.surface_threshold * N0)
    uidx = -np.ones(len(xs), int)
    uidx[unknown] = np.arange(unknown.sum())
    deviation = (n - N0) / N0
    if args.surface_deficit == "drop":
        # a surface row inside r_e cuts the row's kernel (-0.76 % one l0 under a flat surface): that deficit is no
        # expansion, and the exact projection chases it with the pressure (kept: 8.7 m/s and P ~ -700 rho g h at step 8)
        surface = (kinds != 2) & ~unknown
        near = np.zeros(len(xs), bool)
        np.logical_or.at(near, i[(r < RE_N) & surface[j]], True)
        deviation = np.where(near, np.maximum(deviation, 0.0), deviation)
    rhs = args.relaxation * RHO / dt**2 * deviation[unknown]
    full = np.zeros(len(xs))
    if args.matrix == "exact":
        # eq. 6's gradient matrix over the unknown pressures (surface rows P = 0, dummies out): rows 2 per particle
        sel = (r < RE_G) & (kinds[j] != 2) & (kinds[i] == 0)
        gi, gj, gd, gr = i[sel], j[sel], d[sel], r[sel]
        c = (2.0 / N0_G) * weight(gr, RE_G)[:, None] * gd / gr[:, None] ** 2  # per pair, times (P_j - P_i)
        rows, cols, vals = [], [], []
        for axis in (0, 1):
            for who, sign in ((gj, 1.0), (gi, -1.0)):
                keep = uidx[who] >= 0
                rows.append(2 * gi[keep] + axis), cols.append(uidx[who][keep]), vals.append(sign * c[keep, axis])
        Gm = sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(2 * len(xs), len(rhs))
        )
        Dm = density_response(i, j, d, r, unknown, uidx, len(rhs), len(xs))
        A = (Dm @ Gm).tocsc() / N0
        pressure = spla.spsolve(A, rhs)
        grad = (Gm @ pressure).reshape(-1, 2)
        full[unknown] = pressure
    else:
        sel = (r < RE_L) & (kinds[j] != 2) & unknown[i]
        li, lj, lw = i[sel], j[sel], COEF * weight(r[sel], RE_L)
        diag = np.bincount(uidx[li], weights=lw, minlength=len(rhs))
        off = uidx[lj] >= 0
        A = sp.csr_matrix(
            (
                np.concatenate([diag, -lw[off]]),
                (
                    np.concatenate([np.arange(len(rhs)), uidx[li][off]]),
                    np.concatenate([np.arange(len(rhs)), uidx[lj][off]]),
                ),
            ),
            shape=(len(rhs), len(rhs)),
        )
        full[unknown] = np.maximum(spla.spsolve(A.tocsc(), rhs), 0.0)
        if args.gradient == "adjoint":
            grad = ADJOINT_C * (density_response(i, j, d, r, unknown, uidx, len(rhs), len(xs)).T @ full[unknown])
            grad = grad.reshape(-1, 2)
        elif args.gradient == "adjoint-walls":
            ptilde = full.copy()
            ptilde[DUMMY] = full[NEAREST_WALL]
            s = (r < RE_N) & (kinds[i] == 0)
            pair = (full[i[s]] + ptilde[j[s]]) * RE_N / r[s] ** 3
            grad = np.zeros_like(xs)
            np.add.at(grad, i[s], ADJOINT_C * pair[:, None] * d[s])
        else:
            # the minimum pressure among i and its non-dummy neighbours within r_e (eq. 6, textbook)
            sel2 = (r < RE_G) & (kinds[j] != 2)
            pmin = full.copy()
            np.minimum.at(pmin, i[sel2], full[j[sel2]])
            s = (r < RE_G) & (kinds[j] != 2) & (kinds[i] == 0)
            contrib = ((full[j[s]] - pmin[i[s]]) * (2.0 / N0_G) * weight(r[s], RE_G) / r[s] ** 2)[:, None] * d[s]
            grad = np.zeros_like(xs)
            np.add.at(grad, i[s], contrib)
    du = -dt / RHO * grad * fluid[:, None]
    if args.velocity_filter > 0.0:
        # a grid-scale velocity filter (XSPH-like): an alternating column mode is damped by ~EPS a step, a smooth
        # flow of wavenumber k by ~EPS (k l0)^2 (kept off the walls: fluid neighbours only, so it adds no wall drag)
        u = v + du
        s = (r < RE_N) & fluid[i] & fluid[j]
        w = weight(r[s], RE_N)
        total = np.zeros_like(u)
        np.add.at(total, i[s], w[:, None] * (u[j[s]] - u[i[s]]))
        wsum = np.bincount(i[s], weights=w, minlength=len(u))
        du = du + args.velocity_filter * total / np.maximum(wsum, 1e-30)[:, None] * fluid[:, None]
    return xs + du * dt, v + du, full, unknown


t, k = 0.0, 0
start = time.perf_counter()
print(
    f"{args.matrix} ({args.gradient} gradient): {fluid.sum()} fluid, {len(x)} particles, dt {args.dt} s, "
    f"relaxation {args.relaxation}, "
    f"surface deficit {args.surface_deficit}, velocity filter {args.velocity_filter}"
)
while t < args.end_time - 1e-12:
    x, v, pressure, unknown = step(x, v, args.dt)
    t, k = t + args.dt, k + 1
    speed = np.linalg.norm(v[fluid], axis=1).max()
    if k % args.every == 0 or speed > 5.0:
        top = np.sort(x[fluid, 1])[-args.width :].mean() + 0.5 * L0
        band = fluid & (x[:, 1] > top / 3) & (x[:, 1] < 2 * top / 3)
        ratio = pressure[band] / (RHO * G_ACC * (top - x[band, 1]))
        print(
            f"t = {t:.3f} s: max |u| {speed:.4f} m/s, band P / rho g (h - y) {ratio.mean():.4f} "
            f"(scatter {ratio.std():.4f})"
        )
        if speed > 5.0:
            print("stopped: a fluid speed above 5 m/s")
            break
print(f"{k} steps in {time.perf_counter() - start:.0f} s")
