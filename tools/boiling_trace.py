"""Per-step trace of the nucleate boiling scene's start (issue 9, engineer C; docs/boiling.md, "A robust start"): every
fourth step (and every step with more than one bubble), the three largest bubbles' R_eq, p_b - p_h, vapour mass m_v,
V_eq / V_b and the count of their surface rows.

    PYTHONPATH=$PWD python tools/boiling_trace.py --end-time 0.005                       # the scene as it is
    PYTHONPATH=$PWD python tools/boiling_trace.py --end-time 0.005 --vent-fragments      # slivers vent (B's rule)
    PYTHONPATH=$PWD python tools/boiling_trace.py --end-time 0.005 --set bubble_stiffness=5000
"""

import argparse

import warp as wp

from warp_mps import MPSSolver, build_scene
from warp_mps.boiling import scene_params
from warp_mps.boiling_analysis import equivalent_radius

wp.config.log_level = wp.LOG_WARNING

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--wall", type=float, default=110.0, help="T_w [C]")
parser.add_argument("--end-time", type=float, default=0.005)
parser.add_argument("--unbalanced-start", action="store_true")
parser.add_argument("--vent-fragments", action="store_true")
parser.add_argument("--set", action="append", default=[], help="MPSParams KEY=VALUE (float)")
args = parser.parse_args()

changes = {k: float(v) for k, v in (a.split("=", 1) for a in args.set)}
p = scene_params(bubble_keep_fragment_vapour=not args.vent_fragments, **changes)
scene = build_scene(
    "nucleate_boiling", p, wall_temperature=273.15 + args.wall, balanced_start=not args.unbalanced_start
)
s = MPSSolver(scene, p, device="cpu")
while s.time < args.end_time:
    s.step()
    bubbles = s.bubbles.bubbles
    if s.step_index % 4 and len(bubbles) == 1:
        continue
    out = [f"{1e3 * s.time:6.3f} ms", f"n={len(bubbles)}"]
    for b in sorted(bubbles.values(), key=lambda b: -b.volume)[:3]:
        ph = s.bubbles.hydrostatic_pressure(b.centroid[1])
        out.append(
            f"R={1e3 * equivalent_radius(b.volume):.3f} dp={b.pressure - ph:7.1f} mv={b.vapour_mass * 1e9:.2f}e-9 "
            f"veq/v={b.equilibrium_volume / b.volume:.3f} rows={b.surface_count}"
        )
    print(" ".join(out), flush=True)
