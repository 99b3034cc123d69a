"""Boundary stage (DESIGN step 8): prescribed motion of wall particles, here the wavemaker of paper 4.2."""

import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.struct
class WavemakerConstants:
    """See warp_mps.wavemaker: kind 0 piston, 1 flap (hinged at the bed, y = 0), 2 second-order Stokes."""

    kind: int
    height: float  # H [m]
    omega: float  # [1/s]
    wavenumber: float  # k [1/m]
    depth: float  # h [m]
    stroke: float  # S [m]
    ramp_time: float  # [s]


@wp.func
def wall_displacement(c: WavemakerConstants, y: float, t: float):
    """(xi, dxi/dt) at height y above the bed: warp_mps.wavemaker.WavemakerMotion.displacement on the device."""
    r = float(1.0)
    dr = float(0.0)
    if t < c.ramp_time:
        a = wp.pi * t / c.ramp_time
        r = 0.5 * (1.0 - wp.cos(a))
        dr = 0.5 * wp.pi / c.ramp_time * wp.sin(a)
    w = c.omega
    xi = float(0.0)
    dxi = float(0.0)
    if c.kind == 2:
        k = c.wavenumber
        s = wp.sinh(k * c.depth)
        a1 = 0.5 * c.height * wp.cosh(k * y) / s
        a2 = 3.0 / 32.0 * c.height * c.height * k * wp.cosh(2.0 * k * y) / (s * s * s * s)
        xi = a1 * wp.sin(w * t) + a2 * wp.sin(2.0 * w * t)
        dxi = a1 * w * wp.cos(w * t) + 2.0 * a2 * w * wp.cos(2.0 * w * t)
    else:
        shape = float(1.0)
        if c.kind == 1:
            shape = wp.max(y, 0.0) / c.depth
        xi = 0.5 * c.stroke * shape * wp.sin(w * t)
        dxi = 0.5 * c.stroke * shape * w * wp.cos(w * t)
    return wp.vec2(r * xi, dr * xi + r * dxi)


@wp.kernel
def apply_wall_motion(
    c: WavemakerConstants,
    moving: wp.array[wp.int32],
    rest_positions: wp.array[wp.vec3],
    t: float,
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
):
    """Place moving wall particle m at rest + (xi(y, t), 0, 0) with velocity (dxi/dt, 0, 0); rigid in y."""
    m = wp.tid()
    i = moving[m]
    x0 = rest_positions[m]
    # every layer of the wall moves with the displacement at its own height (dummies behind the plate too)
    d = wall_displacement(c, wp.max(x0[1], 0.0), t)
    positions[i] = wp.vec3(x0[0] + d[0], x0[1], x0[2])
    velocities[i] = wp.vec3(d[1], 0.0, 0.0)
