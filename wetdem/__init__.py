"""wetdem: discrete element simulation of wet granular materials in the pendular regime.

A compiled C++ kernel (OpenMP) advances spheres with contact laws and capillary bridge laws;
this package builds scenes, validates inputs and returns NumPy arrays. SI units throughout;
stresses and strains compression positive.
"""

from importlib.metadata import PackageNotFoundError, version

from . import _core, analysis, capillary, history, io, packing, paths, psd, stability, studies
from .domain import PeriodicCell, WallBox
from .errors import SimulationError
from .history import History
from .materials import Material
from .paths import PathResult
from .scene import Scene, estimate_timestep
from .sweep import sweep
from .threads import get_num_threads, num_threads, set_num_threads
from .water import Water

try:
    __version__ = version("wetdem")
except PackageNotFoundError:  # running from a source tree without metadata
    __version__ = _core.__version__

__all__ = [
    "__version__",
    "Material",
    "PeriodicCell",
    "WallBox",
    "Scene",
    "Water",
    "SimulationError",
    "History",
    "PathResult",
    "estimate_timestep",
    "get_num_threads",
    "set_num_threads",
    "num_threads",
    "sweep",
    "analysis",
    "capillary",
    "history",
    "io",
    "packing",
    "paths",
    "psd",
    "stability",
    "studies",
]
