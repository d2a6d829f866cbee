"""The built-in predictors. ``local_planner.dynamic_obstacles`` names one of the first three when
``local_planner.predictor`` is unset: ignore = ``none``, current = ``current``, predictive =
``constant-velocity`` (its ``present`` from ``local_planner.predictive_footprints``). ``truth``
is for experiments only: it reads the simulation's own motion of the squares."""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict

from eadfa_cli.plugin_api import Predictor, param
from eadfa_cli.registry import register


@register("predictor", "none")
class Blind(Predictor):
    summary = "the moving squares are not seen at all (the static map only)"
    mode = 0


@register("predictor", "current")
class Current(Predictor):
    summary = "every square stays where it stands now for the whole rollout (the paper's method)"
    mode = 1


class VelocityParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    present: bool = param(True, "a square also blocks where it stands now (it may stop or turn round)")


@register("predictor", "constant-velocity")
class ConstantVelocity(Predictor):
    summary = "every square moves on at its present velocity: centre + velocity * t"
    mode = 2
    Params = VelocityParams

    @property
    def present(self) -> bool:
        return bool(self.params.present)


class GrowingParams(VelocityParams):
    grow: float = param(0.05, "how fast each square's half side grows with the rollout time (calibrated: 'predictors-calibration')", "m/s", ge=0, le=10)


@register("predictor", "constant-velocity-growing")
class ConstantVelocityGrowing(ConstantVelocity):
    summary = "constant velocity, each square's half side grown by grow * t: the farther ahead, the less sure"
    Params = GrowingParams

    def states(self, dyn: np.ndarray) -> np.ndarray:
        out = dyn.copy()
        out["grow"] = self.params.grow
        return out


@register("predictor", "truth")
class Truth(ConstantVelocity):
    summary = ("each square where it will really be at each pose (the simulation's own motion, perturbations "
               "included): perfect knowledge, an upper bound for experiments, not a predictor a robot can have")
    mode = 3

    def __init__(self, params=None):
        super().__init__(params)
        self._obstacles = None
        self._t = 0.0

    def begin(self, obstacles) -> None:
        self._obstacles = obstacles

    def observe(self, t: float, dyn: np.ndarray) -> None:
        self._t = float(t)

    def centres(self, dyn: np.ndarray, times: np.ndarray) -> np.ndarray:
        if self._obstacles is None or len(self._obstacles) != len(dyn):
            from eadfa_cli.errors import PluginError

            raise PluginError("predictor 'truth' needs the run's obstacles: it works inside a simulation "
                              "(eadfa simulate, sweep, render --step), not on squares alone")
        track = self._obstacles.track(self._t + np.asarray(times, dtype=np.float64))  # (len(times), K, 2)
        return np.ascontiguousarray(track.transpose(1, 0, 2))
