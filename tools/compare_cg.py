"""Own device PCG against warp.optim.linear.cg on the same assembled pressure matrix (eq. 10).

`python tools/compare_cg.py --device cpu --resolution 100`: still water with resolution x resolution fluid
particles, one step through assembly, then both solvers from x = 0 to the same relative tolerance.
Median of --repeat solves after one warm-up each.
"""

import argparse
import json
import time

import numpy as np
import scipy.sparse
import warp as wp
import warp.optim.linear as wpl
import warp.sparse as wps

import warp_mps

parser = argparse.ArgumentParser()
parser.add_argument("--device", default="cpu")
parser.add_argument("--resolution", type=int, default=100)
parser.add_argument("--repeat", type=int, default=5)
parser.add_argument("--tolerance", type=float, default=1e-6)
args = parser.parse_args()
wp.config.log_level = wp.LOG_WARNING

params = warp_mps.MPSParams(particle_spacing=1.0 / args.resolution, cg_tolerance=args.tolerance)
scene = warp_mps.build_scene("still_water", params, water_depth=1.0, tank_width=1.0, tank_height=1.1)
s = warp_mps.MPSSolver(scene, params, device=args.device)
dt = 1e-3
s._build_neighbors()
s._set_time_step(dt)
s._apply_explicit_forces()
s._compute_number_density()
s._detect_free_surface()
s._assemble_pressure()

# the same matrix as BSR (1x1 blocks) from the neighbour-list slots
nbr = s.matrix_columns.numpy().T  # slot-major [slot, row]
cnt = s.matrix_counts.numpy()
off = s.off_diagonal.numpy().T
n = s.particle_count
rows = np.repeat(np.arange(n), cnt)
cols = np.concatenate([nbr[i, : cnt[i]] for i in range(n)])
vals = np.concatenate([off[i, : cnt[i]] for i in range(n)])
keep = vals != 0.0
rows = np.concatenate([rows[keep], np.arange(n)])
cols = np.concatenate([cols[keep], np.arange(n)])
vals = np.concatenate([vals[keep], s.diagonal.numpy()])
dev = s.device
A = wps.bsr_from_triplets(
    n,
    n,
    wp.array(rows.astype(np.int32), device=dev),
    wp.array(cols.astype(np.int32), device=dev),
    wp.array(vals.astype(np.float32), device=dev),
)
M = wpl.preconditioner(A, "diag")
A_host = scipy.sparse.csr_matrix((vals.astype(np.float64), (rows, cols)), shape=(n, n))
b = s.rhs


def own():
    s.pcg.x.zero_()
    r = s.pcg.solve(
        s.matrix_columns,
        s.matrix_counts,
        s.off_diagonal,
        s.diagonal,
        s.inv_diagonal,
        b,
        tolerance=args.tolerance,
        max_iterations=5000,
        check_every=params.cg_check_every,
    )
    return r.iterations, true_residual(s.pcg.x)


x = wp.zeros(n, dtype=float, device=dev)


def builtin():
    x.zero_()
    it, res, atol = wpl.cg(A, b, x, tol=args.tolerance, maxiter=5000, M=M, check_every=10, use_cuda_graph=False)
    iterations = int(it.numpy()[0]) if hasattr(it, "numpy") else int(it)
    return iterations, true_residual(x)


def true_residual(x_dev) -> float:
    """||b - A x|| / ||b|| in float64 on the host, the same measure for both solvers."""
    bb = b.numpy().astype(np.float64)
    return float(np.linalg.norm(bb - A_host @ x_dev.numpy().astype(np.float64)) / np.linalg.norm(bb))


out = {"device": str(dev), "unknowns": int(((scene.kinds != 2) & (s.free_surface.numpy() == 0)).sum()), "rows": n}
for name, fn in (("own_pcg", own), ("warp.optim.linear.cg", builtin)):
    fn()
    times = []
    for _ in range(args.repeat):
        wp.synchronize_device(dev)
        t0 = time.perf_counter()
        it, res = fn()
        wp.synchronize_device(dev)
        times.append(time.perf_counter() - t0)
    out[name] = {"median_s": float(np.median(times)), "iterations": it, "relative_residual": res}
print(json.dumps(out))
