"""The three terms of the paper's DWA objective, each a small evaluator plugin."""

from __future__ import annotations

import numpy as np

from eadfa_cli.plugin_api import Candidates, Evaluator, StepContext
from eadfa_cli.registry import register


@register("evaluator", "heading")
class Heading(Evaluator):
    summary = "pi - |bearing from the rollout end to the local goal - end heading|"

    def raw(self, cands: Candidates, ctx: StepContext) -> np.ndarray:
        phi = np.arctan2(ctx.goal[1] - cands.end[:, 1], ctx.goal[0] - cands.end[:, 0])
        diff = np.mod(phi - cands.end[:, 2] + np.pi, 2 * np.pi) - np.pi
        return np.pi - np.abs(diff)


@register("evaluator", "safety")
class Safety(Evaluator):
    summary = "gap to obstacles (endpoint/guarded: at the rollout end; trajectory: minimum), saturated at d_sat"

    def raw(self, cands: Candidates, ctx: StepContext) -> np.ndarray:
        dist = cands.min_gap if ctx.safety_form == "trajectory" else cands.end_gap
        return np.minimum(np.maximum(dist, 0.0), ctx.d_sat)


@register("evaluator", "velocity")
class Velocity(Evaluator):
    summary = "the candidate's linear speed"

    def raw(self, cands: Candidates, ctx: StepContext) -> np.ndarray:
        return np.asarray(cands.v, dtype=np.float64).copy()
