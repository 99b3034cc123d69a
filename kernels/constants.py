"""Particle kinds and the constant struct every MPS kernel takes."""

import warp as wp

wp.set_module_options({"enable_backward": False})

FLUID = wp.constant(0)
"""Fluid particle: moves, in the pressure solve."""
WALL = wp.constant(1)
"""Inner wall layer: fixed or prescribed motion, in the pressure solve (paper 2.5)."""
DUMMY = wp.constant(2)
"""Outer wall layers: counted in the number density, not solved (paper 2.5)."""


@wp.struct
class MPSConstants:
    """Run constants, in SI units, filled once from the parameters and the lattice (see warp_mps.params)."""

    dim: int
    particle_spacing: float
    radius_number_density: float  # r_e [m] of eq. 5
    radius_gradient: float  # r_e [m] of eq. 6
    radius_laplacian: float  # r_e [m] of eq. 8 (viscosity and pressure Poisson)
    n0_number_density: float  # n0 of eq. 5 on a perfect lattice
    n0_gradient: float  # n0 of eq. 6
    n0_laplacian: float  # n0 of eq. 8
    lambda_laplacian: float  # lambda of eq. 9 [m^2]
    density: float  # rho [kg/m^3]
    kinematic_viscosity: float  # nu [m^2/s]
    gravity: wp.vec3  # f of eq. 2 [m/s^2]
    surface_threshold: float  # beta of eq. 11
    relaxation: float  # multiplier of the source of eq. 10 (1 = paper)
    compressibility: float  # artificial compressibility [1/Pa] (0 = paper)
    minimum_pressure_gradient: int  # 1: replace P_i by the neighbourhood minimum in eq. 6 (textbook)
    clamp_negative_pressure: int  # 1: P = max(P, 0) after the solve
    viscosity_enabled: int  # the scene declared viscosity
