"""Once-optimisation: redundant point deletion (SPEC §3.1)."""

from __future__ import annotations

import numpy as np

from eadfa_cli.plugin_api import GlobalOptimizer, OptimiseContext
from eadfa_cli.registry import register

_KERNEL = None


def _kernel():
    """``kernels.stages.redundant_deletion``; the first call in a process also loads its cached machine code
    (tens of ms) with a tiny problem."""
    global _KERNEL
    if _KERNEL is None:
        from eadfa_cli.kernels.stages import redundant_deletion

        pts = np.array([[0.5, 0.5], [1.5, 0.5], [1.5, 1.5]])
        redundant_deletion(np.zeros((2, 2), np.uint8), np.full((2, 2), 0.5), 1.0, 0.0, 0.0, pts, 0.1)
        _KERNEL = redundant_deletion
    return _KERNEL


@register("optimizer", "redundant-deletion")
class RedundantDeletion(GlobalOptimizer):
    summary = "paper stage 1: drop collinear points and points whose neighbours see each other at d_th"

    def __init__(self, params=None):
        super().__init__(params)
        _kernel()  # load the kernel here, not inside the timed optimise() of plan()'s first stage

    def optimise(self, points: np.ndarray, ctx: OptimiseContext) -> np.ndarray:
        # the loop runs in one kernel: walk B with A = last kept point, C = the point after B;
        # B is redundant when A, B, C are collinear or A sees C at d_th (ctx.segment_clear)
        g = ctx.grid
        pts = np.ascontiguousarray(points, dtype=np.float64)
        return (_KERNEL or _kernel())(g.occ, ctx.field, float(g.res), float(g.origin[0]), float(g.origin[1]),
                                      pts, float(ctx.d_th))
