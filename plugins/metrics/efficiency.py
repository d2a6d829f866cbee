"""Efficiency against the reference path (the run's first optimised global path, ``global_length``):
path efficiency, SPL, the time-normalised score, stalled time, distance to the Target at the end.
Formulas: ``eadfa_cli.metrics.efficiency``."""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, model_validator

from eadfa_cli.metrics import efficiency as ef
from eadfa_cli.plugin_api import Metric, MetricInfo, RunData, param
from eadfa_cli.registry import register

from .references import BARN, OURS, SPL


class EfficiencyParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    reference_speed: float | None = param(None, "speed of the optimal time: T_opt = reference length / it "
                                                "(None: the robot's v_max)", "m/s", from_run="v_max", gt=0)
    clip_low: float = param(2.0, "times at or below clip_low x T_opt score 1/clip_low", "", gt=0)
    clip_high: float = param(8.0, "times at or above clip_high x T_opt score 1/clip_high", "", gt=0)
    stall_speed: float | None = param(None, "a step slower than this is stalled (None: sim.moving_threshold)",
                                      "m/s", from_run="moving_threshold", ge=0)

    @model_validator(mode="after")
    def _bounds(self):
        if self.clip_low > self.clip_high:
            raise ValueError(f"clip_low {self.clip_low} exceeds clip_high {self.clip_high}")
        return self


@register("metric", "efficiency")
class Efficiency(Metric):
    summary = "path efficiency, SPL, time-normalised score, stalled time, distance to the Target at the end"
    Params = EfficiencyParams
    requires = ("dt", "x", "y", "v", "final_pose", "reference_length", "target", "outcome")
    outputs = (
        MetricInfo("path_efficiency", "", "reference length / driven length (reached runs; None otherwise)", SPL),
        MetricInfo("spl", "", "success x reference length / max(driven length, reference length)", SPL),
        MetricInfo("optimal_time", "s", "T_opt = reference length / reference_speed", BARN),
        MetricInfo("time_score", "", "success x T_opt / clip(travel time, clip_low x T_opt, clip_high x T_opt)",
                   BARN),
        MetricInfo("stalled_time", "s", "time of the steps with |v| below stall_speed", OURS),
        MetricInfo("distance_to_goal", "m", "distance from the final position to the Target", SPL),
    )

    def compute(self, run: RunData) -> dict[str, float | int | None]:
        p = self.params
        ref, length = run.reference_length, run.length
        t_opt = ref / p.reference_speed
        end = run.positions[-1]
        return {"path_efficiency": ef.path_efficiency(run.reached, ref, length),
                "spl": ef.spl(run.reached, ref, length),
                "optimal_time": t_opt,
                "time_score": ef.time_score(run.reached, run.travel_time, t_opt, p.clip_low, p.clip_high),
                "stalled_time": ef.stalled_time(run.v, run.dt, p.stall_speed),
                "distance_to_goal": math.hypot(end[0] - run.target[0], end[1] - run.target[1])}
