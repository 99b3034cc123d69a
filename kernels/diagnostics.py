"""Per-step health checks feeding the divergence guard (DESIGN.md, Errors)."""

import warp as wp

from .constants import FLUID

wp.set_module_options({"enable_backward": False})


@wp.kernel
def reduce_step_health(
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
    pressure: wp.array[float],
    kinds: wp.array[wp.int8],
    domain_lower: wp.vec3,
    domain_upper: wp.vec3,
    max_speed: wp.array[float],
    counters: wp.array[wp.int32],
):
    """max_speed[0] = max |u| of fluid; counters: [0] non-finite values, [1] fluid outside the domain.

    Max and integer sums are order-independent, so the result is deterministic despite atomics.
    """
    i = wp.tid()
    if kinds[i] != FLUID:
        return
    x = positions[i]
    v = velocities[i]
    finite = wp.isfinite(x) and wp.isfinite(v) and wp.isfinite(pressure[i])
    if not finite:
        wp.atomic_add(counters, 0, 1)
        return
    wp.atomic_max(max_speed, 0, wp.length(v))
    outside = int(0)
    for d in range(3):
        if x[d] < domain_lower[d] or x[d] > domain_upper[d]:
            outside = 1
    if outside != 0:
        wp.atomic_add(counters, 1, 1)
