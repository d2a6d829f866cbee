"""eadfa: the Enhanced A*-DWA Fusion Algorithm as a command-line tool and a library.

The library API (docs/library.md)::

    import eadfa_cli as eadfa
    world = eadfa.load_world("paper-20x20-s1")        # scenario + its map, ready to plan on
    result = eadfa.plan(world.grid, (1.5, 2.5), (18.5, 18.5))
    run = eadfa.simulate(world.scenario, world.grid)

The names below are imported on first use (PEP 562), so ``import eadfa_cli`` and ``eadfa --help``
load neither numpy nor numba.
"""

from __future__ import annotations

import sys as _sys

if _sys.argv and _sys.argv[0].rsplit("/", 1)[-1] == "eadfa":  # the console script: guard its start-up
    from . import _startguard  # noqa: F401  (Ctrl-C while it imports: one line, exit 130)

from importlib import import_module  # noqa: E402
from importlib.metadata import PackageNotFoundError, version  # noqa: E402
from typing import TYPE_CHECKING  # noqa: E402

try:
    __version__ = version("eadfa")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

# public name -> the module that defines it
_API = {
    "load_scenario": "loading",
    "load_map": "maps",
    "load_world": "world",
    "plan": "global_planner",
    "simulate": "sim",
}

__all__ = ["__version__", *_API]

if TYPE_CHECKING:  # what type checkers and IDEs see; at run time __getattr__ imports these
    from .global_planner import plan as plan
    from .loading import load_scenario as load_scenario
    from .maps import load_map as load_map
    from .sim import simulate as simulate
    from .world import load_world as load_world


def __getattr__(name: str):
    module = _API.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
