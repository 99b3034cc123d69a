"""A liquid layer resting on a vapour layer: the Rayleigh-Taylor test of a bubble's roof (issue 9, items 1 and 5).

A rising bubble's roof is liquid above gas, which is unstable under gravity at every wavelength that surface tension
does not hold (Rayleigh 1883; Taylor 1950; with surface tension Bellman & Pennington 1954, Chandrasekhar 1961
ch. X). The free rise of item 5 fails as particles rain from the roof into the void (docs/boiling.md), so this
module isolates that roof: a layer of liquid H deep, its top open, resting on a lumped-vapour void G high on the
bed of a tank W wide, its underside perturbed by a cos(pi x / W) (the first mode the side walls allow, free slip).

Linear theory (potential flow, massless gas at one pressure, the layer's top a free surface; derived in
roof_modes): the underside eta_b and the top eta_t of mode k obey d^2/dt^2 (eta_b, eta_t) = M (eta_b, eta_t) with

    M = k / sinh(kH) [[cosh(kH) G_b, -G_t], [G_b, -cosh(kH) G_t]],
    G_b = g - sigma k^2 / rho,  G_t = g + sigma k^2 / rho,

whose eigenvalues n^2 solve n^4 + n^2 k (G_t - G_b) coth(kH) - G_b G_t k^2 = 0. Without surface tension n^2 = g k
whatever H (the slab result of Ott 1972); for kH >> 1 the underside alone, n^2 = g k - sigma k^3 / rho. The layer
is stable when G_b < 0, i.e. W < pi sqrt(sigma / (rho g)) = 7.87 mm for water at 100 C: there the underside
oscillates, and a model whose surface tension works at the particle scale keeps the roof in one piece. Viscosity
damps a mode at ~2 nu k^2 (0.01 / s for water at k = 131 / m): left out.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .bubbles import BubbleSpec, rise_tank, settled
from .params import ParameterError

__all__ = [
    "fitted_growth_rate",
    "roof_linear_history",
    "roof_matrix",
    "roof_modes",
    "roof_run",
    "roof_scene",
    "stable_width",
]


def roof_matrix(wavenumber: float, depth: float, gravity: float, capillary: float) -> np.ndarray:
    """M [1/s^2] of the module docstring for mode k = wavenumber [1/m] of a layer depth H [m]; capillary =
    sigma / rho [m^3/s^2].

    Derivation: phi = (A cosh kz + B sinh kz) cos kx, z from the underside; kinematic d eta_b/dt = k B,
    d eta_t/dt = k (A sinh kH + B cosh kH); linearised Bernoulli with the Laplace jumps p_liquid - p_gas =
    -sigma k^2 eta_b (liquid above) and p_liquid - p_0 = sigma k^2 eta_t (liquid below) at hydrostatic pressure
    give dA/dt = -G_b eta_b and dA/dt cosh kH + dB/dt sinh kH = -G_t eta_t."""
    if wavenumber <= 0.0 or depth <= 0.0:
        raise ParameterError(f"wavenumber = {wavenumber!r}, depth = {depth!r}: must be > 0")
    k, kh = wavenumber, wavenumber * depth
    gb = gravity - capillary * k * k
    gt = gravity + capillary * k * k
    c, s = np.cosh(kh), np.sinh(kh)
    return (k / s) * np.array([[c * gb, -gt], [gb, -c * gt]])


def roof_modes(wavenumber: float, depth: float, gravity: float, capillary: float) -> np.ndarray:
    """The two n^2 [1/s^2] of the mode, largest first (> 0: it grows at n; < 0: it oscillates at sqrt(-n^2))."""
    return np.sort(np.linalg.eigvals(roof_matrix(wavenumber, depth, gravity, capillary)).real)[::-1]


def roof_linear_history(times, amplitude: float, wavenumber: float, depth: float, gravity: float, capillary: float):
    """(T, 2) [m]: eta_b and eta_t at `times` [s] from eta_b = amplitude, eta_t = 0, both at rest (linear theory)."""
    m = roof_matrix(wavenumber, depth, gravity, capillary)
    lam, vec = np.linalg.eig(m)
    root = np.sqrt(lam.astype(complex))  # cosh(i w t) = cos(w t): one formula for growing and oscillating modes
    coef = np.linalg.solve(vec, np.array([amplitude, 0.0]))
    t = np.asarray(times, dtype=float)
    return (np.cosh(root[None, :] * t[:, None]) * coef[None, :] @ vec.T).real


def stable_width(gravity: float, capillary: float) -> float:
    """Widest tank [m] whose first mode (k = pi / W) surface tension holds: G_b = 0, W = pi sqrt(sigma / (rho g))."""
    return float(np.pi * np.sqrt(capillary / gravity))


def roof_scene(
    spacing: float,
    *,
    width: float,
    depth: float,
    gap: float,
    amplitude: float,
    settle: float = 0.1,
    time_step_max: float = 4.0e-4,
    changes: dict | None = None,
    device="cpu",
):
    """(scene, params): water at 100 C (rise_tank's) depth + gap deep in a tank `width` wide, settled `settle` [s]
    with the run's parameters (MPS builds its hydrostatic pressure by compressing), then every fluid particle below
    y = gap + amplitude cos(pi x / width) taken out: that void is one vapour bubble at the pressure of the liquid
    resting on it (p_0 + rho g (surface - gap): the breathing law holds it there at the first step's volume)."""
    if not 0.0 <= amplitude < gap:
        raise ParameterError(f"amplitude = {amplitude!r}: must lie in [0, gap = {gap!r})")
    scene, p = rise_tank(spacing, width=width, depth=depth + gap, time_step_max=time_step_max, changes=changes)
    scene = settled(scene, p, duration=settle, device=device)
    x, y = scene.positions[:, 0].astype(np.float64), scene.positions[:, 1].astype(np.float64)
    keep = (scene.kinds != 0) | (y >= gap + amplitude * np.cos(np.pi * x / width))
    surface = depth + gap
    g = p.gravity
    spec = BubbleSpec(
        (0.5 * width, 0.5 * gap),
        0.5 * gap,
        p.ambient_pressure + p.density * g * (surface - 0.5 * gap),
        breathing_excess=-p.density * g * 0.5 * gap,  # p_b = the roof's hydrostatic pressure, not the centroid's
    )
    scene = dataclasses.replace(
        scene,
        positions=scene.positions[keep],
        velocities=scene.velocities[keep],
        kinds=scene.kinds[keep],
        physics=scene.physics | {"bubbles"},
        info={**scene.info, "removed": int((~keep).sum()), "surface_level": surface},
        bubbles=[spec],
    )
    return scene, p


def _roof_profile(cells: np.ndarray, cell: float):
    """(x centres, roof heights) [m] of a void's cell columns: the upper face of each column's highest void cell."""
    ix, iy = cells[:, 0], cells[:, 1]
    lo = ix.min()
    top = np.full(ix.max() - lo + 1, np.iinfo(np.int64).min, np.int64)
    np.maximum.at(top, ix - lo, iy)
    cols = np.arange(lo, ix.max() + 1)
    held = top > np.iinfo(np.int64).min  # a column the void does not reach (pinched off) is left out
    return (cols[held] + 0.5) * cell, (top[held] + 1.0) * cell


def roof_run(
    *,
    spacing: float = 5.0e-4,
    width: float = 0.024,
    depth: float = 0.024,
    gap: float = 0.006,
    amplitude: float = 0.001,
    end_time: float = 0.15,
    settle: float = 0.1,
    time_step_max: float = 4.0e-4,
    frames: int = 0,
    device="cpu",
    changes: dict | None = None,
    stop=None,
) -> dict:
    """Run the layer of roof_scene to end_time [s] (after settling) and measure its roof every step.

    Returns histories times, mode (the first mode's amplitude a_1: the void's roof profile fitted by c_0 + a_1
    cos(pi x / W), columns at least 2 l0 from the walls), roughness (rms of the profile about that fit [m]), rain
    (fluid particles more than l0 below the roof of their column: fallen into the void), volume (the void's V_b),
    count (bubbles), pressure (its p_b, gauge [Pa]), vapour_mass (its m_v) and vented (VapourBubbles.vented_mass)
    [kg/m]; theory (a_1 of linear theory from the fitted a_1 at the first step), n2 (roof_modes), steps, ended
    ("end_time", "filled": the liquid closed the void, or "stopped" by `stop`), frames (time, positions, kinds)."""
    from .solver import MPSSolver

    scene, p = roof_scene(
        spacing,
        width=width,
        depth=depth,
        gap=gap,
        amplitude=amplitude,
        settle=settle,
        time_step_max=time_step_max,
        changes=changes,
        device=device,
    )
    solver = MPSSolver(scene, p, device=device)
    cell = p.bubble_cell_ratio * spacing
    k = np.pi / width
    capillary = p.surface_tension / p.density
    frame_times = list(np.linspace(0.0, end_time, frames)) if frames else []
    times, mode, rough, rain, volume, count, pressure, mass, vented, snaps = [], [], [], [], [], [], [], [], [], []
    steps, ended = 0, "end_time"
    while solver.time < end_time - 1e-12:
        solver.step()
        steps += 1
        bubbles = solver.bubbles.bubbles
        if not bubbles:
            ended = "filled"  # the liquid closed the void (its vapour counted as vented)
            break
        big = max(bubbles.values(), key=lambda b: b.volume)
        xs, roof = _roof_profile(big.cells, cell)
        inner = (xs > 2.0 * spacing) & (xs < width - 2.0 * spacing)
        basis = np.stack([np.ones(inner.sum()), np.cos(k * xs[inner])], axis=1)
        coef = np.linalg.lstsq(basis, roof[inner], rcond=None)[0] if inner.sum() >= 3 else np.full(2, np.nan)
        snap = solver.snapshot()
        x, kinds = snap["positions"], snap["kinds"]
        fluid = kinds == 0
        col = np.clip(np.round((x[fluid, 0] - xs[0]) / cell).astype(np.int64), 0, len(xs) - 1)
        times.append(solver.time)
        mode.append(float(coef[1]))
        rough.append(float(np.sqrt(np.mean((roof[inner] - basis @ coef) ** 2))) if inner.sum() >= 3 else np.nan)
        rain.append(int((x[fluid, 1] < roof[col] - spacing).sum()))
        volume.append(big.volume)
        count.append(len(bubbles))
        pressure.append(big.pressure - p.ambient_pressure)
        mass.append(big.vapour_mass)
        vented.append(solver.bubbles.vented_mass)
        if frame_times and solver.time >= frame_times[0] - 1e-12:
            frame_times.pop(0)
            snaps.append((solver.time, x, kinds))
        if stop is not None and stop():
            ended = "stopped"
            break
    times = np.array(times)
    mode = np.array(mode)
    theory = roof_linear_history(times, mode[0], k, depth, p.gravity, capillary)[:, 0] if len(times) else np.zeros(0)
    return {
        "times": times,
        "mode": mode,
        "roughness": np.array(rough),
        "rain": np.array(rain),
        "volume": np.array(volume),
        "count": np.array(count),
        "pressure": np.array(pressure),
        "vapour_mass": np.array(mass),
        "vented": np.array(vented),
        "theory": theory,
        "n2": roof_modes(k, depth, p.gravity, capillary),
        "steps": steps,
        "ended": ended,
        "frames": snaps,
    }


def fitted_growth_rate(run: dict, width: float, *, low: float = 1.5, high: float = 0.3):
    """(n_mps, n_theory, (t_a, t_b)): the slopes [1/s] of ln a_1 fitted by a line over the times where linear
    theory's a_1 lies between low a_1(0) and high / k (the linear range, k = pi / W), for the run and for theory
    (a start from rest grows as cosh, not as e^{nt}: fitting both over one window compares like with like); None
    where the theory does not grow that far in the run, or the run's a_1 is not positive all through the window."""
    t, a, theory = run["times"], run["mode"], run["theory"]
    if len(t) < 5:
        return None
    window = (theory > low * theory[0]) & (theory < high * width / np.pi)
    if window.sum() < 5 or not np.all(a[window] > 0.0):  # (nan: a pinched roof)
        return None
    n_mps = float(np.polyfit(t[window], np.log(a[window]), 1)[0])
    n_theory = float(np.polyfit(t[window], np.log(theory[window]), 1)[0])
    return n_mps, n_theory, (float(t[window][0]), float(t[window][-1]))
