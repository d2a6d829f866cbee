"""Run metrics (SPEC §7), computed once from a run's record after the loop, never inside it."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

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

    def as_dict(self) -> dict:
        """The metrics as plain JSON values (``collisions`` a dict, ``final_pose`` a list)."""
        d = asdict(self)
        d["final_pose"] = list(self.final_pose)
        return d


def run_metrics(steps: np.ndarray, final_pose: tuple[float, float, float], dt: float, outcome: str,
                contacts: Contacts, replans: int, compute_s: float, busy_s: float, global_length: float,
                global_points: int) -> RunMetrics:
    """The metrics of a run from its record (``kernels.layouts.STEP`` rows) and the pose after
    the last step."""
    n = len(steps)
    x = np.append(steps["x"], final_pose[0])
    y = np.append(steps["y"], final_pose[1])
    length = float(np.hypot(np.diff(x), np.diff(y)).sum())
    theta = np.append(steps["theta"], final_pose[2])
    turns = np.mod(np.diff(theta) + np.pi, 2 * np.pi) - np.pi
    gaps = np.concatenate([steps["gap_static"], steps["gap_dynamic"]])
    gaps = gaps[~np.isnan(gaps)]
    min_gap = float(gaps.min()) if len(gaps) else None
    travel = n * dt
    return RunMetrics(outcome=outcome, reached=outcome == "reached", length=length, travel_time=travel,
                      avg_speed=length / travel if travel > 0 else 0.0, collisions=contacts,
                      min_gap=min_gap if min_gap is None or math.isfinite(min_gap) else None,
                      heading_change_deg=float(np.degrees(np.abs(turns).sum())), steps=n, replans=replans,
                      compute_s=compute_s, step_ms=1000.0 * busy_s / n if n else 0.0,
                      global_length=global_length, global_points=global_points,
                      final_pose=tuple(float(v) for v in final_pose))
