import hashlib, warp as wp; wp.config.log_level=wp.LOG_WARNING
import warp_mps
from warp_mps import MPSParams, MPSSolver, build_scene
for scene, kw in (("dam_break", {}), ("still_water", {})):
    p = MPSParams(particle_spacing=0.146 / 10 if scene == "dam_break" else 0.01)
    s = MPSSolver(build_scene(scene, p), p, device="cpu")
    for _ in range(200):
        s.step()
    sn = s.snapshot()
    h = hashlib.sha256()
    for k in ("positions", "velocities", "pressure", "number_density", "free_surface"):
        h.update(sn[k].tobytes())
    print(warp_mps.__file__, scene, s.time, h.hexdigest()[:16])
