"""The pressure projection's gain on a still lattice tank, mode by mode (issue 9 item 5's blocker, session 8;
docs/boiling.md, "Where the still tank's motion is").

One MPS step moves the fluid particles by the correction -dt^2/rho <grad P> (eq. 6), P from eq. 10 with the source
relaxation * rho / dt^2 (n* - n0) / n0. Linearised about a perfect lattice, a displacement field dx of the fluid gives
dn = D dx (eq. 5's weight, r_e = 2.1 l0), P = A^-1 (relaxation rho / dt^2) dn / n0 (eq. 8's matrix with the run's
unknowns: fluid and wall rows, not eq. 11's surface rows, dummies left out) and the correction -K dx with

    K = relaxation * G A^-1 D / n0,

G the gradient linearised about the hydrostatic pressure (eq. 6 with P_i replaced by the neighbourhood's minimum,
which on the still lattice is the particle two rows up). dt cancels. With the step's inertia, a mode of gain kappa
evolves as z_{n+1} = (1 - kappa)(2 z_n - z_{n-1}); it is damped for 0 < kappa < 4/3, and a kappa < 0 grows by
|lambda| = (1 - kappa/2) + sqrt(kappa^2/4 - kappa) a step (real root > 1). Prints the gains' range and the
worst mode, and plots the worst mode's displacements. The gravity's own term (the operators' change with position at
the hydrostatic pressure, ~dt^2 g / l0 a step) is left out.

    PYTHONPATH=$PWD python tools/projection_gain.py --width 20 --depth 40
    PYTHONPATH=$PWD python tools/projection_gain.py --width 20 --depth 40 --lid --radius-laplacian 2.1
    PYTHONPATH=$PWD python tools/projection_gain.py --width 20 --depth 40 --velocity-filter 0.1 [--filter-order 2]

With --velocity-filter it also prints the largest |lambda| of the whole linearised step (projection, then the
velocity filter M = I + EPS L, or I - EPS L^2 at order 2), and the share a step M takes of a smooth flow.
"""

import argparse
from types import SimpleNamespace

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

from warp_mps.params import MPSParams, lattice_constants  # noqa: E402

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--width", type=int, default=20, help="fluid columns")
parser.add_argument("--depth", type=int, default=40, help="fluid rows")
parser.add_argument("--lid", action="store_true", help="a wall on the water instead of a free surface")
parser.add_argument("--relaxation", type=float, default=0.2)
parser.add_argument("--radius-laplacian", type=float, default=4.0, help="r_e / l0 of eq. 8")
parser.add_argument("--plain-gradient", action="store_true", help="eq. 6 with P_i, not the minimum")
parser.add_argument(
    "--consistent",
    type=float,
    default=None,
    metavar="EPS",
    help="eq. 10's matrix D G / n0 + EPS A (the divergence of the gradient applied, plus EPS of eq. 8's), not A",
)
parser.add_argument(
    "--velocity-filter",
    type=float,
    default=0.0,
    metavar="EPS",
    help="also the whole step's growth with MPSParams.velocity_filter = EPS (the step's 4 nf x 4 nf matrix)",
)
parser.add_argument(
    "--filter-order", type=int, default=1, choices=(1, 2), help="MPSParams.velocity_filter_order: EPS L or -EPS L^2"
)
parser.add_argument(
    "--lattice", choices=("square", "triangular"), default="square", help="the particles' arrangement (walls too)"
)
parser.add_argument("--png", default="", help="plot of the worst mode")
args = parser.parse_args()

p = MPSParams(particle_spacing=1.0, radius_laplacian=args.radius_laplacian)
lat = lattice_constants(p)
RE_N, RE_G, RE_L = p.radius_number_density, p.radius_gradient, p.radius_laplacian
layers = int(np.ceil(max(RE_N, RE_G, RE_L)))

# lattice: fluid, then walls (kind 1 the first layer, 2 the dummies) on the sides, the bed and (--lid) the top
cells, kinds = [], []
if args.lattice == "square":
    for ix in range(-layers, args.width + layers):
        for iy in range(-layers, args.depth + (layers if args.lid else layers + 2)):
            inside_x, inside_y = 0 <= ix < args.width, 0 <= iy < args.depth
            if inside_x and inside_y:
                cells.append((ix + 0.5, iy + 0.5)), kinds.append(0)
                continue
            if args.lid:
                out = max(-ix - 1, ix - args.width, -iy - 1, iy - args.depth)
            else:
                if inside_x and iy >= args.depth:
                    continue  # open above the water
                out = max(-ix - 1, ix - args.width, -iy - 1)
            cells.append((ix + 0.5, iy + 0.5)), kinds.append(1 if out == 0 else 2)
else:  # triangular: the same area per particle (l0^2), rows a sqrt(3)/2 apart, every other row offset a/2
    a = np.sqrt(2.0 / np.sqrt(3.0))
    hy = 0.5 * np.sqrt(3.0) * a
    for jy in range(-int(layers / hy) - 2, int((args.depth + layers + 2) / hy) + 2):
        yy = (jy + 0.5) * hy
        for ix in range(-int(layers / a) - 2, int((args.width + layers) / a) + 2):
            xx = (ix + 0.5 + 0.5 * (jy % 2)) * a
            inside_x, inside_y = 0 <= xx < args.width, 0 <= yy < args.depth
            if inside_x and inside_y:
                cells.append((xx, yy)), kinds.append(0)
                continue
            if not args.lid and inside_x and yy >= args.depth:
                continue
            out = max(-xx, xx - args.width, -yy, yy - args.depth if args.lid else -1.0)  # [l0] outside the fluid
            if out <= layers:
                cells.append((xx, yy)), kinds.append(1 if out < 1.0 else 2)
    # eqs. 5-9's constants on this lattice (the square one's are lattice_constants')
    grid = np.array([((i + 0.5 * (j % 2)) * a, j * hy) for i in range(-6, 7) for j in range(-6, 7)])
    grid = grid - grid[np.argmin(np.linalg.norm(grid, axis=1))]
    rr0 = np.linalg.norm(grid, axis=1)
    rr0 = rr0[rr0 > 1e-9]

    def _sums(re):
        w = np.where(rr0 < re, re / rr0 - 1.0, 0.0)
        return w.sum(), (w * rr0**2).sum() / w.sum()

    lat = SimpleNamespace(
        n0_number_density=_sums(RE_N)[0],
        n0_gradient=_sums(RE_G)[0],
        n0_laplacian=_sums(RE_L)[0],
        lambda_laplacian=_sums(RE_L)[1],
    )
x = np.array(cells, float)
kinds = np.array(kinds)
tree = cKDTree(x)
pairs = tree.query_pairs(max(RE_N, RE_G, RE_L) + 1e-9, output_type="ndarray")
pairs = np.concatenate([pairs, pairs[:, ::-1]])
i_, j_ = pairs[:, 0], pairs[:, 1]
d = x[j_] - x[i_]
r = np.linalg.norm(d, axis=1)


def weight(r, re):
    return np.where(r < re, re / r - 1.0, 0.0)


# eq. 11 on the perfect lattice: n < beta n0 is a surface row (P = 0)
n = np.bincount(i_, weights=weight(r, RE_N), minlength=len(x))
surface = (kinds != 2) & (n < p.surface_threshold * lat.n0_number_density)
unknown = (kinds != 2) & ~surface
fluid = np.flatnonzero(kinds == 0)
fpos = -np.ones(len(x), int)
fpos[fluid] = np.arange(len(fluid))
upos = -np.ones(len(x), int)
upos[np.flatnonzero(unknown)] = np.arange(unknown.sum())
nf, nu = len(fluid), int(unknown.sum())

# D: dn_i = sum_j w'(r) r_hat . (dx_j - dx_i), w' = -r_e / r^2, for the unknown rows i
D = np.zeros((nu, 2 * nf))
near = r < RE_N
for a, b, dd, rr in zip(i_[near], j_[near], d[near], r[near], strict=True):
    if upos[a] < 0:
        continue
    g = -RE_N / rr**2 * dd / rr
    if fpos[b] >= 0:
        D[upos[a], 2 * fpos[b] : 2 * fpos[b] + 2] += g
    if fpos[a] >= 0:
        D[upos[a], 2 * fpos[a] : 2 * fpos[a] + 2] -= g
# A: eq. 8's matrix over the unknowns (dummies out, surface neighbours known at 0)
A = np.zeros((nu, nu))
coef = 2.0 * p.dim / (lat.lambda_laplacian * lat.n0_laplacian)
lap = (r < RE_L) & (kinds[j_] != 2)
for a, b, rr in zip(i_[lap], j_[lap], r[lap], strict=True):
    if upos[a] < 0:
        continue
    w = coef * weight(rr, RE_L)
    A[upos[a], upos[a]] += w
    if upos[b] >= 0:
        A[upos[a], upos[b]] -= w
# G: eq. 6 at the fluid particles, linear in dP; P_min's particle from the hydrostatic P0 = rho g (top - y)
top = args.depth if not args.lid else args.depth + 1.0
p0 = np.where(unknown, top - x[:, 1], 0.0)
G = np.zeros((2 * nf, nu))
grad = (r < RE_G) & (kinds[j_] != 2)
lowest = {}
for a, b in zip(i_[grad], j_[grad], strict=True):
    if fpos[a] >= 0 and not args.plain_gradient and p0[b] < p0[lowest.get(a, a)] - 1e-12:
        lowest[a] = b
for a, b, dd, rr in zip(i_[grad], j_[grad], d[grad], r[grad], strict=True):
    if fpos[a] < 0:
        continue
    g = (p.dim / lat.n0_gradient) * weight(rr, RE_G) * dd / rr**2
    m = lowest.get(a, a)
    if upos[b] >= 0:
        G[2 * fpos[a] : 2 * fpos[a] + 2, upos[b]] += g
    if upos[m] >= 0:
        G[2 * fpos[a] : 2 * fpos[a] + 2, upos[m]] -= g
if args.consistent is not None:  # an exact projection of the applied gradient, stabilised by EPS of eq. 8
    A = D @ G / lat.n0_number_density + args.consistent * A
K = args.relaxation * G @ np.linalg.solve(A, D) / lat.n0_number_density
kappa, modes = np.linalg.eig(K)
worst = int(np.argmin(kappa.real))
xf = x[fluid]
k = kappa[worst]
grow = abs((1 - k / 2) + np.sqrt(k * k / 4 - k))
print(
    f"{nf} fluid, {nu} unknowns ({'lid' if args.lid else 'free surface'}), relaxation {args.relaxation}, "
    f"r_e(lap) {RE_L} l0, {'plain' if args.plain_gradient else 'minimum-pressure'} gradient"
)
print(f"gains: real part {kappa.real.min():+.4g} .. {kappa.real.max():+.4g}; {int((kappa.real < -1e-9).sum())} below 0")
print(f"worst gain {k:.4g}: |lambda| = {grow:.5f} a step")
if args.velocity_filter > 0.0:
    # the filter's matrix on the fluid's velocities (kernels.correction.filter_laplacian): (L u)_i =
    # sum_j w (1/S_i + 1/S_j) / 2 (u_j - u_i) over the fluid neighbours, S the sum of w; M = I + EPS L or I - EPS L^2
    ff = (r < RE_N) & (fpos[i_] >= 0) & (fpos[j_] >= 0)
    fi, fj, fw = fpos[i_[ff]], fpos[j_[ff]], weight(r[ff], RE_N)
    S = np.bincount(fi, weights=fw, minlength=nf)
    C = np.zeros((nf, nf))
    np.add.at(C, (fi, fj), 0.5 * fw * (1.0 / S[fi] + 1.0 / S[fj]))
    L1 = C - np.diag(C.sum(axis=1))
    L = np.kron(L1, np.eye(2))  # the same on both velocity components
    I2 = np.eye(2 * nf)
    M = I2 + args.velocity_filter * L if args.filter_order == 1 else I2 - args.velocity_filter * L @ L

    def step_growth(M):
        # state (z_n, v_n = z_n - z_{n-1}): z' = (I - K)(z + v), v' = M (z' - z), z'' = z + v'
        T = np.block([[I2 - M @ K, M @ (I2 - K)], [-M @ K, M @ (I2 - K)]])
        return float(np.abs(np.linalg.eigvals(T)).max())

    print(
        f"whole step, largest |lambda|: {step_growth(I2):.5f} without the filter, {step_growth(M):.5f} with "
        f"velocity_filter {args.velocity_filter} (order {args.filter_order})"
    )
    # what the filter does to a smooth flow: a vertical velocity sin(k x) across the tank, a step's loss
    for wavelength in (4, 8, 16, 32):
        u = np.zeros(2 * nf)
        u[1::2] = np.sin(2 * np.pi * xf[:, 0] / wavelength)
        print(f"  sin(2 pi x / {wavelength} l0): the filter takes {1 - (u @ M @ u) / (u @ u):.3e} of it a step")
mode = modes[:, worst].real.reshape(-1, 2)
parity = 1 - 2 * (np.floor(xf[:, 0]).astype(int) % 2)
row_half = np.floor(xf[:, 1]).astype(int) * 2 + (xf[:, 0] > 0.5 * args.width)  # as tools/still_tank_pressure.py
alt = np.abs(np.bincount(row_half, weights=mode[:, 1] * parity)).sum()
print(
    f"worst mode: column-alternating share of its v_y {alt / np.abs(mode[:, 1]).sum():.2f}, "
    f"its largest displacement at x = {xf[np.argmax(np.linalg.norm(mode, axis=1)), 0]:.1f}, y = "
    f"{xf[np.argmax(np.linalg.norm(mode, axis=1)), 1]:.1f} (l0; fluid 0..{args.width} x 0..{args.depth})"
)
if args.png:
    fig, ax = plt.subplots(figsize=(4, 6))
    ax.quiver(xf[:, 0], xf[:, 1], mode[:, 0], mode[:, 1], np.linalg.norm(mode, axis=1), scale=None)
    ax.set_aspect("equal")
    ax.set_title(f"worst mode, gain {k.real:.3g}")
    fig.savefig(args.png, dpi=100)
