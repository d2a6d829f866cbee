"""Imported once by the sweep's fork server: load the modules and the cached kernels, so every
worker forked from it starts warm (a spawned worker paid ~1.5 s of imports and cache loads).

It also sets the fork server's ``sys.excepthook``, which reports a worker that fails while it
starts (the fork server calls it, then the worker exits): a worker started just as its sweep was
interrupted finds the sweep's semaphores and pipes gone (an ``OSError``/``EOFError``), and there
is nothing to report: the sweep has said "interrupted" already. Any other failure is printed."""

import sys as _sys

from .global_planner import warm_kernels
from .local_planner import LocalPlanner  # noqa: F401
from .sim import simulate


def _quiet_when_orphaned(exc_type, exc, tb):
    if issubclass(exc_type, (OSError, EOFError)):
        return
    _sys.__excepthook__(exc_type, exc, tb)


_sys.excepthook = _quiet_when_orphaned

warm_kernels()
try:  # a 0.3 s run on a 3x3 map loads every kernel of the loop (rollouts, scoring, obstacles)
    import numpy as _np

    from .loading import load_scenario
    from .types import Grid

    _scn = load_scenario(None, ["start=[0.5, 0.5]", "goal=[2.5, 2.5]", "sim.max_time=0.3",
                                'obstacles=[{kind="pingpong", points=[[2.5, 0.5], [2.5, 1.5]], speed=0.2}]'])[0]
    simulate(_scn, Grid(occ=_np.zeros((3, 3), _np.uint8)))
except Exception:  # warming is an optimisation only
    pass
