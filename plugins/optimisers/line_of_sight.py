"""Line-of-sight shortcutting (string pulling): beyond the paper, a common baseline."""

from __future__ import annotations

import numpy as np

from eadfa_cli.plugin_api import GlobalOptimizer, OptimiseContext
from eadfa_cli.registry import register


@register("optimizer", "line-of-sight")
class LineOfSight(GlobalOptimizer):
    summary = "greedy string pulling: from each kept point jump to the farthest path point it sees at d_th"
    kernels = ("geometry.segment_clear",)

    def optimise(self, points: np.ndarray, ctx: OptimiseContext) -> np.ndarray:
        n = len(points)
        kept = [0]
        i = 0
        while i < n - 1:
            j = n - 1
            while j > i + 1 and not ctx.segment_clear(points[i], points[j]):
                j -= 1
            kept.append(j)
            i = j
        return points[kept].copy()
