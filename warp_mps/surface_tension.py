"""Surface tension at the free surface (issue 9, item 2) and the wall contact angle (item 3).

The capillary pressure jump enters the pressure Poisson equation (eq. 10) as the Dirichlet value of every liquid
free-surface row, P_i = sigma kappa_i (Young-Laplace; the gas side at gauge 0), through
MPSSolver.add_surface_pressure_source. kappa comes from kernels.surface_tension: the rate at which the colour normal
turns along the surface, moved half a spacing out to the interface and averaged over the surface neighbours; next
to a wall the normal is set to the contact angle (wall adhesion, Brackbill et al. 1992). docs/boiling.md,
"Interface and surface tension".

The stage is graph-safe (seven launches on device arrays per step, no host work), so the stage graphs stay on.
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp

from . import kernels as K
from .kernels import surface_tension as KS
from .pressure_options import SHIFT_MAX_RATIO

WATER_VISCOSITY_SETTINGS = {"relaxation": 0.05, "outermost_surface_rows": True, "interface_shifting": 0.01}
"""MPSParams fields with which a drop at water's own viscosity (Oh = 0.0012) holds sigma / R for ~10 capillary times
at R/l0 = 8-16 (docs/boiling.md, "Water's own viscosity", issue 9 session 4): the density source of eq. 10 relaxed
4x further (its pressure scale rho l0^2 / dt^2 is 2 pi sigma / l0 at the capillary step, 2 pi R / l0 times sigma / R),
every outermost particle a Dirichlet row, and the surface-aware shift. Opt-in: not the defaults."""

__all__ = [
    "WATER_VISCOSITY_SETTINGS",
    "SurfaceTensionStage",
    "surface_tension_constants",
    "interface_curvature",
    "contact_wall_mask",
]


def surface_tension_constants(params) -> KS.SurfaceTensionConstants:
    """The kernels' constants from MPSParams (lengths in metres)."""
    l0 = params.particle_spacing
    c = KS.SurfaceTensionConstants()
    c.radius = params.curvature_fit_radius * l0
    c.offset = 0.5 * l0
    c.sigma = params.surface_tension * (1.0 - params.potential_share)  # the rest in the pair potential, if any
    c.curvature_limit = 1.0 / l0  # a radius below one spacing is not resolved; caps a fit over a stray cluster
    c.contact_enabled = int(params.contact_angle != 90.0)
    c.cos_contact = math.cos(math.radians(params.contact_angle))
    c.sin_contact = math.sin(math.radians(params.contact_angle))
    c.contact_band = params.contact_line_band * l0
    c.wall_offset = 0.5 * l0
    c.smoothing_radius = params.curvature_smoothing_radius * l0
    return c


class SurfaceTensionStage:
    """sigma kappa into MPSSolver.surface_pressure each step, after free-surface detection (r*, n* current)."""

    def __init__(self, solver):
        self.solver = solver
        n, d = solver.particle_count, solver.device
        self.constants = surface_tension_constants(solver.params)
        self.guess_normals = wp.zeros(n, dtype=wp.vec3, device=d)
        self.normals = wp.zeros(n, dtype=wp.vec3, device=d)
        self.outermost = wp.zeros(n, dtype=wp.uint8, device=d)
        self.curvature = wp.zeros(n, dtype=float, device=d)
        """kappa [1/m] of the last step at liquid surface particles (before the smoothing), 0 elsewhere."""
        self.contact = wp.zeros(n, dtype=wp.uint8, device=d)
        """1 where the contact-angle normal was imposed."""
        self.fitted = wp.zeros(n, dtype=wp.uint8, device=d)
        self.contact_walls = contact_wall_mask(solver.scene, n, device=d)
        """1 at the walls where the contact angle acts (Scene.contact_walls; every wall when None)."""
        self.surface_pressure = solver.add_surface_pressure_source(self.fill, graph_safe=True)
        p = solver.params
        if p.interface_shifting > 0.0:  # issue 9, session 4
            self._shift = wp.zeros(n, dtype=wp.vec3, device=d)

    def interface(self) -> tuple[wp.array, wp.array]:
        """(outermost, normals) of this step's detection (the same call as PotentialTensionStage.interface)."""
        return self.outermost, self.normals

    def detect_interface(self) -> None:
        """Normals, outermost particles (and, with params.outermost_surface_rows, those made free-surface rows too);
        called by the solver right after eq. 11's detection, so every surface-pressure source sees the same rows."""
        s = self.solver
        launch_interface_detection(
            self.constants,
            s.positions_star,
            s.kinds,
            s.free_surface,
            s.neighbors,
            s.neighbor_counts,
            self.guess_normals,
            self.outermost,
            device=s.device,
            outermost_rows=s.params.outermost_surface_rows,
        )

    def fill(self) -> None:
        s = self.solver
        launch_curvature(
            self.constants,
            s.positions_star,
            s.kinds,
            s.free_surface,
            s.neighbors,
            s.neighbor_counts,
            self.guess_normals,
            self.outermost,
            self.normals,
            self.contact,
            self.curvature,
            self.fitted,
            device=s.device,
            contact_walls=self.contact_walls,
        )
        wp.launch(
            KS.add_laplace_pressure,
            dim=s.particle_count,
            inputs=[
                self.constants,
                s.positions_star,
                s.kinds,
                s.free_surface,
                self.curvature,
                self.fitted,
                self.contact,
                s.neighbors,
                s.neighbor_counts,
            ],
            outputs=[self.surface_pressure],
            device=s.device,
        )

    def shift(self) -> None:
        """The surface-aware particle shift (params.interface_shifting; kernels.surface_tension.
        compute_interface_shift) at r^{n+1}, with this step's interface flags and normals (taken at r*)."""
        s = self.solver
        launch_interface_shift(
            s.params,
            s.lattice,
            s.positions,
            s.kinds,
            s.free_surface,
            self.outermost,
            self.guess_normals,
            s.neighbors,
            s.neighbor_counts,
            self._shift,
            device=s.device,
        )
        wp.launch(K.apply_particle_shift, dim=s.particle_count, inputs=[self._shift, s.positions], device=s.device)


def launch_interface_shift(
    params, lattice, positions, kinds, free_surface, outermost, normals, neighbors, counts, shift, device
) -> None:
    """shift = the surface-aware Fickian shift of every particle (kernels.surface_tension.compute_interface_shift),
    D = interface_shifting l0^2 / n0, |dr| <= SHIFT_MAX_RATIO l0 (as issue 8's)."""
    l0 = params.particle_spacing
    wp.launch(
        KS.compute_interface_shift,
        dim=len(kinds),
        inputs=[
            params.radius_number_density * l0,
            params.interface_shifting * l0 * l0 / lattice.n0_number_density,
            SHIFT_MAX_RATIO * l0,
            positions,
            kinds,
            free_surface,
            outermost,
            normals,
            neighbors,
            counts,
        ],
        outputs=[shift],
        device=device,
    )


def launch_interface_detection(
    c, positions, kinds, free_surface, neighbors, counts, guess_normals, outermost, device, *, outermost_rows=False
):
    """Colour normals and outermost flags, and with outermost_rows the outermost fluid particles made free-surface
    (Dirichlet) rows (kernels.surface_tension.flag_interface_rows): run after eq. 11's detection, before any
    surface-pressure source fills its rows."""
    n = len(kinds)
    wp.launch(
        KS.compute_interface_normal,
        dim=n,
        inputs=[c, positions, kinds, free_surface, neighbors, counts],
        outputs=[guess_normals],
        device=device,
    )
    wp.launch(
        KS.flag_outermost,
        dim=n,
        inputs=[c, positions, kinds, free_surface, guess_normals, neighbors, counts],
        outputs=[outermost],
        device=device,
    )
    if outermost_rows:
        wp.launch(KS.flag_interface_rows, dim=n, inputs=[kinds, outermost], outputs=[free_surface], device=device)


def launch_curvature(
    c,
    positions,
    kinds,
    free_surface,
    neighbors,
    counts,
    guess_normals,
    outermost,
    normals,
    contact,
    curvature,
    fitted,
    device,
    contact_walls=None,
) -> None:
    """The contact-angle normals near walls (contact_walls: (N,) uint8 device array, 1 at the walls that carry the
    angle; None: every wall), then the turning-angle curvature (kernels.surface_tension)."""
    n = len(kinds)
    if contact_walls is None:
        contact_walls = wp.ones(n, dtype=wp.uint8, device=device)
    wp.launch(
        KS.impose_contact_angle,
        dim=n,
        inputs=[c, positions, kinds, free_surface, outermost, guess_normals, contact_walls, neighbors, counts],
        outputs=[normals, contact],
        device=device,
    )
    wp.launch(
        KS.compute_turning_curvature,
        dim=n,
        inputs=[c, positions, kinds, free_surface, normals, outermost, neighbors, counts],
        outputs=[curvature, fitted],
        device=device,
    )


def contact_wall_mask(scene, count: int, *, device) -> wp.array:
    """(count,) uint8 device array: 1 at the walls of Scene.contact_walls (all particles when None); slots beyond the
    scene's particles (inflow capacity) 0."""
    mask = np.zeros(count, np.uint8)
    walls = getattr(scene, "contact_walls", None)
    if walls is None:
        mask[:] = 1
    else:
        mask[: scene.particle_count] = np.asarray(walls, dtype=bool)
    return wp.array(mask, dtype=wp.uint8, device=device)


def interface_curvature(positions: np.ndarray, kinds: np.ndarray, params, *, device: str | None = None) -> dict:
    """Curvature of a particle set's free surface as the solver sees it (number density eq. 5, eq. 11 flags, with
    params.outermost_surface_rows the outermost particles, the curvature), for tests and tools: a dict of host
    arrays 'free_surface' (bool, the liquid surface rows), 'curvature' [1/m] (each particle's own), 'smoothed'
    [1/m] (the value sigma kappa / sigma the solver imposes), 'normals', 'outermost', 'contact', 'fitted', and
    'shift' [m] (the surface-aware shift of params.interface_shifting, zero when that is 0).

    Args:
        positions: (N, 3) [m], z = 0 (2D).
        kinds: (N,) int8 (0 fluid, 1 wall, 2 dummy).
        params: MPSParams (spacing, radii, beta, curvature options; surface_tension may be 0 here).
    """
    from .params import lattice_constants

    device = wp.get_device(device)
    lat = lattice_constants(params)
    l0 = params.particle_spacing
    x = np.asarray(positions, dtype=np.float64)
    n = len(x)
    radius = params.search_radius_ratio * l0
    pos = wp.array(x.astype(np.float32), dtype=wp.vec3, device=device)
    extent = x.max(axis=0) - x.min(axis=0)
    dims = [int(min(max(math.ceil(e / radius) + 1, 3), 256)) for e in extent]
    dims[2] = 1
    grid = wp.HashGrid(*dims, device=device)
    grid.build(pos, radius)
    slots = int(math.ceil(lat.neighbor_count_search * params.neighbor_capacity_factor))
    neighbors = wp.zeros((slots, n), dtype=wp.int32, device=device)
    counts = wp.zeros(n, dtype=wp.int32, device=device)
    overflow = wp.zeros(1, dtype=wp.int32, device=device)
    wp.launch(
        K.build_neighbor_list,
        dim=n,
        inputs=[grid.id, pos, radius, slots],
        outputs=[neighbors, counts, overflow],
        device=device,
    )
    kinds_w = wp.array(np.asarray(kinds, dtype=np.int8), dtype=wp.int8, device=device)
    number_density = wp.zeros(n, dtype=float, device=device)
    wp.launch(
        K.compute_number_density,
        dim=n,
        inputs=[pos, neighbors, counts, params.radius_number_density * l0],
        outputs=[number_density],
        device=device,
    )
    flags = (number_density.numpy() < params.surface_threshold * lat.n0_number_density) & (np.asarray(kinds) != 2)
    free_surface = wp.array(flags.astype(np.uint8), dtype=wp.uint8, device=device)
    c = surface_tension_constants(params)
    c.sigma = 1.0  # the 'smoothed' output is then kappa itself
    out = {name: wp.zeros(n, dtype=t, device=device) for name, t in [("guess", wp.vec3), ("normals", wp.vec3)]}
    outermost = wp.zeros(n, dtype=wp.uint8, device=device)
    curvature = wp.zeros(n, dtype=float, device=device)
    contact = wp.zeros(n, dtype=wp.uint8, device=device)
    fitted = wp.zeros(n, dtype=wp.uint8, device=device)
    launch_interface_detection(
        c,
        pos,
        kinds_w,
        free_surface,
        neighbors,
        counts,
        out["guess"],
        outermost,
        device=device,
        outermost_rows=params.outermost_surface_rows,
    )
    launch_curvature(
        c,
        pos,
        kinds_w,
        free_surface,
        neighbors,
        counts,
        out["guess"],
        outermost,
        out["normals"],
        contact,
        curvature,
        fitted,
        device=device,
    )
    smoothed = wp.zeros(n, dtype=float, device=device)
    wp.launch(
        KS.add_laplace_pressure,
        dim=n,
        inputs=[c, pos, kinds_w, free_surface, curvature, fitted, contact, neighbors, counts],
        outputs=[smoothed],
        device=device,
    )
    shift = wp.zeros(n, dtype=wp.vec3, device=device)
    if params.interface_shifting > 0.0:
        launch_interface_shift(
            params, lat, pos, kinds_w, free_surface, outermost, out["guess"], neighbors, counts, shift, device
        )
    wp.synchronize_device(device)
    liquid_surface = free_surface.numpy().astype(bool) & (np.asarray(kinds) == 0)  # the rows sigma kappa reaches
    return {
        "free_surface": liquid_surface,
        "curvature": curvature.numpy().copy(),
        "smoothed": smoothed.numpy().copy(),
        "normals": out["normals"].numpy().copy(),
        "outermost": outermost.numpy().astype(bool),
        "contact": contact.numpy().astype(bool),
        "fitted": fitted.numpy().astype(bool),
        "shift": shift.numpy().copy(),
    }


def _scene(name, params, fluid_xy, walls_xy, wall_kinds, options, info):
    from .scenes import Scene

    l0 = params.particle_spacing
    xy = np.concatenate([fluid_xy, walls_xy]) if len(walls_xy) else fluid_xy
    kinds = np.concatenate([np.zeros(len(fluid_xy), np.int8), wall_kinds]).astype(np.int8)
    positions = np.zeros((len(xy), 3), np.float32)
    positions[:, :2] = xy
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    span = 5.0 * float((hi - lo).max())  # room for a particle that leaves the drop (zero gravity: it drifts on)
    lower = np.array([lo[0] - span, lo[1] - span, -l0])
    upper = np.array([hi[0] + span, hi[1] + span, l0])
    return Scene(
        name=name,
        dim=2,
        positions=positions,
        velocities=np.zeros_like(positions),
        kinds=kinds,
        domain_lower=lower,
        domain_upper=upper,
        physics=frozenset({"viscosity"}),  # zero gravity
        options=options,
        info=info,
    )


def static_drop(params, radius: float):
    """A 2D drop of `radius` [m] at rest in zero gravity, no walls: the lattice cells (k + 1/2) l0 whose centres lie
    inside the circle (so its area N l0^2 is pi R^2 to the lattice's resolution). The Laplace test (issue 9, item 2):
    inside pressure sigma / R."""
    l0 = params.particle_spacing
    m = int(math.ceil(radius / l0)) + 1
    ix = (np.arange(-m, m) + 0.5) * l0
    gx, gy = np.meshgrid(ix, ix, indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    xy = xy[np.hypot(xy[:, 0], xy[:, 1]) < radius]
    area_radius = math.sqrt(len(xy) / math.pi) * l0
    return _scene(
        "static_drop",
        params,
        xy,
        np.zeros((0, 2)),
        np.zeros(0, np.int8),
        None,
        {"radius": float(radius), "area_radius": area_radius},
    )


def sessile_drop(params, radius: float, *, wall_width: float | None = None, initial_angle: float = 90.0):
    """A 2D drop on a flat wall at y = 0, zero gravity: the lattice cells inside a circular cap meeting the wall at
    initial_angle [deg] (90: the half-disc of `radius` [m]; otherwise the cap of the same area pi R^2 / 2, radius
    R_c = R sqrt((pi/2) / (theta - sin theta cos theta)), centre at y = -R_c cos theta). The wall is
    ceil(max r_e / l0) lattice layers below y = 0 (the first one `wall`, the rest `dummy`, as the tank scenes), of
    width wall_width (default 8 R), centred under the drop. The contact-angle test (issue 9, item 3)."""
    l0 = params.particle_spacing
    theta = math.radians(initial_angle)
    if not 0.0 < theta < math.pi:
        raise ValueError(f"initial_angle = {initial_angle!r}: must lie in (0, 180) deg")
    cap_radius, centre = radius, 0.0  # the half-disc, exactly
    if initial_angle != 90.0:
        cap_radius = radius * math.sqrt(0.5 * math.pi / (theta - math.sin(theta) * math.cos(theta)))
        centre = -cap_radius * math.cos(theta)
    m = int(math.ceil((cap_radius + abs(centre)) / l0)) + 1
    ix = (np.arange(-m, m) + 0.5) * l0
    iy = (np.arange(0, m) + 0.5) * l0
    gx, gy = np.meshgrid(ix, iy, indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    xy = xy[np.hypot(xy[:, 0], xy[:, 1] - centre) < cap_radius]
    layers = int(math.ceil(max(params.radius_number_density, params.radius_gradient, params.radius_laplacian)))
    half = int(math.ceil((wall_width if wall_width is not None else 8.0 * radius) / (2.0 * l0)))
    wx = (np.arange(-half, half) + 0.5) * l0
    wy = -(np.arange(layers) + 0.5) * l0
    wgx, wgy = np.meshgrid(wx, wy, indexing="ij")
    walls = np.stack([wgx.ravel(), wgy.ravel()], axis=1)
    wall_kinds = np.where(np.isclose(walls[:, 1], -0.5 * l0), 1, 2).astype(np.int8)
    return _scene(
        "sessile_drop",
        params,
        xy,
        walls,
        wall_kinds,
        None,
        {"radius": float(radius), "wall_layers": layers, "area": float(len(xy) * l0 * l0)},
    )
