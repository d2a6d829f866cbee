"""The local goal along the global path (SPEC §5.3) and the global replans of ea-dfa+."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..errors import EadfaError
from ..types import Grid


def advance_goal(path: np.ndarray, k: int, x: float, y: float, switch: float,
                 visible: Callable[[np.ndarray], bool] | None = None, near_needs_sight: bool = False) -> int:
    """SPEC §5.3: advance k while the robot is within ``switch`` of P_k or past it along
    P_{k-1} -> P_k.

    With ``visible`` (ea-dfa+'s goal visibility), "past it" advances only when the next point can
    be seen from the robot: after a detour the robot can be past a corridor mouth along the
    incoming segment while the next point lies behind the corridor wall. ``near_needs_sight``
    (``goal_visibility_near``): "within ``switch``" too, so a robot pressed into a corner beside
    P_k is not sent at a P_{k+1} behind the corner's block.
    """
    last = len(path) - 1
    while k < last:
        pk, prev = path[k], path[k - 1]
        near = math.hypot(x - pk[0], y - pk[1]) < switch
        passed = (x - pk[0]) * (pk[0] - prev[0]) + (y - pk[1]) * (pk[1] - prev[1]) > 0
        if ((passed and not near) or (near and near_needs_sight)) and visible is not None and not visible(path[k + 1]):
            break
        if not (near or passed):
            break
        k += 1
    return k


def grid_with_obstacles(grid: Grid, dyn: np.ndarray, x: float, y: float, radius: float) -> Grid:
    """A copy of ``grid`` with the cells under the moving squares ``dyn`` blocked (ea-dfa+'s
    replan round them). The cells the robot's disc (``radius``) touches stay as they were, so
    the replan can start, except those a square covers: a robot pressed against a parked square
    would otherwise unblock the square's own cells and replan straight through it. The cell
    holding the robot's centre always stays as it was."""
    occ = grid.occ.copy()
    res, (ox, oy) = grid.res, grid.origin
    rows, cols = occ.shape

    def span(lo, hi, origin, n):
        return max(0, int(math.floor((lo - origin) / res))), min(n, int(math.floor((hi - origin) / res)) + 1)

    under = np.zeros_like(occ, dtype=bool)
    for o in dyn:
        c0, c1 = span(o["x"] - o["half"], o["x"] + o["half"], ox, cols)
        r0, r1 = span(o["y"] - o["half"], o["y"] + o["half"], oy, rows)
        under[r0:r1, c0:c1] = True
    occ[under] = 1
    c0, c1 = span(x - radius, x + radius, ox, cols)
    r0, r1 = span(y - radius, y + radius, oy, rows)
    keep = ~under[r0:r1, c0:c1]
    occ[r0:r1, c0:c1][keep] = grid.occ[r0:r1, c0:c1][keep]
    c, r = grid.world_to_cell(x, y)
    if grid.inside(c, r):
        occ[r, c] = grid.occ[r, c]
    return Grid(occ=occ, res=res, origin=grid.origin, source=grid.source, meta=grid.meta)


class LocalGoalTracker:
    """The local goal P_k on the current global path, the replans, and every path planned.

    ``replanner(x, y, dyn) -> points`` plans anew from (x, y) (raises ``EadfaError`` when it
    cannot). Replans after a deadlock or no progress and ea-dfa+'s goal-visibility replans (the
    local goal out of sight for ``visibility_replan_after`` s) share one cap, ``max_replans``.
    """

    def __init__(self, path: np.ndarray, grid: Grid, lp_cfg, replanner):
        self.cfg, self.replanner = lp_cfg, replanner
        self.path = path.copy()
        self.paths = [self.path.copy()]
        self.k = 1
        self.switch = lp_cfg.switch_radius * grid.res
        self.stuck_replans = 0
        self.sight_replans = 0
        self.hidden_since: float | None = None  # simulated time from which the goal has been out of sight
        self.visible = None
        if lp_cfg.goal_visibility and lp_cfg.guidance == "path":
            from ..kernels.geometry import segment_clearance

            # the sight line may graze but not cross a blocked cell: with a margin a robot beside
            # a wall end lost a goal it could see and replanned round the far side of the block
            sight = 1e-6
            occ, res, (ox, oy) = grid.occ, grid.res, grid.origin

            def visible_from(x, y):
                return lambda p: segment_clearance(occ, res, ox, oy, x, y, float(p[0]), float(p[1]),
                                                   sight, sight) >= sight

            self.visible = visible_from

    @property
    def replans(self) -> int:
        return self.stuck_replans + self.sight_replans

    def _new_path(self, points: np.ndarray) -> None:
        self.path = points.copy()
        self.paths.append(self.path.copy())

    def goal(self, x: float, y: float, t: float, dyn: np.ndarray, events: list) -> tuple[float, float]:
        """The local goal for the robot at (x, y) at time t (advancing k; and with goal
        visibility, replanning once the goal has been hidden long enough)."""
        visible = self.visible(x, y) if self.visible is not None else None
        self.k = advance_goal(self.path, self.k, x, y, self.switch, visible, self.cfg.goal_visibility_near)
        goal = (float(self.path[self.k, 0]), float(self.path[self.k, 1]))
        if visible is None or not self.cfg.replan:
            return goal
        if visible(goal):
            self.hidden_since = None
        elif self.hidden_since is None:
            self.hidden_since = t
        elif t - self.hidden_since >= self.cfg.visibility_replan_after and self.replans < self.cfg.max_replans:
            self.hidden_since = None
            try:
                points = self.replanner(x, y, dyn)
            except EadfaError:
                return goal
            self.sight_replans += 1
            self._new_path(points)
            self.k = advance_goal(self.path, 1, x, y, self.switch, visible, self.cfg.goal_visibility_near)
            goal = (float(self.path[self.k, 0]), float(self.path[self.k, 1]))
            events.append({"t": t, "kind": "replan", "reason": "goal_hidden", "x": x, "y": y})
        return goal

    def can_replan(self) -> bool:
        """Replans of both kinds share one cap, ``max_replans``."""
        return self.cfg.replan and self.replans < self.cfg.max_replans

    def replan(self, x: float, y: float, t: float, dyn: np.ndarray, reason: str, events: list) -> bool:
        """A replan after ``reason`` (deadlock, no_progress); False when no path was found."""
        self.stuck_replans += 1
        try:
            points = self.replanner(x, y, dyn)
        except EadfaError:
            return False
        self._new_path(points)
        self.k = 1
        events.append({"t": t, "kind": "replan", "reason": reason, "x": x, "y": y})
        return True
