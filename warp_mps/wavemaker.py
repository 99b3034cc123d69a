"""Wavemaker motion (paper 4.2, Fig. 10; Koshizuka, Nobe & Oka 1998): a vertical wall driven to make waves
of height H and period T in water of depth h.

Three types, each ramped up smoothly over `ramp_periods` periods (r(t) = (1 - cos(pi t / T_r)) / 2):

- "piston": the whole wall moves by xi(t) = r (S/2) sin(omega t); stroke S from linear wavemaker theory
  (Dean & Dalrymple, Water Wave Mechanics, sec. 6.2): H/S = 2 (cosh 2kh - 1) / (sinh 2kh + 2kh).
- "flap", hinged at the bed: xi(y, t) = r (S/2) sin(omega t) y/h, with
  H/S = 4 (sinh kh / kh) (kh sinh kh - cosh kh + 1) / (sinh 2kh + 2kh).
- "stokes2" (default; the paper's "non-linear motion whose amplitude changes vertically to follow
  finite-amplitude waves"): every wall particle moves with the horizontal particle velocity of a
  second-order Stokes wave (Dean & Dalrymple, sec. 11.2) at its height y above the bed, at x = 0:
      u(y, t) = (H omega / 2) cosh(ky) / sinh(kh) cos(omega t)
                + (3/16) H^2 k omega cosh(2ky) / sinh^4(kh) cos(2 omega t),
  so the wall reproduces the kinematics of the wave it should radiate (a flexible generator: no
  evanescent modes to first order, the bound second harmonic is generated, no free one).

k comes from the linear dispersion relation omega^2 = g k tanh(kh).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["WAVEMAKER_TYPES", "WavemakerMotion", "wavenumber", "group_velocity", "linear_stroke", "make_motion"]

WAVEMAKER_TYPES = {"piston": 0, "flap": 1, "stokes2": 2}


def wavenumber(period: float, depth: float, gravity: float = 9.81) -> float:
    """k [1/m] solving omega^2 = g k tanh(k h) (Newton from the deep- or shallow-water guess)."""
    omega = 2.0 * math.pi / period
    k = max(omega**2 / gravity, omega / math.sqrt(gravity * depth))
    for _ in range(50):
        f = gravity * k * math.tanh(k * depth) - omega**2
        df = gravity * math.tanh(k * depth) + gravity * k * depth / math.cosh(k * depth) ** 2
        step = f / df
        k -= step
        if abs(step) < 1e-14 * k:
            break
    return k


def group_velocity(k: float, depth: float, omega: float) -> float:
    """Linear group velocity c_g = n omega / k [m/s], n = (1 + 2kh / sinh 2kh) / 2."""
    kh = k * depth
    return 0.5 * (1.0 + 2.0 * kh / math.sinh(2.0 * kh)) * omega / k


def linear_stroke(kind: str, height: float, k: float, depth: float) -> float:
    """Stroke S [m] (peak to peak at the still-water level) of a piston or bed-hinged flap for waves of height H."""
    kh = k * depth
    if kind == "piston":
        ratio = 2.0 * (math.cosh(2 * kh) - 1.0) / (math.sinh(2 * kh) + 2 * kh)
    elif kind == "flap":
        ratio = 4.0 * (math.sinh(kh) / kh) * (kh * math.sinh(kh) - math.cosh(kh) + 1.0) / (math.sinh(2 * kh) + 2 * kh)
    else:
        raise ValueError(f"wavemaker = {kind!r}: a linear stroke exists for piston and flap")
    return height / ratio


@dataclass(frozen=True)
class WavemakerMotion:
    """Everything the wall-motion kernel needs (SI units)."""

    kind: str
    height: float
    """H [m]"""
    period: float
    """T [s]"""
    depth: float
    """h [m]"""
    wavenumber: float
    """k [1/m]"""
    stroke: float
    """S [m] (piston, flap); 0 for stokes2"""
    ramp_time: float
    """[s]"""

    @property
    def omega(self) -> float:
        return 2.0 * math.pi / self.period

    @property
    def wavelength(self) -> float:
        return 2.0 * math.pi / self.wavenumber

    @property
    def group_velocity(self) -> float:
        """c_g [m/s] in the flat part."""
        return group_velocity(self.wavenumber, self.depth, self.omega)

    def gauge_window(self, x_gauge: float, shoreline: float) -> tuple[float, float]:
        """[s] from the first full-height wave at x_gauge (ramp end + travel at c_g) to the return of that wave
        from the shoreline; what comes back inside it was sent during the ramp."""
        c = self.group_velocity
        return self.ramp_time + x_gauge / c, self.ramp_time + (2.0 * shoreline - x_gauge) / c

    def displacement(self, y: float, t: float) -> tuple[float, float]:
        """(xi, dxi/dt) of the wall at height y [m] above the bed and time t [s] (host reference of the kernel)."""
        w, k, h, H = self.omega, self.wavenumber, self.depth, self.height
        if t < self.ramp_time:
            r = 0.5 * (1.0 - math.cos(math.pi * t / self.ramp_time))
            dr = 0.5 * math.pi / self.ramp_time * math.sin(math.pi * t / self.ramp_time)
        else:
            r, dr = 1.0, 0.0
        if self.kind == "stokes2":
            a1 = 0.5 * H * math.cosh(k * y) / math.sinh(k * h)
            a2 = 3.0 / 32.0 * H * H * k * math.cosh(2 * k * y) / math.sinh(k * h) ** 4
            xi = a1 * math.sin(w * t) + a2 * math.sin(2 * w * t)
            dxi = a1 * w * math.cos(w * t) + 2 * a2 * w * math.cos(2 * w * t)
        else:
            shape = 1.0 if self.kind == "piston" else max(y, 0.0) / h
            xi = 0.5 * self.stroke * shape * math.sin(w * t)
            dxi = 0.5 * self.stroke * shape * w * math.cos(w * t)
        return r * xi, dr * xi + r * dxi


def make_motion(
    kind: str, height: float, period: float, depth: float, *, ramp_periods: float = 2.0, gravity: float = 9.81
):
    if kind not in WAVEMAKER_TYPES:
        raise ValueError(f"wavemaker = {kind!r}: allowed values are {', '.join(WAVEMAKER_TYPES)}")
    k = wavenumber(period, depth, gravity)
    stroke = linear_stroke(kind, height, k, depth) if kind != "stokes2" else 0.0
    return WavemakerMotion(kind, height, period, depth, k, stroke, ramp_periods * period)
