"""eadfa: the Enhanced A*-DWA Fusion Algorithm as a command-line tool and a library."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("eadfa")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
