"""warp-mps: the Moving Particle Semi-implicit method (Koshizuka & Oka) on NVIDIA Warp."""

from pathlib import Path as _Path

__version__ = "0.1.0"

# In a source checkout (e.g. `python -m warp_mps` from the repository root) kernels/ sits beside this
# package, while an install maps it to warp_mps/kernels (pyproject package-dir): let the same name resolve.
_checkout = _Path(__file__).resolve().parent.parent
if not (_Path(__file__).parent / "kernels").is_dir() and (_checkout / "kernels" / "__init__.py").is_file():
    __path__.append(str(_checkout))

from .params import PRESETS, LatticeConstants, MPSParams, ParameterError, lattice_constants  # noqa: E402
from .scenes import SCENES, Scene, build_scene  # noqa: E402
from .solver import MPSSolver, SimulationDiverged, StepStats  # noqa: E402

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
