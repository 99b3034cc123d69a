"""Free-surface triangle mesh of the fluid particles, for rendering (USD `/World/surface`).

The particles are splatted on the device into a fluid fraction phi on a regular grid
(kernels/surface.py: tensor-product cubic B-spline of knot spacing l0, a partition of unity, so
phi = 1 inside a lattice of spacing l0), and wp.MarchingCubes (warp.geometry.IsoSurfaceMarchingCubes)
extracts the level phi = 1/2.

Why 1/2 and this kernel: across a flat face of a lattice block, phi(s) at distance s beyond the last
particle layer obeys phi(l0/2 + u) = 1 - phi(l0/2 - u) (the B-spline is symmetric and sums to one), so
phi = 1/2 exactly at s = l0/2, the face of the particles' cells: the enclosed volume is the fluid volume
N l0^3 (rounded only at edges and corners, within about a particle spacing). A wider kernel would smooth
more but round the corners more; this one is C2, so the mesh has no facets of single particles.
The grid is 2 nodes per l0 (cell l0/2: a flat face is located to well under a cell), it reaches 3 l0
beyond the fluid, where phi = 0, so the surface is closed, and is anchored at multiples of the cell
so the mesh does not shimmer from frame to frame.
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp
import warp.geometry  # noqa: F401  (wp.geometry.IsoSurfaceMarchingCubes)

from .kernels import surface as KS

__all__ = ["SurfaceMesher", "ISO_LEVEL", "mesh_volume", "open_edge_count"]

ISO_LEVEL = 0.5
"""Level of the fluid fraction phi extracted as the free surface (see the module docstring)."""


class SurfaceMesher:
    """Triangle mesh of the free surface of a set of fluid particles.

    Args:
        particle_spacing: l0 [m].
        device: Warp device for the splat and the marching cubes.
        cells_per_spacing: grid nodes per l0 (2: cell l0/2).
    """

    def __init__(self, particle_spacing: float, *, device=None, cells_per_spacing: int = 2):
        self.spacing = float(particle_spacing)
        self.cell = self.spacing / cells_per_spacing
        self.device = wp.get_device(device)
        self._radius = 2.0 * math.sqrt(3.0) * self.spacing
        self._grid = None
        self._field = None

    def extract(self, fluid_positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vertices (V, 3) float32 [m] and triangles (F, 3) int32, wound so the normals point out of the fluid."""
        x = np.asarray(fluid_positions, dtype=np.float32)
        if len(x) == 0:
            return np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int32)
        margin = 3.0 * self.spacing
        lower_index = np.floor((x.min(axis=0) - margin) / self.cell)
        upper_index = np.ceil((x.max(axis=0) + margin) / self.cell)
        shape = tuple(int(v) for v in upper_index - lower_index + 1)
        lower = lower_index * self.cell
        upper = lower + (np.array(shape) - 1) * self.cell
        d = self.device
        positions = wp.array(x, dtype=wp.vec3, device=d)
        dims = [int(min(max(math.ceil(e / self._radius), 1), 128)) for e in np.ptp(x, axis=0)]
        if self._grid is None or self._grid_dims != dims:
            self._grid = wp.HashGrid(*dims, device=d)
            self._grid_dims = dims
        self._grid.build(positions, self._radius)
        if self._field is None or self._field.shape != shape:
            self._field = wp.zeros(shape, dtype=float, device=d)
        wp.launch(
            KS.splat_fluid_fraction,
            dim=shape,
            inputs=[self._grid.id, positions, wp.vec3(*lower), self.cell, self.spacing],
            outputs=[self._field],
            device=d,
        )
        verts, faces = wp.geometry.IsoSurfaceMarchingCubes.extract(
            self._field, ISO_LEVEL, lower=tuple(float(v) for v in lower), upper=tuple(float(v) for v in upper)
        )
        faces = faces.numpy().reshape(-1, 3)
        # marching cubes winds its triangles towards increasing phi (into the fluid): flip them outward
        return verts.numpy().astype(np.float32), np.ascontiguousarray(faces[:, ::-1], dtype=np.int32)


def mesh_volume(verts: np.ndarray, faces: np.ndarray) -> float:
    """Enclosed volume [m^3] of a closed, outward-wound triangle mesh (divergence theorem)."""
    v = np.asarray(verts, dtype=np.float64)
    a, b, c = v[faces[:, 0]], v[faces[:, 1]], v[faces[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def open_edge_count(faces: np.ndarray) -> int:
    """Edges not shared by exactly two triangles (0 for a closed 2-manifold mesh)."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    edges = np.sort(edges, axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return int(np.sum(counts != 2))
