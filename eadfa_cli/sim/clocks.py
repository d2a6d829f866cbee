"""The progress clocks that end a run that is not getting anywhere (SPEC §5).

``deadlock``: the robot moved less than ``deadlock_dist`` over the last ``deadlock_time`` s.
``no_progress``: over the last ``no_progress_time`` s neither did its closest distance to the
Target so far improve by ``no_progress_dist``, nor (guided by a path) its closest distance to the
current local goal, nor was a new transition point reached (orbiting). The local goal counts
because a path may lead away from the Target for a long way: on a detour round a warehouse shelf
a slow robot drove 30 s along one segment, getting no closer to the Target and reaching no point.
Both run on *active* time, which stands still while a moving obstacle is within
``pause_radius``: waiting for one to pass is neither.
"""

from __future__ import annotations

import math


class ProgressClocks:
    def __init__(self, sim_cfg, dt: float, x: float, y: float, d_target: float):
        self.cfg, self.dt = sim_cfg, dt
        self.active = 0.0  # s of active time
        self.best = d_target  # closest distance to the Target so far, m
        self.restart(x, y)

    def restart(self, x: float, y: float) -> None:
        """Start both clocks afresh from here (after a replan)."""
        self.history = [(self.active, x, y)]  # (active time, x, y), times rising
        self.window_start = 0  # index into history of the deadlock window's start; only moves forward
        self.started = self.active
        self.progress_ref, self.progress_time = self.best, self.active
        self.goal_ref = math.inf  # closest distance to the current local goal since it became the goal

    def update(self, x: float, y: float, near_moving: bool, d_target: float, new_point: bool,
               d_goal: float | None = None) -> str | None:
        """After a step: the robot at (x, y), ``d_target`` from the Target and ``d_goal`` from the
        local goal (None: no path guidance), a moving obstacle within the pause radius or not, a
        new transition point reached or not. Returns ``"deadlock"``, ``"no_progress"`` or None."""
        cfg = self.cfg
        if not near_moving:
            self.active += self.dt
            self.history.append((self.active, x, y))
        self.best = min(self.best, d_target)
        if new_point:
            self.goal_ref = math.inf
        closer = False
        if d_goal is not None:
            if self.goal_ref == math.inf:  # a new local goal: its first distance is the reference
                self.goal_ref = d_goal
            elif d_goal < self.goal_ref - cfg.no_progress_dist:
                self.goal_ref, closer = d_goal, True
        if self.best < self.progress_ref - cfg.no_progress_dist or new_point or closer:
            self.progress_ref, self.progress_time = self.best, self.active
        # the deadlock window must lie wholly after the last restart, or a robot just replanned
        # would be compared with itself
        if self.active - self.started >= cfg.deadlock_time:
            bound = self.active - cfg.deadlock_time
            h = self.history
            while self.window_start + 1 < len(h) and h[self.window_start + 1][0] <= bound:
                self.window_start += 1
            _, x0, y0 = h[self.window_start]
            if math.hypot(x - x0, y - y0) < cfg.deadlock_dist:
                return "deadlock"
        if self.active - self.progress_time >= cfg.no_progress_time:
            return "no_progress"
        return None
