"""Twice/thrice-optimisation: forward and reverse path relaxation (SPEC §3.2-3), one plugin."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict

from eadfa_cli.plugin_api import GlobalOptimizer, OptimiseContext, param
from eadfa_cli.registry import register


class RelaxParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    direction: Literal["forward", "reverse"] = param("forward", "pass from the Start end (forward) or the Target end (reverse)")
    step: float = param(0.1, "candidate spacing along a segment, in cells (x resolution)", "cells", gt=0, le=10)


@register("optimizer", "relax")
class Relaxation(GlobalOptimizer):
    summary = "paper stages 2/3: slide each point toward the next while the previous point still sees it"
    Params = RelaxParams

    def optimise(self, points: np.ndarray, ctx: OptimiseContext) -> np.ndarray:
        pts = [p.copy() for p in (points if self.params.direction == "forward" else points[::-1])]
        step = self.params.step * ctx.grid.res
        i = 1
        while i < len(pts) - 1:
            prev, cur, nxt = pts[i - 1], pts[i], pts[i + 1]
            k = ctx.first_clear_candidate(prev, cur, nxt, step)
            if k == 0:
                del pts[i]  # the next point itself is visible: Q_i is redundant
                continue
            if k > 0:
                u = (cur - nxt) / np.hypot(*(cur - nxt))
                pts[i] = nxt + k * step * u
            i += 1
        out = np.array(pts, dtype=np.float64)
        return out if self.params.direction == "forward" else out[::-1].copy()
