"""The three terms of the paper's DWA objective (SPEC §4), each a small evaluator plugin.

Each is a kernel of ``eadfa_cli/kernels/scoring.py`` (``kernel_term``): the scorer computes it
there, and ``raw`` below calls the very same function, for a caller that wants the column alone.
"""

from __future__ import annotations

import numpy as np

from eadfa_cli.plugin_api import Candidates, Evaluator, StepContext, kernel
from eadfa_cli.registry import register

_SAFETY_FORMS = ("endpoint", "guarded", "trajectory")


@register("evaluator", "heading")
class Heading(Evaluator):
    summary = "pi - |bearing from the rollout end to the local goal - end heading|"
    kernel_term = "heading"

    def raw(self, cands: Candidates, ctx: StepContext) -> np.ndarray:
        out = np.empty(len(cands.v))
        kernel("scoring.heading_term")(cands.as_records(), float(ctx.goal[0]), float(ctx.goal[1]), out)
        return out


@register("evaluator", "safety")
class Safety(Evaluator):
    summary = "gap to obstacles (endpoint/guarded: at the rollout end; trajectory: minimum), saturated at d_sat"
    kernel_term = "safety"

    def raw(self, cands: Candidates, ctx: StepContext) -> np.ndarray:
        out = np.empty(len(cands.v))
        kernel("scoring.safety_term")(cands.as_records(), _SAFETY_FORMS.index(ctx.safety_form), float(ctx.d_sat), out)
        return out


@register("evaluator", "progress")
class Progress(Evaluator):
    summary = "how much closer to the local goal the rollout ends (offset by v_max * predict_time, so >= 0)"
    kernel_term = "progress"


@register("evaluator", "velocity")
class Velocity(Evaluator):
    summary = "the candidate's linear speed"
    kernel_term = "velocity"

    def raw(self, cands: Candidates, ctx: StepContext) -> np.ndarray:
        out = np.empty(len(cands.v))
        kernel("scoring.velocity_term")(cands.as_records(), out)
        return out
