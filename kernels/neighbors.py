"""Neighbour list from a wp.HashGrid: stage 1 of the step (DESIGN.md)."""

import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.kernel
def build_neighbor_list(
    grid: wp.uint64,
    positions: wp.array[wp.vec3],
    search_radius: float,
    max_neighbors: int,
    neighbors: wp.array2d[wp.int32],
    neighbor_counts: wp.array[wp.int32],
    overflow: wp.array[wp.int32],
):
    """Store, for each particle, every other particle closer than search_radius.

    The grid returns candidates from the surrounding cells, so the distance is tested here.
    A particle with more than max_neighbors neighbours records its true count in overflow[0].
    """
    tid = wp.tid()
    i = wp.hash_grid_point_id(grid, tid)  # grid order: neighbours of successive threads are close in memory
    xi = positions[i]
    r2_max = search_radius * search_radius
    count = int(0)
    j = int(0)
    query = wp.hash_grid_query(grid, xi, search_radius)
    while wp.hash_grid_query_next(query, j):
        if j != i:
            d = positions[j] - xi
            if wp.dot(d, d) < r2_max:
                if count < max_neighbors:
                    neighbors[count, i] = j  # slot-major [slot, particle]: coalesced on a GPU
                count += 1
    neighbor_counts[i] = wp.min(count, max_neighbors)
    if count > max_neighbors:
        wp.atomic_max(overflow, 0, count)
