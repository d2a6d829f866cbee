"""Twice/thrice-optimisation: forward and reverse path relaxation (SPEC §3.2-3), one plugin."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict

from eadfa_cli.plugin_api import FLOAT64, GlobalOptimizer, OptimiseContext, kernel, param
from eadfa_cli.registry import register


class RelaxParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    direction: Literal["forward", "reverse"] = param("forward", "pass from the Start end (forward) or the Target end (reverse)")
    step: float = param(0.1, "candidate spacing along a segment, in cells (x resolution)", "cells", gt=0, le=10)


@register("optimizer", "relax")
class Relaxation(GlobalOptimizer):
    summary = "paper stages 2/3: slide each point toward the next while the previous point still sees it"
    kernels = ("stages.relax",)
    Params = RelaxParams

    def __init__(self, params: RelaxParams | None = None):
        super().__init__(params)
        self._reverse = self.params.direction == "reverse"

    def optimise(self, points: np.ndarray, ctx: OptimiseContext) -> np.ndarray:
        # the loop runs in one kernel: for each interior Q_i, with P the previous output point and
        # N the next input point, ctx.first_clear_candidate(P, Q_i, N, step) = k; k == 0 drops
        # Q_i, k > 0 moves it to N + k*step*(Q_i-N)/|Q_i-N|, -1 keeps it
        return kernel("stages.relax")(*ctx.map_args, np.ascontiguousarray(points, FLOAT64),
                                      self.params.step * ctx.map_args[2], ctx.d_th, self._reverse)
