"""Dam break at a/l0 = RES to T [s] for each Courant number C (neighbor_skin = max(0.5, 2 C)): stable or the
SimulationDiverged (docs/stability.md). Usage: python tools/courant_sweep.py RES T TIME_STEP_MAX C [C ...]"""

import sys
import time

import numpy as np
import warp as wp

from warp_mps import MPSParams, MPSSolver, SimulationDiverged, build_scene

wp.config.log_level = wp.LOG_WARNING
res, end, dt_max = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
for courant in [float(c) for c in sys.argv[4:]]:
    p = MPSParams(
        particle_spacing=0.146 / res, courant=courant, neighbor_skin=max(0.5, 2 * courant), time_step_max=dt_max
    )
    s = MPSSolver(build_scene("dam_break", p), p, device="cpu")
    start = time.perf_counter()
    try:
        while s.time < end - 1e-12:
            s.advance_to(min(end, s.time + 0.05))
        outcome = "stable"
    except SimulationDiverged as err:
        outcome = f"DIVERGED step {err.step} t {err.time:.4g}: {err.cause[:90]}"
    x = s.positions.numpy()[s.scene.kinds == 0]
    print(
        f"a/l0={res} C={courant} skin={p.neighbor_skin} time_step_max={dt_max} T={end}: {outcome}; "
        f"steps {s.step_index} "
        f"wall {time.perf_counter() - start:.1f}s fluid {len(x)} finite {np.isfinite(x).all()}",
        flush=True,
    )
