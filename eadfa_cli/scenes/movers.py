"""The moving squares of a ``blocks`` scene, one builder per kind, each placed against the robot's
global path (``lanes.Route``) and timed from it.

- ``crosser``: shuttles across the path (along the axis nearer its normal) and passes the
  meeting point within ``meet_window`` s of the robot's expected arrival there.
- ``oncoming``: shuttles along one straight segment of the path, starting ahead of the robot and
  coming toward it so that the two meet on the segment.
- ``stopper``: drives along an axis onto the path and stops there, ``stop_lead_min`` to
  ``stop_lead_max`` s before the robot is expected there.
- ``walker``: a seeded random walk of axis-aligned legs near the path, out and back, looping.

Every builder returns a ``Mover`` (the ``ObstacleConfig`` table, the polyline its centre travels,
where it stands still, and where the robot must be able to pass it) or ``None`` when the draw
does not fit (the caller draws again). Every leg is checked with ``lanes.swept_clear``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..types import Grid
from .lanes import Route, keeps_off, polyline_clear, reach, swept_clear

AXES = (np.array([1.0, 0.0]), np.array([-1.0, 0.0]), np.array([0.0, 1.0]), np.array([0.0, -1.0]))
#: the shortest run (m) a crosser or stopper makes toward the path, and a shuttle's shortest lane
MIN_RUN = 1.5


@dataclass
class Mover:
    table: dict[str, Any]  # an ObstacleConfig table
    travel: list[tuple[float, float]]  # the polyline its centre covers
    rests: list[tuple[float, float]] = field(default_factory=list)  # where it stands still for a while
    passes: list[tuple[float, float]] = field(default_factory=list)  # where the robot must be able to pass it


@dataclass(frozen=True)
class Placement:
    """What every builder needs: the map, the robot's route, the parameters and the spots to keep
    clear (start, goal)."""

    grid: Grid
    route: Route
    p: Any  # blocks.Params
    spots: tuple[tuple[float, float], ...]

    @property
    def half(self) -> float:
        return 0.5 * self.p.obstacle_size

    def meeting_arc(self, rng) -> float:
        """An arc length along the path away from both ends."""
        lo = self.p.clear_radius + MIN_RUN
        hi = self.route.length - self.p.clear_radius - MIN_RUN
        return float(rng.uniform(lo, hi)) if hi > lo else -1.0

    def speed(self, rng) -> float:
        return float(rng.uniform(self.p.speed_min, self.p.speed_max))

    def fine(self, travel) -> bool:
        return polyline_clear(self.grid, travel, self.half) and keeps_off(travel, self.spots, self.p.clear_radius)


def _pt(a) -> tuple[float, float]:
    return (float(a[0]), float(a[1]))


def crosser(pl: Placement, rng, name: str) -> Mover | None:
    s = pl.meeting_arc(rng)
    if s < 0:
        return None
    meet, tangent = pl.route.at(s)
    axis = AXES[2] if abs(tangent[0]) >= abs(tangent[1]) else AXES[0]
    side = axis if rng.random() < 0.5 else -axis  # it comes from -side and leaves toward +side
    d_from = reach(pl.grid, meet, -side, pl.half, pl.p.lane_max)
    d_to = reach(pl.grid, meet, side, pl.half, pl.p.lane_max)
    v = pl.speed(rng)
    t_meet = pl.route.eta(s) + float(rng.uniform(-pl.p.meet_window, pl.p.meet_window))
    approach = min(d_from, v * t_meet)  # it starts where it reaches the meeting point at t_meet
    if approach < MIN_RUN or d_to < MIN_RUN:
        return None
    a, b = meet - approach * side, meet + d_to * side
    travel = [_pt(a), _pt(b)]
    if not pl.fine(travel):
        return None
    start_time = max(0.0, t_meet - approach / v)
    table = {"name": name, "kind": "pingpong", "size": pl.p.obstacle_size, "points": travel, "speed": v,
             "start_time": start_time}
    return Mover(table, travel, rests=[travel[0]] if start_time > 0 else [])


def oncoming(pl: Placement, rng, name: str) -> Mover | None:
    s = pl.meeting_arc(rng)
    if s < 0:
        return None
    i = pl.route.segment(s)
    meet, tangent = pl.route.at(s)
    ahead, behind = pl.route.cum[i + 1] - s, s - pl.route.cum[i]
    v = pl.speed(rng)
    t_meet = pl.route.eta(s)
    far = min(ahead, float(rng.uniform(MIN_RUN, pl.p.lane_max)), v * t_meet)
    near = min(behind, float(rng.uniform(0.5, MIN_RUN)))
    if far + near < 2 * MIN_RUN:
        return None
    a, b = meet + far * tangent, meet - near * tangent  # it starts ahead and comes toward the robot
    travel = [_pt(a), _pt(b)]
    if not pl.fine(travel):
        return None
    start_time = max(0.0, t_meet - far / v)
    n = max(2, int(np.ceil((far + near) / (0.5 * pl.grid.res))) + 1)
    passes = [_pt(a + f * (b - a)) for f in np.linspace(0.0, 1.0, n)]
    table = {"name": name, "kind": "pingpong", "size": pl.p.obstacle_size, "points": travel, "speed": v,
             "start_time": start_time}
    return Mover(table, travel, rests=[travel[0]] if start_time > 0 else [], passes=passes)


def stopper(pl: Placement, rng, name: str) -> Mover | None:
    s = pl.meeting_arc(rng)
    if s < 0:
        return None
    stop, _ = pl.route.at(s)
    direction = AXES[int(rng.integers(4))]  # it comes from this side
    room = reach(pl.grid, stop, direction, pl.half, pl.p.lane_max)
    v = pl.speed(rng)
    t_stop = pl.route.eta(s) - float(rng.uniform(pl.p.stop_lead_min, pl.p.stop_lead_max))
    run = min(room, float(rng.uniform(MIN_RUN, pl.p.lane_max)), v * max(t_stop, 0.0))
    if run < MIN_RUN:
        return None
    a = stop + run * direction
    travel = [_pt(a), _pt(stop)]
    if not pl.fine(travel):
        return None
    start_time = max(0.0, t_stop - run / v)
    table = {"name": name, "kind": "linear", "size": pl.p.obstacle_size, "start": travel[0],
             "velocity": _pt(-v * direction), "stop_at": travel[1], "start_time": start_time}
    rests = [travel[1]] + ([travel[0]] if start_time > 0 else [])
    return Mover(table, travel, rests=rests)


def walker(pl: Placement, rng, name: str) -> Mover | None:
    s = pl.meeting_arc(rng)
    if s < 0:
        return None
    centre, _ = pl.route.at(s)
    g = pl.grid
    r = pl.p.walk_radius * np.sqrt(rng.random())
    ang = rng.uniform(0.0, 2 * np.pi)
    c, row = g.world_to_cell(centre[0] + r * np.cos(ang), centre[1] + r * np.sin(ang))
    first = np.array(g.cell_centre(c, row))
    if not g.inside(c, row) or not swept_clear(g, first, first, pl.half):
        return None
    points = [first]
    last_dir = None
    for _ in range(int(rng.integers(3, 7))):
        for _attempt in range(8):
            k = int(rng.integers(4))
            if last_dir is not None and np.array_equal(AXES[k], -last_dir):
                continue
            d = reach(g, points[-1], AXES[k], pl.half, float(rng.uniform(1.0, pl.p.lane_max)))
            if d >= g.res:
                points.append(points[-1] + d * AXES[k])
                last_dir = AXES[k]
                break
    if len(points) < 3:
        return None
    walk = [_pt(q) for q in points]
    out_and_back = walk + walk[-2::-1]  # it retraces its walk, so the loop never leaves the legs checked
    if not keeps_off(walk, pl.spots, pl.p.clear_radius):
        return None
    table = {"name": name, "kind": "waypoints", "size": pl.p.obstacle_size, "points": out_and_back,
             "speed": pl.speed(rng), "loop": True}
    return Mover(table, walk)


BUILDERS = {"crosser": crosser, "oncoming": oncoming, "stopper": stopper, "walker": walker}
