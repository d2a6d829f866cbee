"""One control cycle of the fusion loop (SPEC §5.4-9): the local planner's decision, the step's
record row, and the world one cycle on (robot, moving obstacles, the robot's gaps)."""

from __future__ import annotations

import math
import time

import numpy as np

from ..kernels.layouts import STEP
from ..local_planner import Decision, LocalPlanner
from ..obstacles import MovingObstacles
from ..types import Grid
from .perturb import exact


class Stepper:
    """The robot's state, the obstacles' state and the run record, advanced one step at a time.

    ``record`` rows are ``layouts.STEP``; ``steps`` rows are filled. The state the planner sees
    at a step is the pose and the command of the step before (v, w; 0 at the start).
    """

    def __init__(self, planner: LocalPlanner, grid: Grid, obstacles: MovingObstacles, x: float, y: float,
                 theta: float, capacity: int, near_radius: float):
        from ..kernels.world import advance, advance_warped

        self._advance = advance
        if obstacles.warp is not None:  # perturbed true motion: the same step under the obstacles' clocks
            warp = obstacles.warp

            def perturbed(*a):
                return advance_warped(*a[:15], warp, *a[15:])

            self._advance = perturbed
        self.planner, self.obstacles = planner, obstacles
        self.dt = planner.cfg.dt
        fp = planner.footprint
        # the true footprint for the gaps: a disc's radius, or the polygon with its radii
        self.shape_args = (fp.circumscribed, np.ascontiguousarray(fp.vertices, dtype=np.float64), fp.inscribed)
        self.poly_buf = np.empty_like(self.shape_args[1])
        self.map_args = planner.map_args
        self.x, self.y, self.theta, self.v, self.w = x, y, theta, 0.0, 0.0
        self.rho_point = (x, y)  # the end of the trajectory chosen last (the robot itself at first)
        self.dyn = obstacles.states(0.0)
        self.sense = exact  # the squares as the planner reads them: perturb.obstacle_sensor sets a noisy one
        self.record = np.zeros(max(1, capacity), STEP)
        self.steps = 0
        self.busy_s = 0.0  # wall time spent in the steps
        self.near_radius = near_radius
        self.near = False  # a moving obstacle within near_radius after the last step
        self.gaps = (np.inf, np.inf)  # the robot's gaps (static, dynamic) after the last step
        planner.begin(obstacles)  # the predictor's hook: a run starts

    @property
    def t(self) -> float:
        return self.steps * self.dt

    def sensed(self) -> np.ndarray:
        """The squares as the planner reads them at this step (draws the sensor's noise: once a step)."""
        return self.sense(self.dyn)

    def step(self, goal: tuple[float, float], k: int, target: tuple[float, float],
             command: tuple[float, float] | None = None, seen: np.ndarray | None = None) -> tuple[float, float]:
        """Decide toward ``goal`` (the k-th transition point), record, move; ``command``: a recovery
        behaviour's (v, w) instead of the DWA's (``chosen`` = ``recovery.RECOVERY_CHOICE``).
        ``seen``: the squares as sensed at this step, when already read. Returns the gaps
        (static, dynamic; m) after the move."""
        t0 = time.perf_counter()
        i = self.steps
        if i == len(self.record):
            self.record = np.concatenate([self.record, np.zeros(len(self.record), STEP)])
        x, y, th = self.x, self.y, self.theta
        seen = self.sense(self.dyn) if seen is None else seen
        self.planner.observe(i * self.dt, seen)
        if command is None:
            dec = self.planner.decide((x, y, th, self.v, self.w), goal, target, seen, self.rho_point)
        else:
            from .recovery import RECOVERY_CHOICE

            dec = Decision(command[0], command[1], RECOVERY_CHOICE, 0, 0, 0.0, 0.0, (x, y, th), {"G": 0.0})
        t_next = (i + 1) * self.dt
        nx, ny, nth, gap_static, gap_dynamic, self.near = self._advance(
            *self.map_args, *self.shape_args, x, y, th, dec.v, dec.w, self.dt, self.obstacles.motions,
            self.obstacles.legs, t_next, self.dyn, self.near_radius, self.poly_buf)
        elapsed = time.perf_counter() - t0
        self.busy_s += elapsed
        terms = dec.terms
        self.record[i] = (i * self.dt, x, y, th, dec.v, dec.w, goal[0], goal[1], k, dec.beta, dec.rho,
                          dec.n_candidates, dec.n_admissible, dec.index, gap_static,
                          gap_dynamic if math.isfinite(gap_dynamic) else np.nan, self.rho_point[0], self.rho_point[1],
                          terms.get("heading", 0.0), terms.get("safety", 0.0), terms.get("velocity", 0.0), terms["G"],
                          1000.0 * elapsed)
        self.rho_point = (dec.end[0], dec.end[1]) if dec.index >= 0 else (nx, ny)
        self.gaps = (gap_static, gap_dynamic)
        self.x, self.y, self.theta, self.v, self.w = nx, ny, nth, dec.v, dec.w
        self.steps = i + 1
        return gap_static, gap_dynamic

    def touched(self) -> str | None:
        """The moving obstacle nearest the robot's footprint now, by name (the one a dynamic contact
        is with; of two at the same gap, the first); None when there is none."""
        from ..kernels.world import footprint_gaps

        best, name = math.inf, None
        for k in range(len(self.dyn)):
            _, gap = footprint_gaps(*self.map_args, *self.shape_args, self.x, self.y, self.theta, self.dyn[k:k + 1],
                                    self.poly_buf)
            if gap < best:
                best, name = gap, self.obstacles.names[k]
        return name

    def filled(self) -> np.ndarray:
        """The record of the steps taken."""
        return self.record[:self.steps].copy()
