"""Host side of the quiet-pressure options (issue 8, kernels.pressure_options): which are on, their constants."""

from __future__ import annotations

import math

import numpy as np

from . import kernels as K
from .params import PRESSURE_SOURCES, LatticeConstants, MPSParams

__all__ = [
    "SHIFT_MAX_RATIO",
    "higher_order_laplacian_coefficient",
    "make_quiet_constants",
    "quiet_assembly",
]

SHIFT_MAX_RATIO = 0.2
"""Largest particle shift per step / l0 (Xu, Stansby & Laurence 2009 and Lind et al. 2012 cap the shift at a
fraction of the spacing)."""


def quiet_assembly(params: MPSParams) -> bool:
    """True where the Poisson equation is not the paper's (another source or the HL Laplacian)."""
    return params.pressure_source != "density" or params.higher_order_laplacian


def higher_order_laplacian_coefficient(dim: int, re_ratio: float) -> float:
    """C = 2d / sum_v r_e / |v| over the perfect lattice (|v| < r_e): the HL sum C sum_j (phi_j - phi_i) r_e / r^3
    is then exact for phi = |x|^2, as eq. 9's lambda makes eq. 8 [-]. Scale-free: r_e / |v| is a ratio."""
    m = int(math.ceil(re_ratio)) + 1
    axes = [np.arange(-m, m + 1)] * dim
    offsets = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim).astype(np.float64)
    r = np.linalg.norm(offsets, axis=1)
    inside = (r > 0) & (r < re_ratio)
    return 2.0 * dim / float(np.sum(re_ratio / r[inside]))


def make_quiet_constants(params: MPSParams, lattice: LatticeConstants) -> K.QuietPressureConstants:
    q = K.QuietPressureConstants()
    l0 = params.particle_spacing
    q.source = PRESSURE_SOURCES.index(params.pressure_source)  # the order of kernels.pressure_options.SOURCE_*
    q.mixed_weight = params.mixed_source_weight
    q.higher_order_laplacian = int(params.higher_order_laplacian)
    q.hl_coefficient = higher_order_laplacian_coefficient(params.dim, params.radius_laplacian)
    q.shifting = params.particle_shifting * l0 * l0 / lattice.n0_number_density
    q.shift_max = SHIFT_MAX_RATIO * l0
    return q
