"""The robot's footprint (SPEC §1, §2): a disc of ``robot.radius``, or the polygon
``robot.footprint`` in the robot frame (x forward, y left, metres: Nav2's convention).

One model serves every consumer:
- A* plans in configuration space: cells closer than the **inscribed** radius to an obstacle are
  lethal (``global_planner.py``).
- The rollouts check a **cover of circles** that contains the footprint (exact for a disc,
  conservative for a polygon: ``circle_cover``); their gaps are the circles' gaps.
- The simulator measures gaps and contacts between the **true** footprint and the true map and
  moving squares (``kernels/world.py footprint_gaps``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Footprint:
    vertices: np.ndarray  # (n, 2) polygon in the robot frame, m; (0, 2) for a disc
    inscribed: float  # m, radius of the largest disc about the origin inside the footprint
    circumscribed: float  # m, radius of the smallest disc about the origin holding it
    circles: np.ndarray  # (k, 3): x, y, r in the robot frame; their union holds the footprint

    @property
    def is_disc(self) -> bool:
        return len(self.vertices) == 0

    def describe(self) -> str:
        if self.is_disc:
            return f"disc r {self.inscribed:g} m"
        return (f"polygon of {len(self.vertices)} vertices, inscribed r {self.inscribed:.3f} m, "
                f"circumscribed r {self.circumscribed:.3f} m, {len(self.circles)} cover circles")

    def as_dict(self) -> dict:
        return {"kind": "disc" if self.is_disc else "polygon", "vertices": self.vertices.tolist(),
                "inscribed_radius": self.inscribed, "circumscribed_radius": self.circumscribed,
                "cover_circles": self.circles.tolist()}


def _segments_cross(a, b, c, d) -> bool:
    """Do segments a-b and c-d share a point (touching counts)?"""
    def orient(p, q, r):
        v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
        return 0 if abs(v) < 1e-12 else (1 if v > 0 else -1)

    def on(p, q, r):  # r on segment p-q, given collinear
        return min(p[0], q[0]) - 1e-12 <= r[0] <= max(p[0], q[0]) + 1e-12 and \
            min(p[1], q[1]) - 1e-12 <= r[1] <= max(p[1], q[1]) + 1e-12

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 != o2 and o3 != o4:
        return True
    return (o1 == 0 and on(a, b, c)) or (o2 == 0 and on(a, b, d)) or (o3 == 0 and on(c, d, a)) or \
        (o4 == 0 and on(c, d, b))


def polygon_problem(points) -> str | None:
    """Why ``points`` is not a usable footprint (None when it is): at least 3 finite vertices, a
    simple polygon (no two edges cross or touch but neighbours at their shared vertex), a
    non-zero area, and the robot's origin strictly inside."""
    pts = [tuple(map(float, p)) for p in points]
    n = len(pts)
    if n < 3:
        return f"needs at least 3 vertices, got {n}"
    if not all(math.isfinite(c) for p in pts for c in p):
        return "vertices must be finite numbers"
    if len(set(pts)) != n:
        return "repeats a vertex"
    edges = [(pts[i], pts[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue  # neighbours share a vertex
            if _segments_cross(*edges[i], *edges[j]):
                return f"is not a simple polygon: edge {i + 1} crosses edge {j + 1}"
    area = 0.5 * sum(a[0] * b[1] - b[0] * a[1] for a, b in edges)
    if abs(area) < 1e-9:
        return "has zero area"
    if not _inside(pts, 0.0, 0.0) or _edge_distance(pts, 0.0, 0.0) < 1e-9:
        return "must contain the robot's origin (0, 0) strictly inside"
    return None


def _inside(pts, x, y) -> bool:
    """Even-odd rule."""
    inside = False
    n = len(pts)
    for i in range(n):
        (x0, y0), (x1, y1) = pts[i], pts[(i + 1) % n]
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def _edge_distance(pts, x, y) -> float:
    """Distance from (x, y) to the polygon's boundary."""
    best = math.inf
    n = len(pts)
    for i in range(n):
        (ax, ay), (bx, by) = pts[i], pts[(i + 1) % n]
        dx, dy = bx - ax, by - ay
        t = max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)))
        best = min(best, math.hypot(x - ax - t * dx, y - ay - t * dy))
    return best


def circle_cover(vertices: np.ndarray, count: int = 0) -> np.ndarray:
    """``count`` circles (0: chosen here, at most 4) whose union holds the polygon.

    The polygon's bounding box is cut into equal slabs across its longer side; each circle sits at
    a slab's centre with the radius that reaches the slab's far corners, so it holds the slab and
    the polygon's part in it. More circles hug the sides closer (the sides matter in gaps) but
    reach further past the ends; the automatic count is the smallest whose circles stand out past
    the sides by at most 20 % of the half width."""
    x0, y0 = vertices.min(axis=0)
    x1, y1 = vertices.max(axis=0)
    along_x = (x1 - x0) >= (y1 - y0)
    long_side, short_side = (x1 - x0, y1 - y0) if along_x else (y1 - y0, x1 - x0)

    def radius(k):
        return math.hypot(long_side / (2 * k), short_side / 2)

    if count <= 0:
        count = next((k for k in range(1, 5) if radius(k) - short_side / 2 <= 0.2 * short_side / 2), 4)
    r = radius(count)
    out = np.empty((count, 3))
    for i in range(count):
        u = (i + 0.5) / count
        if along_x:
            out[i] = (x0 + u * (x1 - x0), 0.5 * (y0 + y1), r)
        else:
            out[i] = (0.5 * (x0 + x1), y0 + u * (y1 - y0), r)
    return out


def footprint_of(robot) -> Footprint:
    """The ``Footprint`` of a ``RobotConfig`` (validated there)."""
    if not robot.footprint:
        r = float(robot.radius)
        return Footprint(np.zeros((0, 2)), r, r, np.array([[0.0, 0.0, r]]))
    pts = np.array(robot.footprint, dtype=np.float64)
    inscribed = _edge_distance([tuple(p) for p in pts], 0.0, 0.0)
    circumscribed = float(np.hypot(pts[:, 0], pts[:, 1]).max())
    return Footprint(pts, inscribed, circumscribed, circle_cover(pts, robot.cover_circles))
