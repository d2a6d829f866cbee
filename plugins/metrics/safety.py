"""Safety: clearance to static and to moving obstacles, the minimum time-to-collision with a
moving square (constant-velocity extrapolation of both), near misses and time in danger.
Formulas: ``eadfa_cli.metrics.safety``."""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict

from eadfa_cli.metrics import safety as sf
from eadfa_cli.plugin_api import Metric, MetricInfo, RunData, param
from eadfa_cli.registry import register

from .references import BENCH_MR, CROWDNAV, HAYWARD


class SafetyParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    d_safe: float | None = param(None, "a gap to a moving obstacle below this is danger "
                                       "(None: robot.safety_distance)", "m", from_run="d_safe", gt=0)
    ttc_horizon: float = param(10.0, "time-to-collision is capped here: never on a collision course "
                                     "within it (or no moving obstacle) reports it", "s", gt=0)


def _stats(gaps: np.ndarray) -> tuple[float | None, float | None]:
    g = gaps[np.isfinite(gaps)]
    return (float(g.mean()), float(g.min())) if len(g) else (None, None)


@register("metric", "safety")
class Safety(Metric):
    summary = "clearance (static, moving), minimum time-to-collision, near misses, time in danger"
    Params = SafetyParams
    requires = ("dt", "x", "y", "theta", "v", "gap_static", "gap_dynamic", "obstacles", "obstacle_sizes",
                "radius")
    outputs = (
        MetricInfo("clearance_static_mean", "m", "mean gap to the static map after each step (capped at 1 m)",
                   BENCH_MR),
        MetricInfo("clearance_static_min", "m", "smallest gap to the static map after any step", BENCH_MR),
        MetricInfo("clearance_dynamic_mean", "m", "mean gap to the nearest moving obstacle after each step",
                   CROWDNAV),
        MetricInfo("clearance_dynamic_min", "m", "smallest gap to a moving obstacle after any step", CROWDNAV),
        MetricInfo("ttc_min", "s", "smallest time-to-collision with a moving obstacle, both at constant "
                                   "velocity, capped at ttc_horizon", HAYWARD),
        MetricInfo("near_misses", "count", "stretches with the moving-obstacle gap below d_safe and no "
                                           "contact", CROWDNAV),
        MetricInfo("time_in_danger", "s", "time with the moving-obstacle gap below d_safe", CROWDNAV),
    )

    def compute(self, run: RunData) -> dict[str, float | int | None]:
        p = self.params
        out: dict[str, float | int | None] = {}
        out["clearance_static_mean"], out["clearance_static_min"] = _stats(run.gap_static)
        out["clearance_dynamic_mean"], out["clearance_dynamic_min"] = _stats(run.gap_dynamic)
        out["ttc_min"] = min(float(ttc_per_step(run, p.ttc_horizon).min(initial=np.inf)), p.ttc_horizon) \
            if run.n else None
        near, steps = sf.danger(run.gap_dynamic, p.d_safe)
        out["near_misses"], out["time_in_danger"] = near, steps * run.dt
        return out


def ttc_per_step(run: RunData, horizon: float = np.inf) -> np.ndarray:
    """(n, K) time-to-collision of the robot with each moving square or disc from each step's start:
    the robot's pose and command, the square's centre and its velocity over the step (inf
    beyond ``horizon``)."""
    n, k = run.n, run.obstacles.shape[1]
    if k == 0:
        return np.full((n, 0), np.inf)
    robot_vel = np.column_stack([run.v * np.cos(run.theta), run.v * np.sin(run.theta)])
    rel_pos = np.column_stack([run.x, run.y])[:, None, :] - run.obstacles[:-1]
    rel_vel = robot_vel[:, None, :] - run.obstacle_velocities
    half = np.broadcast_to(0.5 * run.obstacle_sizes, (n, k))
    discs = run.obstacle_discs if run.obstacle_discs is not None and len(run.obstacle_discs) == k else np.zeros(k, bool)
    return sf.time_to_collision(rel_pos.reshape(-1, 2), rel_vel.reshape(-1, 2), half.reshape(-1),
                                run.radius, horizon, np.broadcast_to(discs, (n, k)).reshape(-1)).reshape(n, k)
