"""The identity optimiser: keep the A* path as it is."""

from __future__ import annotations

import numpy as np

from eadfa_cli.plugin_api import GlobalOptimizer, OptimiseContext
from eadfa_cli.registry import register


@register("optimizer", "none")
class NoOptimisation(GlobalOptimizer):
    summary = "identity: the A* cell path unchanged"

    def optimise(self, points: np.ndarray, ctx: OptimiseContext) -> np.ndarray:
        return points.copy()
