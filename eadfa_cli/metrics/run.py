"""Run metrics (SPEC §7), computed once from a run's record after the loop, never inside it;
then every metric plugin's values (``catalogue.compute_metrics``) on the same record."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .data import MetricInfo, RunData
from .smoothness import turning

#: How a run can end. ``collision``: only with ``sim.stop_on_collision``; ``wall_time``: only with
#: ``sim.wall_time_limit``.
OUTCOMES = ("reached", "deadlock", "no_progress", "timeout", "collision", "wall_time")


@dataclass(frozen=True)
class Contacts:
    """Contact events of a run. A dynamic one is also tagged by whether the robot was moving
    (v >= the moving threshold) or standing when it began: scripted squares ignore the robot."""

    static: int = 0
    dynamic: int = 0
    dynamic_moving: int = 0
    dynamic_standing: int = 0

    def as_dict(self) -> dict[str, int]:
        return {"static": self.static, "dynamic": self.dynamic, "dynamic_moving": self.dynamic_moving,
                "dynamic_standing": self.dynamic_standing}


@dataclass(frozen=True)
class RunMetrics:
    outcome: str
    reached: bool
    length: float  # m, the executed path
    travel_time: float  # s, steps * dt
    avg_speed: float  # m/s, length / travel time
    collisions: Contacts  # contact events
    min_gap: float | None  # m, over the run (None: no step)
    heading_change_deg: float  # total |change of heading|
    steps: int
    replans: int
    compute_s: float  # wall time of the whole run, planning included
    step_ms: float  # mean wall time of a control step
    global_length: float  # m, the optimised global path
    global_points: int  # its transition points
    final_pose: tuple[float, float, float]
    #: the metric plugins' values by name (smoothness, efficiency, safety, and any installed)
    values: dict[str, float | int | None] = field(default_factory=dict)
    #: the parameters each metric plugin ran with, the run's own values filled in
    metric_params: dict[str, dict[str, Any]] = field(default_factory=dict)

    def as_dict(self) -> dict:
        """The metrics as plain JSON values (``collisions`` a dict, ``final_pose`` a list), the
        plugins' values as keys of their own, then ``metric_params``."""
        d = asdict(self)
        values, params = d.pop("values"), d.pop("metric_params")
        d["final_pose"] = list(self.final_pose)
        return {**d, **values, "metric_params": params}


def _core(name: str, unit: str, definition: str) -> MetricInfo:
    return MetricInfo(name, unit, definition, "eadfa (docs/metrics.md)")


#: The run's own numeric metrics (``RunMetrics`` fields) as the catalogue lists them.
CORE_METRICS = (
    _core("length", "m", "length of the driven path"),
    _core("travel_time", "s", "simulated time of the run, steps x dt"),
    _core("avg_speed", "m/s", "length / travel time"),
    _core("min_gap", "m", "smallest gap to any obstacle after any step (None: no step)"),
    _core("heading_change_deg", "deg", "total |change of heading|, turns in place included"),
    _core("steps", "count", "control steps"),
    _core("replans", "count", "global replans"),
    _core("compute_s", "s", "wall time of the whole run, planning included"),
    _core("step_ms", "ms", "mean wall time of a control step"),
    _core("global_length", "m", "length of the optimised global path (the reference path)"),
    _core("global_points", "count", "transition points of the optimised global path"),
    _core("collisions.static", "count", "contact events with static obstacles"),
    _core("collisions.dynamic", "count", "contact events with moving obstacles"),
    _core("collisions.dynamic_moving", "count", "moving-obstacle contacts begun with the robot moving"),
    _core("collisions.dynamic_standing", "count", "moving-obstacle contacts begun with the robot standing"),
)

#: Keys of every run summary, record and sweep record that a metric may not take as its name.
RESERVED = frozenset({
    "outcome", "reached", "collisions", "final_pose", "metric_params", "values", "version", "config_hash",
    "scenario", "planner", "safety_form", "seed", "events", "format", "map_file", "steps", "obstacles",
    "obstacle_sizes", "global_paths", "config", "run_id", "cell_id", "error", "n", "success_rate",
    "clean_success_rate", "errors", "outcomes", *(m.name for m in CORE_METRICS),
})


def run_metrics(steps: np.ndarray, final_pose: tuple[float, float, float], dt: float, outcome: str,
                contacts: Contacts, replans: int, compute_s: float, busy_s: float, global_length: float,
                global_points: int, *, obstacles: np.ndarray, obstacle_sizes, config: dict[str, Any]) -> RunMetrics:
    """The metrics of a run from its record (``kernels.layouts.STEP`` rows), the pose after
    the last step, the moving obstacles' track ((steps + 1, K, 2) centres) and sizes, and the
    resolved scenario as JSON (its ``metrics`` table parametrises the metric plugins)."""
    from .catalogue import compute_metrics

    n = len(steps)
    x = np.append(steps["x"], final_pose[0])
    y = np.append(steps["y"], final_pose[1])
    length = float(np.hypot(np.diff(x), np.diff(y)).sum())
    theta = np.append(steps["theta"], final_pose[2])
    turns = turning(theta)
    gaps = np.concatenate([steps["gap_static"], steps["gap_dynamic"]])
    gaps = gaps[~np.isnan(gaps)]
    min_gap = float(gaps.min()) if len(gaps) else None
    travel = n * dt
    data = RunData.from_steps(steps, final_pose, dt, outcome, obstacles, obstacle_sizes, config, global_length)
    values, params = compute_metrics(data, config.get("metrics"))
    return RunMetrics(outcome=outcome, reached=outcome == "reached", length=length, travel_time=travel,
                      avg_speed=length / travel if travel > 0 else 0.0, collisions=contacts,
                      min_gap=min_gap if min_gap is None or math.isfinite(min_gap) else None,
                      heading_change_deg=float(np.degrees(np.abs(turns).sum())), steps=n, replans=replans,
                      compute_s=compute_s, step_ms=1000.0 * busy_s / n if n else 0.0,
                      global_length=global_length, global_points=global_points,
                      final_pose=tuple(float(v) for v in final_pose), values=values, metric_params=params)
