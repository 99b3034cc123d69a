"""Time the dam-break step on a device: `python tools/time_dam_break.py --device cuda:0 --resolution 100`.

Runs to --end-time, then reports the median wall time per step over the last half of the run (the
first steps include kernel compilation), CG iterations, and the front against Martin & Moyce where
the run reaches T = 3. A quick record for issue notes; the full benchmark is the bench issue's.
"""

import argparse
import json
import math
import time

import numpy as np
import warp as wp

import warp_mps
from warp_mps.analysis import compare_with_reference, dam_break_front, load_reference

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--device", default=None)
parser.add_argument("--resolution", type=int, default=100, help="a / l0")
parser.add_argument("--dim", type=int, default=2)
parser.add_argument("--end-time", type=float, default=0.28, help="[s] (T = 3.2 at 0.276 s)")
parser.add_argument("--assets", default=None, help="folder of the Martin & Moyce CSVs")
args = parser.parse_args()
wp.config.log_level = wp.LOG_WARNING

a = 0.146
params = warp_mps.MPSParams(dim=args.dim, particle_spacing=a / args.resolution)
options = {"depth": 0.146 / 2} if args.dim == 3 else {}
scene = warp_mps.build_scene("dam_break", params, **options)
solver = warp_mps.MPSSolver(scene, params, device=args.device)
times, iters, T, Z = [], [], [], []
t_scale = math.sqrt(2 * params.gravity / scene.info["column_width"])
next_frame = 0.0
while solver.time < args.end_time:
    wp.synchronize_device(solver.device)
    t0 = time.perf_counter()
    st = solver.step()
    wp.synchronize_device(solver.device)
    times.append(time.perf_counter() - t0)
    iters.append(st.cg_iterations)
    if solver.time >= next_frame:
        snap = solver.snapshot()
        T.append(solver.time * t_scale)
        front = dam_break_front(snap["positions"], snap["kinds"], params.particle_spacing)
        Z.append(front / scene.info["column_width"])
        next_frame += args.end_time / 60
half = len(times) // 2
result = {
    "device": str(solver.device),
    "device_name": wp.get_device(solver.device).name,
    "dim": args.dim,
    "a_over_l0": args.resolution,
    "particles": scene.particle_count,
    "fluid": scene.fluid_count,
    "steps": len(times),
    "median_ms_per_step": 1e3 * float(np.median(times[half:])),
    "p10_p90_ms": [1e3 * float(np.percentile(times[half:], q)) for q in (10, 90)],
    "mean_cg_iterations": float(np.mean(iters)),
    "total_s": float(np.sum(times)),
}
if args.dim == 2 and T and max(T) >= 3.0:
    ref = load_reference("martin_moyce_1952_front_n2.csv", args.assets)
    result["front"] = compare_with_reference(np.array([0.0] + T), np.array([1.0] + Z), ref, 3.0)
print(json.dumps(result))
