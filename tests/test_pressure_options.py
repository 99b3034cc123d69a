"""Quiet-pressure options (issue 8, kernels/pressure_options.py): exact checks on a lattice, conservation, and
the default step untouched.

Float32 tolerances follow tests/test_operators.py: the lattice spacing is a power of two, so positions,
offsets and the test fields are exact in float32 and only the rounding of each term (at most
ROUNDINGS_PER_TERM per term) and of the K-term sum remains: |error| <= (K + ROUNDINGS_PER_TERM) u sum_j |T_j|,
u = 2^-24, T_j the term in float64.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import warp as wp

from warp_mps import MPSParams, MPSSolver, build_scene, kernels
from warp_mps.params import lattice_sums
from warp_mps.pressure_options import SHIFT_MAX_RATIO, higher_order_laplacian_coefficient, make_quiet_constants

U32 = 2.0**-24
ROUNDINGS_PER_TERM = 8
L0 = 2.0**-6
RHO = 1000.0
DT = 2.0**-10  # [s]


def constants(dim: int, re_n=2.1, re_g=2.1, re_lap=4.0, **changes):
    """(params, MPSConstants, QuietPressureConstants) exactly as MPSSolver fills them, for spacing L0."""
    p = MPSParams(dim=dim, particle_spacing=L0, radius_number_density=re_n, radius_gradient=re_g,
                  radius_laplacian=re_lap, **changes)  # fmt: skip
    solver = MPSSolver(build_scene("dam_break", p, depth=4 * L0), p, device="cpu")  # set-up only, no kernel
    return p, solver.constants, make_quiet_constants(p, solver.lattice)


def lattice_setup(lattice, neighbor_list, dim, re_ratio, device, count=None):
    margin = 2 * math.ceil(re_ratio)
    count = count or 2 * margin + 3
    points, idx = lattice(dim, count, L0)
    neighbors, counts = neighbor_list(points, re_ratio * L0 + 1e-9, device, 4 * lattice_sums(dim, re_ratio)[0] + 8)
    interior = np.flatnonzero(np.all((idx >= margin) & (idx < count - margin), axis=1))
    return points, neighbors, counts, interior


def assemble(device, c, q, points, velocities, number_density, neighbors, counts):
    """Run assemble_pressure_system_quiet on all-fluid, no-surface rows, with n^k and (Dn/Dt)^k of the same state
    (r^n = r*: no explicit stage in between); return host (cols, counts, off, diag, rhs)."""
    n = len(points)
    x = wp.array(points.astype(np.float32), dtype=wp.vec3, device=device)
    u = wp.array(velocities.astype(np.float32), dtype=wp.vec3, device=device)
    density_k = wp.zeros(n, dtype=float, device=device)
    rate_k = wp.zeros(n, dtype=float, device=device)
    wp.launch(kernels.compute_number_density_and_rate, dim=n, inputs=[c, x, u, neighbors, counts],
              outputs=[density_k, rate_k], device=device)  # fmt: skip
    slots = neighbors.shape[0]  # slot-major lists and matrix [slot, row]
    outs = [
        wp.zeros((slots, n), dtype=wp.int32, device=device),
        wp.zeros(n, dtype=wp.int32, device=device),
        wp.zeros((slots, n), dtype=float, device=device),
        wp.zeros(n, dtype=float, device=device),
        wp.zeros(n, dtype=float, device=device),
        wp.zeros(n, dtype=float, device=device),
    ]
    wp.launch(
        kernels.assemble_pressure_system_quiet,
        dim=n,
        inputs=[
            c,
            q,
            x,
            u,
            wp.zeros(n, dtype=wp.int8, device=device),
            wp.zeros(n, dtype=wp.uint8, device=device),
            wp.array(number_density.astype(np.float32), dtype=float, device=device),
            density_k,
            rate_k,
            neighbors,
            counts,
            wp.array([DT, 1.0 / (DT * DT)], dtype=float, device=device),
        ],
        outputs=outs,
        device=device,
    )
    cols, cnt, off, diag, _, rhs = (a.numpy().astype(np.float64) for a in outs)
    return cols.T.astype(int), cnt.astype(int), off.T, diag, rhs  # rows [row, slot] for the checks


@pytest.mark.parametrize("re_ratio", [2.1, 4.0])
def test_higher_order_laplacian_of_quadratic_is_exact(device, lattice, neighbor_list, re_ratio):
    # HL (Khayyer & Gotoh 2010) with C = 2d / sum_lattice r_e/|v|: -<lap |x|^2> = -2d exactly on the perfect
    # lattice (the r_e/r^3 |v|^2 terms sum to C^-1 2d by the definition of C; the 2 x_i.v part is odd), and
    # -<lap (a.x + b)> = 0. Row i of the assembled matrix applied to phi gives -<lap phi>_i.
    _, c, q = constants(2, re_lap=re_ratio, higher_order_laplacian=True)
    points, neighbors, counts, interior = lattice_setup(lattice, neighbor_list, 2, re_ratio, device)
    n = len(points)
    cols, cnt, off, diag, _ = assemble(device, c, q, points, np.zeros((n, 3)), np.full(n, c.n0_number_density),
                                       neighbors, counts)  # fmt: skip
    for phi, exact in ((np.sum(points**2, axis=1), -4.0), (points @ np.array([0.75, -1.25, 0.0]) + 0.375, 0.0)):
        for i in interior:
            js = cols[i, : cnt[i]]
            row = diag[i] * phi[i] + np.dot(off[i, : cnt[i]], phi[js])
            # A_ii is a float32 sum of the K weights: its rounding times |phi_i| enters the row too
            majorant = np.sum(np.abs(off[i, : cnt[i]] * (phi[js] - phi[i]))) + diag[i] * abs(phi[i])
            tol = (cnt[i] + ROUNDINGS_PER_TERM) * U32 * majorant + 4 * U32 * abs(exact)
            assert abs(row - exact) <= tol, f"particle {i}: -<lap phi> = {row!r}, exact {exact}, bound {tol:.3g}"


def test_higher_order_laplacian_is_refused_in_3d():
    # d^2w/dr^2 + (d - 1)/r dw/dr = (3 - d) r_e / r^3 for w = r_e / r - 1: nothing left in 3D.
    from warp_mps import ParameterError

    with pytest.raises(ParameterError, match="higher_order_laplacian = True: 2D only"):
        MPSParams(dim=3, higher_order_laplacian=True)


def test_higher_order_laplacian_constant_replaces_a_low_published_normalisation():
    # The published 1/n0 gives <lap |x|^2> = sum(r_e/|v|) / n0 = 2.835 at r_e = 2.1 l0 in 2D, not 4: n0 =
    # sum(r_e/|v| - 1) = sum(r_e/|v|) - K with K = 12 neighbours. C restores 2d.
    count, n0, _ = lattice_sums(2, 2.1)
    c = higher_order_laplacian_coefficient(2, 2.1)
    total = 2 * 2 / c
    np.testing.assert_allclose(total, n0 + count, rtol=1e-12)
    np.testing.assert_allclose(total / n0, 2.8349, atol=1e-4)


def expansion_case(device, lattice, neighbor_list, source, deviation=0.0, stretch=1.0, eps=0.5, **changes):
    """Uniform expansion u = eps x [eps in 1/s, dyadic: u exact in float32] of the lattice stretched by `stretch`,
    with n* = n0 (1 + deviation) given: returns (rhs, interior, eps, sum r_e/|v| over the unstretched r_e = 2.1 l0
    shell, c)."""
    _, c, q = constants(2, pressure_source=source, **changes)
    points, neighbors, counts, interior = lattice_setup(lattice, neighbor_list, 2, 4.0, device)
    points = points * stretch
    u = eps * points
    n = len(points)
    _, _, _, _, rhs = assemble(device, c, q, points, u, np.full(n, c.n0_number_density * (1.0 + deviation)),
                               neighbors, counts)  # fmt: skip
    count, n0, _ = lattice_sums(2, 2.1)
    inv_r_sum = n0 + count  # sum over the r_e = 2.1 l0 shell of r_e / |v|
    return rhs, interior, eps, inv_r_sum, c


def test_hs_source_of_a_uniform_expansion(device, lattice, neighbor_list):
    # u = eps x: r_ij . u_ij = eps |v|^2, so Dn/Dt = -eps sum r_e/|v| exactly (= d/ds of sum(r_e/(s|v|) - 1) at
    # s = 1, the lattice stretched by s = 1 + eps t); b = rho / (n0 dt) Dn/Dt (Khayyer & Gotoh 2009).
    rhs, interior, eps, s, c = expansion_case(device, lattice, neighbor_list, "hs")
    exact = RHO / (c.n0_number_density * DT) * (-eps * s)
    np.testing.assert_allclose(rhs[interior], exact, rtol=40 * U32 * 30)


def test_ecs_source_adds_the_error_compensating_terms(device, lattice, neighbor_list):
    # Khayyer & Gotoh 2011: b = rho/(n0 dt) [R* + |delta_k| R_k + |dt R_k / n0| n0 delta_k / dt]. On the lattice
    # stretched by s (r_ij = s v) moving as u = eps x: n^k = sum r_e/(s|v|) - K, so delta_k = (n^k - n0)/n0 exactly,
    # and R = -eps sum r_e/(s|v|) at both states (here r^n = r*). The neighbour list was built unstretched; the
    # stretched shell keeps its K = 12 members (2 s l0 < 2.1 l0). Compressed (delta_k > 0) and still compressing
    # (R > 0), both EC terms add: b = rho/(n0 dt) R (1 + 2 delta_k), 3 % above HS's.
    stretch = 1.0 - 2.0**-6
    rhs, interior, eps, s, c = expansion_case(device, lattice, neighbor_list, "ecs", stretch=stretch, eps=-0.5)
    n0 = c.n0_number_density
    count = lattice_sums(2, 2.1)[0]
    n_k = s / stretch - count
    delta = (n_k - n0) / n0
    rate = -eps * s / stretch
    exact = RHO / (n0 * DT) * (rate + abs(delta) * rate + abs(DT * rate / n0) * n0 * delta / DT)
    assert delta > 0.01 and rate > 0.0  # the EC terms are 2 delta_k = 3 % of b here, 400x the tolerance
    np.testing.assert_allclose(rhs[interior], exact, rtol=40 * U32 * 30)


def test_mixed_source_is_divergence_plus_weighted_density(device, lattice, neighbor_list):
    # Tanaka & Masunaga 2010: b = -rho/dt <div u> + gamma rho/dt^2 (n - n0)/n0; eq. 7 is exact for u = eps x
    # (tests/test_operators.py): <div u> = d eps.
    delta, gamma = 0.015625, 0.125
    rhs, interior, eps, _, _ = expansion_case(device, lattice, neighbor_list, "mixed", delta, mixed_source_weight=gamma)
    exact = -RHO / DT * 2 * eps + gamma * RHO / DT**2 * delta
    np.testing.assert_allclose(rhs[interior], exact, rtol=40 * U32 * 30)


def test_hs_rate_vanishes_for_rigid_rotation(device, lattice, neighbor_list):
    # Dn/Dt is frame-indifferent: u = omega x (0, 0, 1) x x gives r_ij . u_ij = 0 pair by pair.
    _, c, q = constants(2, pressure_source="hs")
    points, neighbors, counts, interior = lattice_setup(lattice, neighbor_list, 2, 2.1, device)
    u = np.zeros_like(points)
    u[:, 0], u[:, 1] = -0.5 * points[:, 1], 0.5 * points[:, 0]
    n = len(points)
    _, _, _, _, rhs = assemble(device, c, q, points, u, np.full(n, c.n0_number_density), neighbors, counts)
    # each term -r_e (r.u)/r^3 is a rounding of 0 of size ~u r_e |u| / r^2; 20 terms
    scale = RHO / (c.n0_number_density * DT) * 30 * U32 * 2.1 * L0 * np.abs(u).max() / L0**2
    assert np.abs(rhs[interior]).max() <= scale, (np.abs(rhs[interior]).max(), scale)


def cloud(lattice, seed=3, side=8):
    """A jittered lattice of fluid particles (no walls) with random pressures."""
    rng = np.random.default_rng(seed)
    points, _ = lattice(2, side, L0)
    points[:, :2] += rng.uniform(-0.2, 0.2, (len(points), 2)) * L0
    return points, rng.uniform(0.0, 2000.0, len(points))


def correction(device, kernel_name, points, pressure, neighbors, counts, **changes):
    _, c, _ = constants(2, **changes)
    n = len(points)
    x = wp.array(points.astype(np.float32), dtype=wp.vec3, device=device)
    p = wp.array(pressure.astype(np.float32), dtype=float, device=device)
    kinds = wp.zeros(n, dtype=wp.int8, device=device)
    out_x, out_v = wp.zeros_like(x), wp.zeros_like(x)
    zero_v = wp.zeros_like(x)
    time_step = wp.array([DT, 1.0 / (DT * DT)], dtype=float, device=device)  # [0] dt, [1] 1/dt^2
    if kernel_name == "cmps":
        p_min = wp.zeros_like(p)
        wp.launch(kernels.compute_minimum_pressure, dim=n, inputs=[c, x, p, kinds, neighbors, counts],
                  outputs=[p_min], device=device)  # fmt: skip
        wp.launch(kernels.apply_pressure_gradient_cmps, dim=n, inputs=[c, x, zero_v, p, p_min, kinds, neighbors,
                  counts, time_step], outputs=[out_x, out_v], device=device)  # fmt: skip
    else:
        wp.launch(kernels.apply_pressure_gradient, dim=n, inputs=[c, x, zero_v, p, kinds, neighbors, counts, time_step],
                  outputs=[out_x, out_v], device=device)  # fmt: skip
    return out_v.numpy().astype(np.float64), c


@pytest.mark.parametrize("minimum", [True, False])
def test_cmps_gradient_conserves_linear_and_angular_momentum(device, lattice, neighbor_list, minimum):
    # CMPS (Khayyer & Gotoh 2008): the pair term [(P_i + P_j) - (P^_i + P^_j)] r_ij w / r^2 is antisymmetric, so
    # with equal masses sum_i du_i = 0 and, the pair force being along r_ij, sum_i r_i x du_i = 0. Float32 bound:
    # each du_i carries (K + 8) u sum_j |term_ij| of rounding. Eq. 6 (the paper's, P_i or P^_i) does not cancel:
    # its sum must exceed the bound, or this test could not tell the two apart.
    points, pressure = cloud(lattice)
    neighbors, counts = neighbor_list(points, 2.1 * L0, device, 40)
    du, c = correction(device, "cmps", points, pressure, neighbors, counts, minimum_pressure_gradient=minimum)
    du_paper, _ = correction(device, "paper", points, pressure, neighbors, counts, minimum_pressure_gradient=minimum)
    scale = DT / RHO * 2 / c.n0_gradient * 4000.0 * (2.1 / 0.6) / (0.6 * L0)  # |term| <= 2 P_max w / r, r > 0.6 l0
    bound = len(points) * (40 + ROUNDINGS_PER_TERM) * U32 * scale
    total = np.abs(du.sum(axis=0)).max()
    assert total <= bound, f"sum du = {total:.3g} > {bound:.3g}"
    torque = abs(float(np.sum(points[:, 0] * du[:, 1] - points[:, 1] * du[:, 0])))
    assert torque <= bound * np.abs(points).max() * 2, torque
    assert np.abs(du_paper.sum(axis=0)).max() > 100 * bound


def test_cmps_gradient_of_a_linear_field_on_a_lattice(device, lattice, neighbor_list):
    # Interior of a perfect lattice, P = a.x + b: without the minima CMPS is exact, (P_i + P_j) = 2 P_i + a.v and
    # the 2 P_i part sums to 0 by symmetry; with P^ = P - const (the minimum of a linear field over a complete
    # neighbourhood) the P^_j part cancels the a.v part: the CMPS gradient of a hydrostatic field is 0 there,
    # the weight being carried only where P - P^ varies (near the surface and walls). docs/pressure_noise.md
    # measures what that does to still water.
    points, neighbors, counts, interior = lattice_setup(lattice, neighbor_list, 2, 2.1, device)
    a = np.array([0.75, -1.25, 0.0]) * 1024.0
    pressure = points @ a + 512.0
    for minimum, exact in ((False, a[:2]), (True, np.zeros(2))):
        du, c = correction(device, "cmps", points, pressure, neighbors, counts, minimum_pressure_gradient=minimum)
        grad = -du[interior, :2] * RHO / DT
        tol = 30 * U32 * 2 / c.n0_gradient * np.abs(a).max() * 20 * 2.1 * 4  # 20 terms |dP| w / r <= |a| r_e/r
        np.testing.assert_allclose(grad, np.broadcast_to(exact, grad.shape), atol=tol)


def test_particle_shift_is_zero_on_a_lattice_and_restoring_off_it(device, lattice, neighbor_list):
    # Lind et al. 2012 on n: grad n = sum r_e r_ij / r^3 is odd on the perfect lattice (0); a particle displaced
    # by delta towards a neighbour sees more weight on that side and is shifted back (dr . delta < 0), at most
    # SHIFT_MAX_RATIO l0; a free-surface particle is not shifted.
    p, c, q = constants(2, particle_shifting=1.0)
    points, neighbors, counts, interior = lattice_setup(lattice, neighbor_list, 2, 2.1, device)
    centre = interior[len(interior) // 2]
    n = len(points)

    def shift(pos, surface=None):
        out = wp.zeros(n, dtype=wp.vec3, device=device)
        fs = np.zeros(n, np.uint8) if surface is None else surface
        nb, cnt = neighbor_list(pos, 2.6 * L0, device, 40)
        wp.launch(kernels.compute_particle_shift, dim=n, inputs=[c, q, wp.array(pos.astype(np.float32),
                  dtype=wp.vec3, device=device), wp.zeros(n, dtype=wp.int8, device=device), wp.array(fs,
                  dtype=wp.uint8, device=device), nb, cnt], outputs=[out], device=device)  # fmt: skip
        return out.numpy().astype(np.float64)

    dr = shift(points)
    assert np.abs(dr[interior]).max() <= 1e-5 * L0, np.abs(dr[interior]).max()
    moved = points.copy()
    delta = np.array([0.125, 0.0625, 0.0]) * L0
    moved[centre] += delta
    dr = shift(moved)
    assert np.dot(dr[centre], delta) < 0.0, dr[centre]
    assert np.linalg.norm(dr[centre]) <= SHIFT_MAX_RATIO * L0 * (1 + 1e-6)
    surface = np.zeros(n, np.uint8)
    surface[centre] = 1
    assert np.all(shift(moved, surface)[centre] == 0.0)


QUIET_KERNELS = {
    "assemble_pressure_system_quiet",
    "compute_minimum_pressure",
    "apply_pressure_gradient_cmps",
    "compute_particle_shift",
    "apply_particle_shift",
}


def launched_kernels(monkeypatch, params: MPSParams, steps=3) -> tuple[set[str], MPSSolver]:
    names = set()
    real = wp.launch

    def record(kernel, *args, **kwargs):
        names.add(kernel.key)
        return real(kernel, *args, **kwargs)

    solver = MPSSolver(build_scene("dam_break", params), params, device="cpu")
    monkeypatch.setattr(wp, "launch", record)
    for _ in range(steps):
        solver.step()
    monkeypatch.setattr(wp, "launch", real)
    return names, solver


def test_default_step_runs_and_allocates_nothing_new(monkeypatch):
    # "Model only what a scene requires": at the defaults no option kernel runs and no option array exists; with
    # every option on each of them runs (so this test can fail). Bit-identity with the paper's path is shown in
    # docs/pressure_noise.md (tools/default_path_hash.py against the main branch).
    p = MPSParams(particle_spacing=0.146 / 5)
    names, solver = launched_kernels(monkeypatch, p)
    assert not names & QUIET_KERNELS, names & QUIET_KERNELS
    assert solver._quiet is None
    assert not hasattr(solver, "_shift") and not hasattr(solver, "_minimum_pressure")
    on = p.replace(pressure_source="ecs", higher_order_laplacian=True, cmps_gradient=True, particle_shifting=0.05)
    names, _ = launched_kernels(monkeypatch, on)
    assert QUIET_KERNELS <= names, QUIET_KERNELS - names
    assert "assemble_pressure_system" not in names and "apply_pressure_gradient" not in names


def test_count_spikes_counts_runs_above_the_threshold():
    from warp_mps.pressure_noise import count_spikes

    # three separate excursions above 1.0 (one of them two samples long, one at the very start)
    excess = np.array([1.5, 0.0, 0.2, 1.1, 1.2, 0.9, 0.0, 3.0, 0.5])
    assert count_spikes(excess, 1.0) == 3
    assert count_spikes(excess, 5.0) == 0
    assert count_spikes(np.zeros(0), 1.0) == 0


def test_best_combination_still_water_coarse_is_hydrostatic(device):
    # The recommended still-water combination (docs/pressure_noise.md) at h/l0 = 10, 0.5 s settle + 0.5 s average:
    # the bounds of tests/test_validation.py's coarse case (10 %: the surface layer's l0/2 of head is 5 % of
    # rho g h at this resolution), and its scatter no larger than the default scheme's on the same run.
    from warp_mps.pressure_noise import VARIANTS, measure_still_water

    kw = {"resolution": 10, "device": device, "settle_time": 0.5, "average_time": 0.5}
    best = measure_still_water(VARIANTS["best"], **kw)
    default = measure_still_water({}, **kw)
    assert best.diverged is None, best.diverged
    assert abs(best.slope_ratio - 1.0) < 0.10, best.slope_ratio
    assert abs(best.bottom_ratio - 1.0) < 0.10, best.bottom_ratio
    assert abs(best.mean_n_ratio - 1.0) < 0.02, best.mean_n_ratio
    assert best.scatter < default.scatter, (best.scatter, default.scatter)


@pytest.mark.slow
def test_best_combination_meets_the_still_water_target():
    # Issue 8's target at h/l0 = 20 (1 s settle, 1 s average): particle scatter below 5 % of rho g h and the bottom
    # pressure within 2 %; the default scheme measures 12.5 % and 0.981 on the same run (docs/validation.md).
    from warp_mps.pressure_noise import VARIANTS, measure_still_water

    r = measure_still_water(VARIANTS["best"], device="cpu")
    assert r.diverged is None, r.diverged
    assert r.scatter < 0.05, r.scatter
    assert abs(r.bottom_ratio - 1.0) < 0.02, r.bottom_ratio


# Options on, alone and combined, that hold the dam break at a/l0 = 20 (docs/pressure_noise.md, "No regressions";
# hs, ecs and mixed with the default r_e = 4.0 l0 Laplacian, and the scheme without the minimum-pressure gradient,
# diverge in still water or in the dam break and are reported there, not offered).
STABLE_VARIANTS = [
    "best",
    "hl",
    "cmps",
    "cmps_symmetric",
    "shifting",
    "hs_re2.1",
    "ecs_re2.1",
    "mixed_re2.1",
    "all_on",
    "all_on_symmetric",
]


@pytest.mark.parametrize("variant", STABLE_VARIANTS)
def test_dam_break_coarse_with_options_conserves_and_runs_ahead(variant):
    # tests/test_validation.py's coarse case (a/l0 = 10, T <= 3.2) with the option(s) on: every fluid particle kept
    # and inside, interior n within 2 % of n0, front RMS below 0.5 and past Z = 3 at T = 3.
    from pathlib import Path

    from warp_mps.pressure_noise import VARIANTS
    from warp_mps.validation import run_dam_break

    assets = str(Path(__file__).resolve().parent.parent / "assets")
    r = run_dam_break(10, device="cpu", params=MPSParams(**VARIANTS[variant]), assets=assets)
    assert r.fluid_count[0] == r.fluid_count[1] == 200
    assert r.outside == 0
    assert r.max_n_deviation < 0.02, r.max_n_deviation
    assert r.front["rms"] < 0.5, r.front
    assert np.interp(3.0, r.T, r.Z) > 3.0


@pytest.mark.slow
@pytest.mark.parametrize("variant", STABLE_VARIANTS)
def test_dam_break_front_with_options_against_martin_moyce(variant):
    # The core issue's bound at a/l0 = 20 (front RMS <= 0.30 over T <= 3) with the option(s) on.
    from pathlib import Path

    from warp_mps.pressure_noise import VARIANTS
    from warp_mps.validation import run_dam_break

    assets = str(Path(__file__).resolve().parent.parent / "assets")
    r = run_dam_break(20, device="cpu", params=MPSParams(**VARIANTS[variant]), assets=assets)
    assert r.front["rms"] <= 0.30, r.front
    assert r.fluid_count[0] == r.fluid_count[1]
    assert r.outside == 0
    assert r.max_n_deviation < 0.02


def test_pressure_noise_cli_writes_the_measurement(tmp_path):
    # The measuring tool end to end (docs/pressure_noise.md's commands): a coarse run with an option set by --set.
    import json
    import subprocess
    import sys

    out = tmp_path / "sw.json"
    cmd = [sys.executable, "-m", "warp_mps.pressure_noise", "still-water", "--resolution", "10", "--set",
           "particle_shifting=0.03", "--name", "shift", "--json", str(out)]  # fmt: skip
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    (row,) = json.loads(out.read_text())
    assert row["variant"] == "shift" and row["changes"] == {"particle_shifting": 0.03}
    assert row["diverged"] is None
    assert 0.0 < row["scatter"] < 0.5 and abs(row["bottom_ratio"] - 1.0) < 0.10, row
