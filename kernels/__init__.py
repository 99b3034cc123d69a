"""Warp kernels of warp-mps: one module per stage of the MPS step (paper Fig. 4), kernels only.

Every module disables adjoint generation: nothing here is differentiated, and compiles are
about twice as fast without it.
"""

from .boiling import remove_escaped_fluid  # issue 9 (engineer C)
from .bubbles import apply_pressure_gradient_gas, rasterise_void_distance  # issue 9
from .collision import apply_collisions
from .constants import DUMMY, FLUID, WALL, MPSConstants
from .correction import (
    apply_pressure_gradient,
    apply_velocity_filter,
    filter_laplacian,
    sum_fluid_weights,
)
from .density import compute_number_density, detect_free_surface
from .diagnostics import reduce_step_health
from .dirichlet import count_dirichlet_rows, pin_pressure_reference
from .explicit import apply_viscosity_and_gravity, apply_viscosity_and_gravity_linear_wall
from .inflow import INACTIVE, advance_inflow, remove_outflow
from .layout import (
    compute_number_density_row_major,
    multiply_pressure_matrix_row_major,
    transpose_rows,
    transpose_slots,
)
from .mafl import MAFLConstants, compute_relocation, convect_mafl, relocate_points
from .multigrid import (
    assemble_coarse_operator,
    assign_aggregates,
    coarsen_operator,
    factor_dense,
    fill_dense,
    invert_stencil_diagonal,
    prolong_to_cells,
    prolong_to_rows,
    restrict_row_residual,
    restrict_stencil_residual,
    smooth_cells_from_zero,
    smooth_rows,
    smooth_rows_from_zero,
    smooth_stencil,
    solve_dense,
)
from .neighbors import build_neighbor_list
from .operators import evaluate_divergence, evaluate_gradient, evaluate_laplacian
from .pcg import (
    cast_values,
    compute_alpha,
    compute_beta,
    init_scalars,
    residual,
    start_iteration,
    update_direction,
    update_running,
    update_solution,
)
from .phase_change import (  # issue 9
    PhaseChangeConstants,
    absorb_interface_heat,
    interface_mirror_deposit,
    interface_mirror_heat,
    mirror_ghost_temperature,
)
from .potential_tension import apply_potential_tension  # issue 9, session 5: inter-particle potential
from .pressure import (
    apply_surface_pressure,
    assemble_pressure_system,
    clamp_interior_negative_pressure,
    clamp_negative_pressure,
    initial_pressure_guess,
    multiply_pressure_matrix,
)
from .pressure_options import (
    QuietPressureConstants,
    apply_particle_shift,
    apply_pressure_gradient_cmps,
    assemble_pressure_system_quiet,
    compute_minimum_pressure,
    compute_number_density_and_rate,
    compute_particle_shift,
)
from .surface_tension import (
    SurfaceTensionConstants,
    add_laplace_pressure,
    compute_interface_normal,
    compute_turning_curvature,
    flag_outermost,
    impose_contact_angle,
)
from .thermal import (
    THERMAL_ADIABATIC,
    THERMAL_FIXED,
    THERMAL_FREE,
    ThermalConstants,
    conduct_heat,
    conduct_heat_least_squares,
    update_mirror_temperature,
)
from .thermal_band import (  # issue 9: the thermal band
    BandConstants,
    advance_band,
    band_to_particles,
    prepare_band,
    sample_particles,
)
from .wall_motion import WavemakerConstants, apply_wall_motion
from .weight import divergence_pair, gradient_pair, weight

__all__ = [
    "PhaseChangeConstants",  # issue 9 (engineer B)
    "apply_pressure_gradient_gas",
    "rasterise_void_distance",  # issue 9
    "remove_escaped_fluid",  # issue 9 (engineer C)
    "absorb_interface_heat",
    "interface_mirror_deposit",
    "interface_mirror_heat",
    "mirror_ghost_temperature",
    "compute_number_density_row_major",
    "multiply_pressure_matrix_row_major",
    "transpose_rows",
    "transpose_slots",
    "cast_values",
    "DUMMY",
    "FLUID",
    "WALL",
    "INACTIVE",
    "MAFLConstants",
    "MPSConstants",
    "THERMAL_ADIABATIC",
    "THERMAL_FIXED",
    "THERMAL_FREE",
    "ThermalConstants",
    "QuietPressureConstants",
    "WavemakerConstants",
    "advance_inflow",
    "apply_wall_motion",
    "apply_collisions",
    "apply_particle_shift",
    "apply_pressure_gradient_cmps",
    "apply_pressure_gradient",
    "filter_laplacian",  # the grid-scale velocity filter (sessions 8, 9)
    "apply_velocity_filter",
    "sum_fluid_weights",
    "apply_surface_pressure",
    "apply_viscosity_and_gravity",
    "apply_viscosity_and_gravity_linear_wall",
    "assemble_pressure_system",
    "assemble_pressure_system_quiet",
    "build_neighbor_list",
    "clamp_interior_negative_pressure",
    "clamp_negative_pressure",
    "compute_alpha",
    "compute_beta",
    "compute_minimum_pressure",
    "compute_number_density",
    "compute_relocation",
    "convect_mafl",
    "conduct_heat",
    "conduct_heat_least_squares",
    "compute_number_density_and_rate",
    "compute_particle_shift",
    "count_dirichlet_rows",
    "detect_free_surface",
    "divergence_pair",
    "evaluate_divergence",
    "evaluate_gradient",
    "evaluate_laplacian",
    "gradient_pair",
    "init_scalars",
    "initial_pressure_guess",
    "multiply_pressure_matrix",
    "pin_pressure_reference",
    "reduce_step_health",
    "relocate_points",
    "remove_outflow",
    "residual",
    "start_iteration",
    "update_direction",
    "update_mirror_temperature",
    "BandConstants",  # issue 9: the thermal band
    "advance_band",
    "band_to_particles",
    "prepare_band",
    "sample_particles",
    "update_running",
    "update_solution",
    "weight",
    # issue 9 (engineer A): surface tension
    "SurfaceTensionConstants",
    "add_laplace_pressure",
    "compute_interface_normal",
    "compute_turning_curvature",
    "flag_outermost",
    "impose_contact_angle",
    "apply_potential_tension",  # issue 9, session 5
    # issue 5: multigrid preconditioner
    "assemble_coarse_operator",
    "assign_aggregates",
    "coarsen_operator",
    "factor_dense",
    "fill_dense",
    "invert_stencil_diagonal",
    "prolong_to_cells",
    "prolong_to_rows",
    "restrict_row_residual",
    "restrict_stencil_residual",
    "smooth_cells_from_zero",
    "smooth_rows_from_zero",
    "smooth_rows",
    "smooth_stencil",
    "solve_dense",
]
