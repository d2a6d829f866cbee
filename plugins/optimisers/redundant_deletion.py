"""Once-optimisation: redundant point deletion (SPEC §3.1)."""

from __future__ import annotations

import numpy as np

from eadfa_cli.plugin_api import GlobalOptimizer, OptimiseContext
from eadfa_cli.registry import register


@register("optimizer", "redundant-deletion")
class RedundantDeletion(GlobalOptimizer):
    summary = "paper stage 1: drop collinear points and points whose neighbours see each other at d_th"

    def optimise(self, points: np.ndarray, ctx: OptimiseContext) -> np.ndarray:
        if len(points) <= 2:
            return points.copy()
        kept = [points[0]]
        a = points[0]
        for i in range(1, len(points) - 1):
            b, c = points[i], points[i + 1]
            cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
            if cross == 0.0 or ctx.segment_clear(a, c):
                continue  # B is redundant: A stays the last kept point
            kept.append(b)
            a = b
        kept.append(points[-1])
        return np.array(kept, dtype=np.float64)
