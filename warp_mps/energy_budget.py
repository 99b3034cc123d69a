"""Where the waves' energy goes (issue 4): a linear standing wave with an exact reference, and an energy budget per
stage of the MPS step, kept off the solver's hot path (a subclass that records the velocity after each stage).

The standing wave (sloshing mode 1 of a closed 2D tank, length L, depth h; Lamb 1932, art. 257): from the flat
surface with the linear potential-flow velocity field u = grad phi,
    phi = (a omega / k) cosh(k y) / sinh(k h) cos(k x) cos(omega t),  k = pi / L,  omega^2 = g k tanh(k h),
(y from the bed) the surface rises as eta = a cos(k x) sin(omega t); the wave energy per unit width is
E = rho g a^2 L / 4.

The budget (`BudgetSolver`): over one step u^n -> u^{n+1} every stage s adds a velocity increment du_s to each fluid
particle (sum_s du_s = u^{n+1} - u^n). Its work is taken at the step's mean velocity,
    W_s = sum_i m du_s,i . (u^n_i + u^{n+1}_i) / 2,
so sum_s W_s = KE^{n+1} - KE^n exactly, whatever the order of the stages. (The kinetic energy before and after
each stage, in sequence, is recorded too, but there gravity adds m g^2 dt^2 / 2 per particle and step that the
pressure takes back, a splitting term ~70 times the wave energy per period: not a dissipation.) The potential
energy changes only where positions change: the position update r^{n+1} = r^n + dt u^{n+1} (symplectic Euler),
and the particle shift where it is on. Gravity's work and the update's potential energy change cancel to
    W_g + dPE = sum_i m g dt (v^{n+1}_i - v^n_i) / 2  (constant dt),
a bounded, telescoping term: the "time integration" row. So
    E^{n+1} - E^n = W_viscosity + W_collision + W_pressure + W_shift + (W_g + dPE_update) + dPE_shift  (exact).

The pressure stage's work is split along eq. 6 with the step's own pressure: the gradient of the solved P (before
the P >= 0 clamp, P_i itself), the clamp's part, and the minimum-pressure part (P_i -> min_j P_j); and by particle:
on the free surface (n* < beta n0) or not.

The same increments projected on the wave's mode U (the velocity field above at t = 0, on the particles' labels
r^0) give the mode's share: A = sum m u . U / sum m |U|^2, and W^mode_s = M (A^n + A^{n+1}) / 2 dA_s, M = sum m |U|^2,
sum_s W^mode_s = M (A^{n+1}^2 - A^n^2) / 2 exactly. Gravity does no work on mode 1 (sum m U_y = 0: cos k x over
a half wavelength); the pressure both restores the mode (a conservative part that returns to zero where the surface
is flat, at the kinetic energy's peaks) and may damp it, so the cumulative modal works are read at those peaks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from . import kernels as K
from .params import MPSParams
from .scenes import FLUID, Scene, build_scene
from .solver import MPSSolver

__all__ = [
    "STAGES",
    "PRESSURE_PARTS",
    "StandingWave",
    "standing_wave",
    "standing_wave_viscous_decay",
    "BudgetSolver",
    "fit_damped_cosine",
    "flat_surface_times",
    "losses_per_period",
]

STAGES = ("viscosity", "gravity", "collision", "pressure", "shift")
"""Velocity increments of a step, in the order the step applies them (shift: positions only, du = 0)."""

PRESSURE_PARTS = ("gradient", "clamp", "minimum")
"""The pressure stage's increment split along eq. 6 (see the module docstring)."""

MODE_KEYS = (
    [f"M_{s}" for s in STAGES]
    + [f"M_pressure_{p}" for p in PRESSURE_PARTS]
    + ["M_pressure_surface", "M_pressure_interior", "dKE_mode"]
)
"""The budget's keys of the works on the mode (BudgetSolver with a mode)."""


@dataclass(frozen=True)
class StandingWave:
    """Linear theory of the tank's mode 1 [SI]."""

    length: float
    depth: float
    amplitude: float
    gravity: float
    wavenumber: float = field(init=False)
    omega: float = field(init=False)

    def __post_init__(self):
        k = math.pi / self.length
        object.__setattr__(self, "wavenumber", k)
        object.__setattr__(self, "omega", math.sqrt(self.gravity * k * math.tanh(k * self.depth)))

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega

    def energy(self, density: float) -> float:
        """E = rho g a^2 L / 4 [J/m] (per unit width)."""
        return density * self.gravity * self.amplitude**2 * self.length / 4.0

    def velocity(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """(N, 3) u = grad phi at t = 0 (x from the left wall, y from the bed) [m/s]."""
        k, h, a, w = self.wavenumber, self.depth, self.amplitude, self.omega
        u = np.zeros((len(x), 3))
        u[:, 0] = -a * w * np.cosh(k * y) / math.sinh(k * h) * np.sin(k * x)
        u[:, 1] = a * w * np.sinh(k * y) / math.sinh(k * h) * np.cos(k * x)
        return u


def standing_wave_viscous_decay(wave: StandingWave, nu: float) -> dict:
    """Amplitude decay rates [1/s] of linear viscous theory: 'interior' 2 nu k^2 (Lamb 1932, art. 348) and the
    laminar Stokes layers on the bed and the two end walls (time-mean dissipation (rho / 2) U^2 sqrt(nu omega / 2)
    per unit area under a tangential velocity amplitude U; Hunt 1952), gamma = D / (2 E); 'total' their sum."""
    k, h, a, w, L = wave.wavenumber, wave.depth, wave.amplitude, wave.omega, wave.length
    layer = 0.5 * math.sqrt(nu * w / 2.0)  # D / (rho U^2)
    amp = a * w / math.sinh(k * h)
    bed = layer * amp**2 * L / 2.0  # U = amp sin(kx) on the bed: mean of sin^2 over L is 1/2
    # U = amp sinh(k y) on each end wall (|cos k x| = 1): int_0^h sinh^2 = (sinh(2kh) / (2k) - h) / 2
    walls = 2.0 * layer * amp**2 * 0.5 * (math.sinh(2.0 * k * h) / (2.0 * k) - h)
    energy = wave.energy(1.0)
    interior = 2.0 * nu * k * k
    return {
        "interior": interior,
        "walls": (bed + walls) / (2.0 * energy),
        "total": interior + (bed + walls) / (2.0 * energy),
    }


def standing_wave(
    params: MPSParams, *, depth: float = 0.15, amplitude: float = 0.05, tank_height: float = 1.6
) -> tuple[Scene, StandingWave]:
    """Still-water tank of length 2 depth, filled to `depth` [m], the fluid given mode 1's velocity field of
    amplitude `amplitude` depth (flat surface, maximal speed; see the module docstring). tank_height: side walls
    / depth. Returns the scene and its linear theory (L, h: the lattice's filled extents)."""
    if params.dim != 2:
        raise ValueError("standing_wave: 2D only")
    scene = build_scene(
        "still_water", params, water_depth=depth, tank_width=2.0 * depth, tank_height=tank_height * depth
    )
    l0 = params.particle_spacing
    fluid = scene.kinds == FLUID
    length = round(2.0 * depth / l0) * l0
    wave = StandingWave(length, scene.info["water_depth"], amplitude * scene.info["water_depth"], params.gravity)
    x, y = scene.positions[:, 0].astype(np.float64), scene.positions[:, 1].astype(np.float64)
    velocities = np.zeros((scene.particle_count, 3))
    velocities[fluid] = wave.velocity(x[fluid], y[fluid])
    scene.velocities = velocities.astype(np.float32)
    scene.info["standing_wave"] = wave
    return scene, wave


class BudgetSolver(MPSSolver):
    """MPSSolver that records each stage's velocity increment of every fluid particle (host copies) and
    accumulates the energy budget of the module docstring. The stage graphs are off (the recording is host
    work between the stages); the step is otherwise the solver's own, bit for bit (tests/test_energy_budget.py).

    `mode`: (N, 3) velocity field [m/s] for the modal budget (on the particles' labels), or None.
    After each step `last` holds that step's works [J/m] and `totals` their sums since the start.
    """

    def __init__(self, scene: Scene, params: MPSParams, *, device: str | None = None, mode: np.ndarray | None = None):
        super().__init__(scene, params.replace(stage_graphs=False), device=device)
        self._fluid = np.flatnonzero(scene.kinds == FLUID)
        l0 = self.params.particle_spacing
        self.mass = self.params.density * l0**self.params.dim  # [kg/m] in 2D (per unit width)
        self.gravity_vector = np.array([0.0, -self.params.gravity if "gravity" in scene.physics else 0.0, 0.0])
        self._mode = None if mode is None else np.asarray(mode, np.float64)[self._fluid]
        if self._mode is not None:
            self.mode_mass = self.mass * float((self._mode**2).sum())
        self._split = (
            not self.params.cmps_gradient and self.bubbles is None and self.surface_tension is None
        )  # eq. 6 of kernels.correction: its parts can be recomputed
        if self._split:
            self._plain = self._make_constants()
            self._plain.minimum_pressure_gradient = 0
            self._scratch_x = wp.zeros_like(self.positions)
            self._scratch_u = [wp.zeros_like(self.velocities) for _ in range(2)]
        self.keys = (
            [f"W_{s}" for s in STAGES]
            + [f"W_pressure_{p}" for p in PRESSURE_PARTS]
            + ["W_pressure_surface", "W_pressure_interior", "dPE_update", "dPE_shift", "time_integration"]
            + [f"seq_{s}" for s in STAGES]
            + ["dKE", "dPE", "dE"]
        )
        if self._mode is not None:
            self.keys += MODE_KEYS
        self.totals = dict.fromkeys(self.keys, 0.0)
        self.last: dict[str, float] = {}

    def reset_budget(self) -> None:
        """Restart the sums (`totals`) from zero, e.g. after a settling run."""
        self.totals = dict.fromkeys(self.keys, 0.0)

    def add_mode(self, velocity) -> np.ndarray:
        """Add the mode's velocity field `velocity(x, y)` -> (N, 3) [m/s], evaluated at the fluid particles' current
        positions (which become its labels), to their velocities; the budget restarts from zero. Returns the
        field on the fluid particles."""
        x = self._host(self.positions)
        mode = np.asarray(velocity(x[:, 0], x[:, 1]), np.float64)
        u = self.velocities.numpy().astype(np.float64)
        u[self._fluid] += mode
        self.velocities.assign(u.astype(np.float32))
        self._mode = mode
        self.mode_mass = self.mass * float((mode**2).sum())
        if "dKE_mode" not in self.keys:
            self.keys += MODE_KEYS
        self.totals = dict.fromkeys(self.keys, 0.0)
        return mode

    # -- recording stages -----------------------------------------------------------------------------
    def _host(self, a: wp.array) -> np.ndarray:
        return a.numpy()[self._fluid].astype(np.float64)

    def _apply_explicit_forces(self) -> None:
        super()._apply_explicit_forces()
        self._u_explicit = self._host(self.velocities_star)

    def _apply_collisions(self) -> None:
        super()._apply_collisions()
        self._u_collision = self._host(self.velocities_star)

    def _correct(self) -> None:
        self._u_before_correction = self._host(self.velocities_star)
        self._surface = self.free_surface.numpy()[self._fluid].astype(bool)
        if self._split:
            # eq. 6 with the solved P before the clamp (P_i itself), and with the clamped P (P_i itself): the
            # kernel of the step, into scratch arrays
            raw = self.pcg.x
            if self.pcg.dtype != wp.float32:
                raw = wp.zeros_like(self.pressure)
                wp.launch(K.cast_values, dim=self.particle_count, inputs=[self.pcg.x, raw], device=self.device)
            for pressure, out in ((raw, self._scratch_u[0]), (self.pressure, self._scratch_u[1])):
                wp.launch(
                    K.apply_pressure_gradient,
                    dim=self.particle_count,
                    inputs=[
                        self._plain,
                        self.positions_star,
                        self.velocities_star,
                        pressure,
                        self.kinds,
                        self.neighbors,
                        self.neighbor_counts,
                        self._time_step,
                    ],
                    outputs=[self._scratch_x, out],
                    device=self.device,
                )
            self._u_raw_plain = self._host(self._scratch_u[0])
            self._u_clamped_plain = self._host(self._scratch_u[1])
        super()._correct()
        self._u_corrected = self._host(self.velocities)
        self._x_corrected = self._host(self.positions)

    # -- the step -------------------------------------------------------------------------------------
    def step(self, dt: float | None = None):
        dt = self.next_time_step() if dt is None else dt
        u0, x0 = self._host(self.velocities), self._host(self.positions)
        self._u_collision = None
        stats = super().step(dt)
        u1, x1 = self._host(self.velocities), self._host(self.positions)
        g = self.gravity_vector
        du_g = np.broadcast_to(g * dt, u0.shape)
        u_star = self._u_explicit
        u_coll = u_star if self._u_collision is None else self._u_collision
        du = {
            "viscosity": u_star - u0 - du_g,
            "gravity": du_g,
            "collision": u_coll - u_star,
            "pressure": self._u_corrected - self._u_before_correction,
            "shift": u1 - self._u_corrected,  # velocities untouched by the shift (zero), kept for exactness
        }
        mean = 0.5 * (u0 + u1)
        m = self.mass
        rec = {f"W_{s}": m * float((d * mean).sum()) for s, d in du.items()}
        if self._split:
            parts = {
                "gradient": self._u_raw_plain - self._u_before_correction,
                "clamp": self._u_clamped_plain - self._u_raw_plain,
                "minimum": self._u_corrected - self._u_clamped_plain,
            }
        else:
            parts = {"gradient": du["pressure"], "clamp": 0.0 * u0, "minimum": 0.0 * u0}
        rec.update({f"W_pressure_{p}": m * float((d * mean).sum()) for p, d in parts.items()})
        work = (du["pressure"] * mean).sum(axis=1)
        rec["W_pressure_surface"] = m * float(work[self._surface].sum())
        rec["W_pressure_interior"] = m * float(work[~self._surface].sum())
        # potential energy -m g . r: the position update to r^{n+1} = r^n + dt u^{n+1}, then the shift
        rec["dPE_update"] = -m * float(((self._x_corrected - x0) @ g).sum())
        rec["dPE_shift"] = -m * float(((x1 - self._x_corrected) @ g).sum())
        rec["time_integration"] = rec["W_gravity"] + rec["dPE_update"]
        # kinetic energy before and after each stage, in sequence
        ke = [0.5 * m * float((u * u).sum()) for u in (u0, u0 + du_g, u_star, u_coll, self._u_corrected, u1)]
        # u0 + du_g: gravity first, then viscosity (the kernel adds both at once)
        rec["seq_gravity"], rec["seq_viscosity"] = ke[1] - ke[0], ke[2] - ke[1]
        rec["seq_collision"], rec["seq_pressure"], rec["seq_shift"] = ke[3] - ke[2], ke[4] - ke[3], ke[5] - ke[4]
        rec["dKE"] = ke[5] - ke[0]
        rec["dPE"] = rec["dPE_update"] + rec["dPE_shift"]
        rec["dE"] = rec["dKE"] + rec["dPE"]
        if self._mode is not None:
            U, M = self._mode, self.mode_mass
            a0, a1 = m * float((u0 * U).sum()) / M, m * float((u1 * U).sum()) / M
            amean = 0.5 * (a0 + a1)
            for s, d in du.items():
                rec[f"M_{s}"] = amean * m * float((d * U).sum())
            for p, d in parts.items():
                rec[f"M_pressure_{p}"] = amean * m * float((d * U).sum())
            modal = (du["pressure"] * U).sum(axis=1)
            rec["M_pressure_surface"] = amean * m * float(modal[self._surface].sum())
            rec["M_pressure_interior"] = amean * m * float(modal[~self._surface].sum())
            rec["dKE_mode"] = 0.5 * M * (a1 * a1 - a0 * a0)
            self.mode_amplitude = a1
        for key, value in rec.items():
            self.totals[key] += value
        self.last = rec
        return stats

    def energies(self) -> dict[str, float]:
        """Kinetic and potential (-m g . r) energy of the fluid now [J/m]; the mode's amplitude A and kinetic
        energy M A^2 / 2 where a mode is given."""
        u, x = self._host(self.velocities), self._host(self.positions)
        out = {"KE": 0.5 * self.mass * float((u * u).sum()), "PE": -self.mass * float((x @ self.gravity_vector).sum())}
        if self._mode is not None:
            a = self.mass * float((u * self._mode).sum()) / self.mode_mass
            out["A"], out["KE_mode"] = a, 0.5 * self.mode_mass * a * a
        return out


def fit_damped_cosine(t: np.ndarray, a: np.ndarray, omega_guess: float) -> dict:
    """Least-squares A(t) = A0 exp(-gamma t) cos(omega t + phi) + c: omega [rad/s], gamma [1/s] and their
    standard errors from the fit's covariance."""
    from scipy.optimize import curve_fit

    def model(t, a0, gamma, omega, phi, c):
        return a0 * np.exp(-gamma * t) * np.cos(omega * t + phi) + c

    p0 = [float(np.abs(a).max()), 0.1, omega_guess, 0.0, 0.0]
    popt, pcov = curve_fit(model, t, a, p0=p0, maxfev=20000)
    err = np.sqrt(np.diag(pcov))
    if popt[0] < 0:
        popt[0], popt[3] = -popt[0], popt[3] + math.pi
    residual = a - model(t, *popt)
    return {
        "amplitude": float(popt[0]),
        "gamma": float(popt[1]),
        "gamma_err": float(err[1]),
        "omega": float(popt[2]),
        "omega_err": float(err[2]),
        "phase": float(popt[3]),
        "offset": float(popt[4]),
        "residual_rms": float(np.sqrt(np.mean(residual**2))),
    }


def flat_surface_times(fit: dict, duration: float) -> np.ndarray:
    """Times [s] in [0, duration] where the fitted A(t) = A0 e^(-gamma t) cos(omega t + phi) peaks: the mode's
    surface is flat there (its potential energy zero), so a conservative force's cumulative work on it is zero."""
    n0 = math.ceil(fit["phase"] / math.pi - 1e-9)
    n = np.arange(n0, n0 + int(duration * fit["omega"] / math.pi) + 2)
    times = (n * math.pi - fit["phase"]) / fit["omega"]
    return times[(times >= 0.0) & (times <= duration)]


def losses_per_period(t: np.ndarray, cumulative: np.ndarray, flat: np.ndarray, energy, period: float) -> float:
    """A stage's work on the mode between the first and the last flat-surface time, over the time integral of the
    mode's energy there (`energy`: a function of t, e.g. the fitted envelope E0 A0^2 e^(-2 gamma t)), per period:
    its share of d ln E / dt, times T. A conservative force contributes nothing (its work is minus the change of
    a potential energy that is zero at every flat time); for E = E0 e^(-2 gamma t) the stages sum to -2 gamma T."""
    if len(flat) < 2:
        return float("nan")
    w = np.interp(flat[[0, -1]], t, cumulative)
    s = np.linspace(flat[0], flat[-1], 2001)
    e = energy(s)
    integral = float(np.sum(0.5 * (e[1:] + e[:-1]) * np.diff(s)))
    return float((w[1] - w[0]) / integral * period)
