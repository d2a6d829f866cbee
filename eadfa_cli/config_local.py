"""The local planner's config model (``[local_planner]``): the dynamic window, the DWA terms and
weights, and the fusion rules of ea-dfa and ea-dfa+."""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import Field, field_validator, model_validator

from .config_base import FAR, LONG, _Model


class LocalPlannerConfig(_Model):
    dt: float = Field(0.1, gt=0, le=1.0, description="s, control cycle (paper Table 6)")
    predict_time: float = Field(3.0, gt=0, le=30.0, description="s, rollout horizon (paper Table 6)")
    v_res: float = Field(0.01, ge=1e-4, le=100.0, description="m/s, speed sampling resolution")
    w_res_deg: float = Field(1.0, ge=1e-3, le=1000.0, description="deg/s, turn-rate sampling resolution")
    v_samples: int = Field(21, ge=2, le=1001, description="at most this many speeds per window (coarser than v_res "
                                                          "when the window is wide)")
    w_samples: int = Field(41, ge=3, le=2001, description="at most this many turn rates per window")
    max_rollout_turn_deg: float = Field(180.0, ge=0, le=3600,
                                        description="deg; a rollout stops once it has turned this much "
                                                    "(0: followed for predict_time whatever its turn)")
    weights: dict[str, float] = Field(default_factory=lambda: {"heading": 0.05, "safety": 0.1, "velocity": 0.2},
                                      description="evaluator plugin -> weight (alpha, beta0, gamma of the paper); "
                                                  "0 switches a term off")
    safety_form: Literal["endpoint", "guarded", "trajectory"] = Field(
        "guarded", description="the safety term: endpoint (paper-literal: the gap at the rollout's end, braking "
                               "checked against it) | guarded (the end gap; a rollout that touches on its way is "
                               "refused, braking is checked against its minimum gap) | trajectory (the minimum "
                               "gap along the rollout)")
    saturation: bool = Field(True, description="cap the safety term's distance: dist = min(dist, k_sat * d_safe)")
    k_sat: float = Field(2.0, gt=0, le=1000.0, description="saturation multiple of d_safe: d_sat = k_sat * d_safe (paper: 2)")
    saturation_reference: Literal["cell-centre", "gap"] = Field(
        "cell-centre", description="what k_sat * d_safe is measured to: cell-centre (the paper's distances, to "
                                   "obstacle cell centres: the gap saturates at k_sat * d_safe - radius - res/2) | "
                                   "gap (d_sat = k_sat * d_safe on the gap itself)")
    dynamic_obstacles: Literal["ignore", "current", "predictive"] = Field(
        "current", description="the moving obstacles in the safety term: ignore (the static map only) | current "
                               "(at their present positions) | predictive (moved at constant velocity to each "
                               "rollout step)")
    predictive_footprints: Literal["both", "velocity"] = Field(
        "both", description="with dynamic_obstacles = predictive: both (a square blocks at its predicted and at "
                            "its present footprint: it may stop or turn round) | velocity (the constant-velocity "
                            "prediction only)")
    predictor: str | None = Field(None, description="the predictor plugin that foresees the moving obstacles: none | "
                                                    "current | constant-velocity | constant-velocity-growing, or an "
                                                    "installed one (`eadfa plugins --kind predictor`); unset: the one "
                                                    "dynamic_obstacles names (ignore = none, current = current, "
                                                    "predictive = constant-velocity)")
    predictor_params: dict[str, Any] = Field(default_factory=dict, description="parameters of that plugin (`eadfa "
                                                                               "plugins --kind predictor`)")
    guidance: Literal["path", "target"] = Field(
        "path", description="path: local goals along the transition points of the global path | target: the "
                            "Target only")
    initial_heading: Literal["path", "fixed", "target"] = Field(
        "path", description="the start heading: path (the bearing to the first transition point) | fixed "
                            "(initial_heading_deg) | target (the bearing to the Target)")
    initial_heading_deg: float = Field(0.0, ge=-3600, le=3600, description="deg, the start heading for initial_heading = fixed")
    weighting: str = Field("adaptive-2", description="the safety-weight plugin: fixed | adaptive-1 | adaptive-2 | "
                                                     "adaptive-3, or an installed one (`eadfa plugins`)")
    weighting_params: dict[str, Any] = Field(default_factory=dict,
                                             description="parameters of that plugin (`eadfa plugins`)")
    rho_mode: Literal["trajectory-end", "per-candidate"] = Field(
        "trajectory-end", description="where the occupancy rho of the safety weight is taken: trajectory-end "
                                      "(at the end of the trajectory chosen at the previous step) | per-candidate "
                                      "(at each rollout's end)")
    replan: bool = Field(False, description="replan the global path from the current cell after a deadlock or no "
                                            "progress")
    max_replans: int = Field(3, ge=0, le=1000, description="at most this many replans per run")
    goal_visibility: bool = Field(False, description="advance past a transition point only if the next one is in "
                                                     "sight, and (with replan) replan once the local goal has been "
                                                     "out of sight for visibility_replan_after")
    replan_around_obstacles: bool = Field(False, description="replans treat the cells under the moving squares as "
                                                             "blocked")
    visibility_replan_after: float = Field(2.0, gt=0, le=LONG, description="s; with goal_visibility and replan: how long the "
                                                                  "local goal may be out of sight before a replan")
    goal_tolerance: float = Field(0.2, gt=0, le=FAR, description="m; reached when closer than this to the Target")
    switch_radius: float = Field(1.0, gt=0, le=FAR, description="cells; the local goal advances within this distance of it")
    goal_speed_cap: bool = Field(True, description="v <= sqrt(2 a_v d_goal) near the Target, and slow enough to "
                                                   "turn onto it")
    turn_in_place_deg: float | None = Field(None, gt=0, le=180,
                                            description="deg; slow to turn_speed while the local goal is this far off the "
                                                        "heading (unset: off)")
    turn_speed: float = Field(0.1, ge=0, le=100.0, description="m/s; the speed limit while turning toward the local goal "
                                                     "(turn_in_place_deg)")
    face_goal_deg: float | None = Field(None, gt=0, le=180, description="deg; within face_goal_radius of the Target, "
                                        "stop and turn in place while the local goal lies more than this off the "
                                        "heading (unset: off)")
    face_goal_radius: float = Field(1.5, gt=0, le=FAR, description="m; the distance to the Target within which "
                                    "face_goal_deg applies")
    brake_for_oncoming: bool = Field(True, description="true: the braking check (v^2 / (2 a_v) below the "
                                     "rollout's least gap) measures walls and moving obstacles alike | false "
                                     "(ea-dfa+): with a predictor that moves the obstacles (constant velocity), "
                                     "while every moving obstacle within v_max * predict_time of the robot is "
                                     "coming at it, the check measures the walls only, since stopping short of "
                                     "such an obstacle does not keep it off (no rollout may touch one as "
                                     "predicted)")
    goal_visibility_near: bool = Field(False, description="with goal_visibility: a transition point the robot is "
                                       "within switch_radius of is also passed only when the next one is in sight "
                                       "(false: within switch_radius it is passed whatever the robot sees)")
    clearance_cap: float = Field(5.0, gt=0, le=1000.0, description="m; obstacles farther than this do not change the safety "
                                                        "term")

    @field_validator("weights")
    @classmethod
    def _weights(cls, v):
        for k, w in v.items():
            if not math.isfinite(w) or w < 0:
                raise ValueError(f"weight {k!r} must be a finite number >= 0, got {w}")
        return v

    @model_validator(mode="after")
    def _horizon(self):
        if self.dt >= self.predict_time:
            raise ValueError(f"dt {self.dt} s must be smaller than predict_time {self.predict_time} s")
        return self
