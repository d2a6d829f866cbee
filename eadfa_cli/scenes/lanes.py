"""Geometry for placing moving squares on a generated map: where a square may travel without
touching a wall, and whether the robot still fits past squares that stand still.

A square of half side ``h`` swept along the segment a-b covers the Minkowski sum of the segment
and the square, so it touches the closed cell box B exactly when the segment meets B grown by
``h`` on every side (``segment_hits_box``). ``swept_clear`` applies that to every blocked cell
near the segment (and keeps the square inside the map): an exact test, not a sampled one.
"""

from __future__ import annotations

import math

import numpy as np

from ..types import Grid


def _cell_span(lo: float, hi: float, origin: float, res: float, n: int) -> tuple[int, int]:
    """Indices [i0, i1) of the cells whose closed extent meets [lo, hi]."""
    return max(0, int(math.floor((lo - origin) / res))), min(n, int(math.floor((hi - origin) / res)) + 1)


def swept_clear(grid: Grid, a, b, half: float) -> bool:
    """Does a square of half side ``half`` moved from centre ``a`` to centre ``b`` keep off every
    blocked cell (closed boxes: touching counts) and inside the map?"""
    from ..kernels.geometry import segment_hits_box

    res, (ox, oy) = grid.res, grid.origin
    rows, cols = grid.occ.shape
    ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
    x0, x1, y0, y1 = min(ax, bx) - half, max(ax, bx) + half, min(ay, by) - half, max(ay, by) + half
    if x0 <= ox or y0 <= oy or x1 >= ox + cols * res or y1 >= oy + rows * res:
        return False
    c0, c1 = _cell_span(x0, x1, ox, res, cols)
    r0, r1 = _cell_span(y0, y1, oy, res, rows)
    sub = grid.occ[r0:r1, c0:c1]
    if not sub.any():
        return True
    if ax == bx or ay == by:  # an axis-aligned sweep covers exactly its bounding box
        return False
    for r, c in zip(*np.nonzero(sub)):
        cx, cy = ox + (c0 + c) * res, oy + (r0 + r) * res
        if segment_hits_box(ax, ay, bx, by, cx - half, cy - half, cx + res + half, cy + res + half):
            return False
    return True


def polyline_clear(grid: Grid, points, half: float) -> bool:
    """``swept_clear`` for every leg of a polyline."""
    return all(swept_clear(grid, points[i], points[i + 1], half) for i in range(len(points) - 1))


def reach(grid: Grid, p, direction, half: float, longest: float) -> float:
    """How far (m, at most ``longest``) a square centred at ``p`` can travel along the unit
    ``direction`` without touching a wall, in steps of a quarter cell; 0 when it does not fit at ``p``."""
    step = grid.res / 4.0
    px, py, dx, dy = float(p[0]), float(p[1]), float(direction[0]), float(direction[1])
    if not swept_clear(grid, p, p, half):
        return 0.0
    lo, n = 0.0, int(longest / step)
    for k in range(1, n + 1):
        d = k * step
        if not swept_clear(grid, p, (px + d * dx, py + d * dy), half):
            break
        lo = d
    return lo


def segment_point_dist(a, b, p) -> float:
    """Distance from point p to the segment a-b (m)."""
    from ..kernels.geometry import point_segment_dist

    return float(point_segment_dist(float(p[0]), float(p[1]), float(a[0]), float(a[1]), float(b[0]), float(b[1])))


def keeps_off(points, spots, distance: float) -> bool:
    """Does the polyline ``points`` keep at least ``distance`` from every point of ``spots``?"""
    pts = [points[0], points[0]] if len(points) == 1 else points
    return all(segment_point_dist(pts[i], pts[i + 1], s) >= distance for s in spots for i in range(len(pts) - 1))


class Route:
    """The robot's global path, by arc length: where the robot is expected after s metres and when.

    The expected arrival at arc length s is ``s / u + u / (2 a_v)``: a start from rest at the
    acceleration ``a_v`` up to the cruise speed ``u``, then ``u`` all the way (what the crossers and
    stoppers are timed from)."""

    def __init__(self, points: np.ndarray, speed: float, a_v: float):
        self.points = np.asarray(points, dtype=np.float64)
        seg = np.diff(self.points, axis=0)
        self.lengths = np.hypot(seg[:, 0], seg[:, 1])
        self.cum = np.concatenate([[0.0], np.cumsum(self.lengths)])
        self.length = float(self.cum[-1])
        self.speed, self.a_v = float(speed), float(a_v)

    def at(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """(point, unit tangent) at arc length s."""
        s = min(max(s, 0.0), self.length)
        i = int(np.searchsorted(self.cum, s, side="right")) - 1
        i = min(max(i, 0), len(self.lengths) - 1)
        while self.lengths[i] == 0.0 and i > 0:
            i -= 1
        f = (s - self.cum[i]) / self.lengths[i] if self.lengths[i] > 0 else 0.0
        a, b = self.points[i], self.points[i + 1]
        tangent = (b - a) / self.lengths[i] if self.lengths[i] > 0 else np.array([1.0, 0.0])
        return a + f * (b - a), tangent

    def segment(self, s: float) -> int:
        """The index of the path segment that holds arc length s."""
        i = int(np.searchsorted(self.cum, min(max(s, 0.0), self.length), side="right")) - 1
        return min(max(i, 0), len(self.lengths) - 1)

    def eta(self, s: float) -> float:
        """Expected time (s) at which the robot reaches arc length s."""
        return s / self.speed + self.speed / (2.0 * self.a_v)


def blocked_with(grid: Grid, squares, factor: int) -> Grid:
    """``grid`` refined ``factor`` times per axis with the squares ``(x, y, half)`` blocked
    wherever they overlap a fine cell (a conservative picture of squares that stand still)."""
    occ = np.kron(grid.occ, np.ones((factor, factor), np.uint8)) if factor > 1 else grid.occ.copy()
    res = grid.res / factor
    (ox, oy), (rows, cols) = grid.origin, occ.shape
    for x, y, half in squares:
        c0, c1 = max(0, int(math.floor((x - half - ox) / res))), min(cols, int(math.ceil((x + half - ox) / res)))
        r0, r1 = max(0, int(math.floor((y - half - oy) / res))), min(rows, int(math.ceil((y + half - oy) / res)))
        occ[r0:r1, c0:c1] = 1
    return Grid(occ=occ, res=res, origin=grid.origin, source=grid.source, meta=grid.meta)
