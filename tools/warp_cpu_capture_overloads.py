"""Warp 1.19 CPU graph capture replays the wrong overload of a generic kernel (found in issue 5's multigrid).

`python tools/warp_cpu_capture_overloads.py`: one generic kernel launched twice in one wp.ScopedCapture on the
CPU, with a float32 and then a float64 first argument. Launched directly both outputs are [2, 4, 6, 8, 10];
replayed from the graph the first output is garbage (the float32 input read as float64), while each launch alone
replays exactly. kernels/multigrid.py therefore uses separate kernels where the float64 CG would need two overloads.
"""

from typing import Any

import numpy as np
import warp as wp

wp.config.log_level = wp.LOG_WARNING


@wp.kernel
def scale(a: wp.array(dtype=Any), b: wp.array(dtype=Any), out: wp.array(dtype=Any)):
    i = wp.tid()
    out[i] = type(out[i])(a[i]) * b[i]


n = 5
a32 = wp.array(np.arange(n) + 1.0, dtype=wp.float32, device="cpu")
a64 = wp.array(np.arange(n) + 1.0, dtype=wp.float64, device="cpu")
b = wp.array(np.full(n, 2.0), dtype=wp.float64, device="cpu")
out32 = wp.zeros(n, dtype=wp.float64, device="cpu")
out64 = wp.zeros(n, dtype=wp.float64, device="cpu")


def run():
    wp.launch(scale, dim=n, inputs=[a32, b], outputs=[out32], device="cpu")
    wp.launch(scale, dim=n, inputs=[a64, b], outputs=[out64], device="cpu")


run()
print("direct", out32.numpy(), out64.numpy())
out32.zero_()
out64.zero_()
with wp.ScopedCapture(device="cpu", force_module_load=True) as capture:
    run()
wp.capture_launch(capture.graph)
print("graph ", out32.numpy(), out64.numpy())
