"""Imported once by the sweep's fork server: load the modules and the cached kernels, so every
worker forked from it starts warm (a spawned worker paid ~1.5 s of imports and cache loads)."""

from .global_planner import warm_kernels
from .local_planner import LocalPlanner  # noqa: F401
from .sim import simulate  # noqa: F401

warm_kernels()
try:
    import numpy as _np

    from .kernels.rollout import dwa_rollouts as _roll

    _e = _np.zeros(0)
    _roll(_np.zeros((2, 2), _np.uint8), 1.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.8, 0.7, 0.2, 0.9, 0.01,
          0.02, 0.1, 1.0, 0.4, 2.0, _e, _e, _e, _e, _e, 0, False)
except Exception:  # warming is an optimisation only
    pass
