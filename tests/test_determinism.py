"""Two identical runs are bit-identical (gather-only kernels; atomics only for max and integer counts)."""

import numpy as np

from warp_mps import MPSParams, MPSSolver, build_scene


def run(device, steps=40, **changes):
    p = MPSParams(particle_spacing=0.146 / 10, **changes)
    solver = MPSSolver(build_scene("dam_break", p), p, device=device)
    for _ in range(steps):
        solver.step()
    return solver.snapshot(), solver.time


def test_identical_runs_are_bit_identical(device):
    a, ta = run(device)
    b, tb = run(device)
    assert ta == tb
    for key in ("positions", "velocities", "pressure", "number_density", "free_surface"):
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_stage_graphs_change_nothing(device):
    # The captured stage graphs replay the same kernels in the same order with dt read from the device,
    # so a run with them equals a run of direct launches bit for bit (wave maker included: its wall motion
    # is launched outside the graphs).
    a, ta = run(device, stage_graphs=True)
    b, tb = run(device, stage_graphs=False)
    assert ta == tb
    for key in ("positions", "velocities", "pressure", "number_density", "free_surface"):
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
