"""The start of the nucleate boiling scene stepped two ways (issue 9, engineer C, docs/boiling.md "A robust start"):
whole steps at the solver's dt against advance_to frames (steps shortened to land on each frame time), with and
without the balanced start (NucleateBoilingOptions.balanced_start). Prints R_eq every frame and the largest
difference between the two steppings.

    PYTHONPATH=$PWD python tools/boiling_start.py --end-time 0.01 --frame-dt 0.002
"""

import argparse
import time

import numpy as np
import warp as wp

from warp_mps import MPSSolver, build_scene
from warp_mps.boiling import scene_params
from warp_mps.boiling_analysis import equivalent_radius

wp.config.log_level = wp.LOG_WARNING

parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--wall", type=float, default=110.0, help="T_w [C]")
parser.add_argument("--end-time", type=float, default=0.01)
parser.add_argument("--frame-dt", type=float, default=0.002)
parser.add_argument("--balanced", choices=("yes", "no", "both"), default="both")
parser.add_argument("--vent-fragments", action="store_true", help="bubble_keep_fragment_vapour = False (B's rule)")
args = parser.parse_args()


def radius(solver):
    b = solver.bubbles.bubbles
    return float(equivalent_radius(max(b.values(), key=lambda v: v.volume).volume)) if b else 0.0


def run(balanced: bool, whole: bool):
    p = scene_params(bubble_keep_fragment_vapour=not args.vent_fragments)
    scene = build_scene("nucleate_boiling", p, wall_temperature=273.15 + args.wall, balanced_start=balanced)
    s = MPSSolver(scene, p, device="cpu")
    frames = np.arange(1, int(round(args.end_time / args.frame_dt)) + 1) * args.frame_dt
    out, steps, lowest = [], 0, np.inf
    for t in frames:
        if whole:
            while s.time < t - 1e-12:
                s.step()
                steps += 1
                lowest = min(lowest, radius(s))
        else:
            s.advance_to(t, on_step=lambda _: None)
            steps = s.step_index
            lowest = min(lowest, radius(s))
        out.append((s.time, radius(s)))
    return np.array(out), steps, lowest


for balanced in {"yes": [True], "no": [False], "both": [True, False]}[args.balanced]:
    start = time.perf_counter()
    a, na, low_a = run(balanced, True)
    b, nb, low_b = run(balanced, False)
    print(f"balanced_start = {balanced} (T_w = {args.wall} C), {time.perf_counter() - start:.0f} s")
    for (ta, ra), (tb, rb) in zip(a, b, strict=True):
        print(
            f"  t = {1e3 * ta:6.3f} / {1e3 * tb:6.3f} ms: R_eq whole steps {1e3 * ra:.3f} mm, "
            f"advance_to {1e3 * rb:.3f} mm"
        )
    d = np.abs(a[:, 1] - b[:, 1])
    print(
        f"  max |difference| {1e3 * d.max():.3f} mm ({d.max() / np.maximum(a[:, 1], 1e-30)[d.argmax()]:.1%} of R_eq), "
        f"smallest R_eq seen (whole / advance_to frames) {1e3 * low_a:.3f} / {1e3 * low_b:.3f} mm, "
        f"steps {na} / {nb}"
    )
