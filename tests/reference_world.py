"""Plain-Python twins of ``eadfa_cli.kernels.world``: obstacle motion (SPEC §6) from the
obstacle's own description, not from the kernel's arrays."""

from __future__ import annotations

import math

#: the ``layouts.OBSTACLE_STATE`` fields a test gives a square as a tuple (x, y, vx, vy, half):
#: ``dyn[SQUARE][i] = (...)``; the fields after them (``grow``, ...) stay 0
SQUARE = ["x", "y", "vx", "vy", "half"]


def position(kind, points, speed, t, direction=(0.0, 0.0), stop_time=math.inf, start_time=0.0, loop=True):
    """Centre at time t: linear start + direction * speed * min(t, stop_time); pingpong a -> b ->
    a ...; waypoints along the polyline (back to the first point when looping, else stopping)."""
    t = max(0.0, t - start_time)
    if kind == "linear":
        d = speed * min(t, stop_time)
        return points[0][0] + direction[0] * d, points[0][1] + direction[1] * d
    pts = list(points)
    if kind == "pingpong":
        pts = [points[0], points[1], points[0]]
    elif loop:
        pts = pts + [pts[0]]
    legs = [math.dist(a, b) for a, b in zip(pts, pts[1:])]
    total = sum(legs)
    if total == 0 or speed == 0:
        return tuple(pts[0])
    s = speed * t
    if kind == "pingpong" or loop:
        s = math.fmod(s, total)
    elif s >= total:
        return tuple(pts[-1])
    for (a, b), length in zip(zip(pts, pts[1:]), legs):
        if s <= length:
            f = s / length if length else 0.0
            return a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])
        s -= length
    return tuple(pts[-1])
