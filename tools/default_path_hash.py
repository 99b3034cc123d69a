"""Hash of the default step's state after 200 steps (dam break a/l0 = 10, still water l0 = 1 cm) on the CPU.

Run it with PYTHONPATH pointing at two checkouts to show that a change leaves the default path bit-identical:
    PYTHONPATH=/work/main python tools/default_path_hash.py; PYTHONPATH=$PWD python tools/default_path_hash.py
"""

import hashlib

import warp as wp

import warp_mps
from warp_mps import MPSParams, MPSSolver, build_scene

wp.config.log_level = wp.LOG_WARNING

for scene, spacing in (("dam_break", 0.146 / 10), ("still_water", 0.01)):
    p = MPSParams(particle_spacing=spacing)
    solver = MPSSolver(build_scene(scene, p), p, device="cpu")
    for _ in range(200):
        solver.step()
    snap = solver.snapshot()
    h = hashlib.sha256()
    for key in ("positions", "velocities", "pressure", "number_density", "free_surface"):
        h.update(snap[key].tobytes())
    print(warp_mps.__file__, scene, f"t = {solver.time:.6f} s", h.hexdigest()[:16])
