"""warp-mps: the Moving Particle Semi-implicit method (Koshizuka & Oka) on NVIDIA Warp."""

__version__ = "0.1.0"

from .params import PRESETS, LatticeConstants, MPSParams, ParameterError, lattice_constants
from .scenes import SCENES, Scene, build_scene
from .solver import MPSSolver, SimulationDiverged, StepStats

__all__ = [
    "PRESETS",
    "SCENES",
    "LatticeConstants",
    "MPSParams",
    "MPSSolver",
    "ParameterError",
    "Scene",
    "SimulationDiverged",
    "StepStats",
    "__version__",
    "build_scene",
    "lattice_constants",
]
