"""Removal of liquid thrown out of the nucleate boiling tank (issue 9, engineer C; docs/boiling.md).

The paper's scene is a pool under an open atmosphere: a droplet flung from the open surface above the side walls
has left the computed liquid. Removing it is the paper's own treatment of outflow ("In MPS method inflow and
outflow are calculated as generation and removal of particles", section 3); the slot is parked as an evaporated
particle is (kernels.phase_change, kernels.inflow.parked_position).
"""

import warp as wp

from .constants import FLUID
from .inflow import INACTIVE, parked_position

wp.set_module_options({"enable_backward": False})


@wp.kernel
def remove_escaped_fluid(
    removal_y: float,
    park_origin: wp.vec3,
    park_pitch: float,
    kinds: wp.array[wp.int8],
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
    temperature: wp.array[float],
    removed: wp.array[wp.int32],
    removed_temperature: wp.array[float],
):
    """Fluid above y = removal_y (local frame) leaves: kind INACTIVE, parked, at rest; removed[0] counts them and
    removed_temperature[0] sums their T [K] (the enthalpy they took, for the heat balance)."""
    i = wp.tid()
    if kinds[i] != FLUID:
        return
    if positions[i][1] <= removal_y:
        return
    kinds[i] = wp.int8(INACTIVE)
    positions[i] = parked_position(i, park_origin, park_pitch)
    velocities[i] = wp.vec3(0.0, 0.0, 0.0)
    wp.atomic_add(removed, 0, 1)
    wp.atomic_add(removed_temperature, 0, temperature[i])
