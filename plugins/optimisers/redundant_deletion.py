"""Once-optimisation: redundant point deletion (SPEC §3.1)."""

from __future__ import annotations

import numpy as np

from eadfa_cli.plugin_api import FLOAT64, GlobalOptimizer, OptimiseContext, kernel
from eadfa_cli.registry import register


@register("optimizer", "redundant-deletion")
class RedundantDeletion(GlobalOptimizer):
    summary = "paper stage 1: drop collinear points and points whose neighbours see each other at d_th"
    kernels = ("stages.redundant_deletion",)

    def optimise(self, points: np.ndarray, ctx: OptimiseContext) -> np.ndarray:
        # the loop runs in one kernel: walk B with A = last kept point, C = the point after B;
        # B is redundant when A, B, C are collinear or A sees C at d_th (ctx.segment_clear)
        return kernel("stages.redundant_deletion")(*ctx.map_args, np.ascontiguousarray(points, FLOAT64), ctx.d_th)
