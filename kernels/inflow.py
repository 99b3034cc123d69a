"""Inflow and outflow boundaries (paper section 3: "In MPS method inflow and outflow are calculated as
generation and removal of particles"), on arrays of fixed capacity: inactive slots are parked far from
everything with kind INACTIVE and a device free-slot stack; ids are per slot and set once at creation.

Inlet: a buffer of particles upstream of the inflow plane moves at the prescribed velocity (like a moving
wall, paper 2.5: the band within wall_band of the plane is WALL, in the pressure solve, the rest DUMMY). A
buffer particle that crosses the plane leaves a new fluid particle where it crossed and goes back by the
buffer length, so the buffer stays one lattice. Outlet: fluid beyond the removal plane is removed.
"""

import warp as wp

from .constants import DUMMY, FLUID, WALL

wp.set_module_options({"enable_backward": False})

INACTIVE = wp.constant(3)
"""A free slot of the capacity: parked far away, in no neighbour list, in no stage."""


@wp.func
def parked_position(slot: int, origin: wp.vec3, pitch: float):
    """Each slot parks at its own spot, pitch apart (more than the search radius), so parked slots are
    nobody's neighbours and never overflow a neighbour list."""
    return origin + wp.vec3(float(slot) * pitch, 0.0, 0.0)


@wp.kernel
def remove_outflow(
    removal_x: float,
    park_origin: wp.vec3,
    park_pitch: float,
    kinds: wp.array[wp.int8],
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
    free_slots: wp.array[wp.int32],
    free_count: wp.array[wp.int32],
):
    """Fluid past x = removal_x leaves: its slot is parked, marked INACTIVE and pushed on the free stack."""
    i = wp.tid()
    if kinds[i] != FLUID or positions[i][0] <= removal_x:
        return
    kinds[i] = wp.int8(INACTIVE)
    positions[i] = parked_position(i, park_origin, park_pitch)
    velocities[i] = wp.vec3(0.0)
    k = wp.atomic_add(free_count, 0, 1)
    free_slots[k] = i


@wp.kernel
def advance_inflow(
    buffer: wp.array[wp.int32],
    prescribed: wp.array[wp.vec3],
    inlet_x: float,
    buffer_length: float,
    wall_band: float,
    dt: float,
    kinds: wp.array[wp.int8],
    positions: wp.array[wp.vec3],
    velocities: wp.array[wp.vec3],
    ids: wp.array[wp.int32],
    free_slots: wp.array[wp.int32],
    free_count: wp.array[wp.int32],
    next_id: wp.array[wp.int32],
    overflow: wp.array[wp.int32],
):
    """Buffer particle k moves by its prescribed velocity; crossing x = inlet_x it creates a fluid particle there
    (a slot popped from the free stack, a new id) and goes back by buffer_length. Kinds by distance to the plane."""
    k = wp.tid()
    i = buffer[k]
    u = prescribed[k]
    x = positions[i] + u * dt
    if x[0] >= inlet_x:
        c = wp.atomic_sub(free_count, 0, 1) - 1
        if c >= 0:
            s = free_slots[c]
            positions[s] = x
            velocities[s] = u
            kinds[s] = wp.int8(FLUID)
            ids[s] = wp.atomic_add(next_id, 0, 1)
        else:  # no free slot: undo the pop, count it (the solver stops the run)
            wp.atomic_add(free_count, 0, 1)
            wp.atomic_add(overflow, 0, 1)
        x = x - wp.vec3(buffer_length, 0.0, 0.0)
    positions[i] = x
    velocities[i] = u
    if x[0] >= inlet_x - wall_band:
        kinds[i] = wp.int8(WALL)
    else:
        kinds[i] = wp.int8(DUMMY)
