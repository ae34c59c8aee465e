"""wetdem: discrete element simulation of wet granular materials in the pendular regime."""

from importlib.metadata import PackageNotFoundError, version

from . import _core, capillary

try:
    __version__ = version("wetdem")
except PackageNotFoundError:  # running from a source tree without metadata
    __version__ = _core.__version__

__all__ = ["__version__", "capillary"]
