"""The simulated world between two control steps (SPEC §1, §5.9, §6): the robot's unicycle move,
the moving obstacles' positions as a pure function of time, and the robot's gaps.

Layouts: ``layouts.MOTION`` / ``LEG`` (the obstacles' motions), ``layouts.OBSTACLE_STATE`` (their
state at one time). Plain-Python twins for the tests: ``tests/reference_world.py``.
"""

import math

import numpy as np

from ._jit import njit
from .geometry import point_box_dist, point_clearance


@njit
def wrap_angle(a):
    """``a`` wrapped into [-pi, pi) (rad)."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@njit
def move(x, y, theta, v, w, dt):
    """One unicycle step (SPEC §4): x and y move along the old heading, then the heading turns;
    the heading comes back wrapped. The rollouts integrate the same update (unwrapped)."""
    x += v * dt * math.cos(theta)
    y += v * dt * math.sin(theta)
    return x, y, wrap_angle(theta + w * dt)


@njit
def obstacle_position(motions, legs, i, t):
    """Centre (m) of moving obstacle ``i`` at time ``t`` (s).

    It waits at its first point until ``start_time``. Linear: start + direction * speed * t,
    frozen from ``stop_time``. Pingpong and looping waypoints: the point at arc length
    ``speed * t`` modulo the polyline's length; other waypoints stop at the last point.
    """
    m = motions[i]
    tt = t - m.start_time
    if not tt > 0.0:
        tt = 0.0
    off = m.first_leg
    last = off + m.n_points - 1
    if m.kind == 0:  # linear
        if m.stop_time < tt:
            tt = m.stop_time
        d = m.speed * tt
        return legs[off].x + m.dir_x * d, legs[off].y + m.dir_y * d
    if m.total == 0.0 or m.speed == 0.0:
        return legs[off].x, legs[off].y
    s = m.speed * tt
    if m.kind == 1 or m.loop:  # pingpong, looping waypoints
        s = np.fmod(s, m.total)
    elif s >= m.total:
        return legs[last].x, legs[last].y
    for j in range(off, last):
        length = legs[j].length
        if s <= length or j == last - 1:
            f = 0.0
            if length != 0.0:
                f = min(1.0, s / length)
            a = legs[j]
            b = legs[j + 1]
            return a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)
        s -= length
    return legs[last].x, legs[last].y


@njit
def obstacle_states(motions, legs, t, out):
    """``out[i]`` = centre, velocity and half side of obstacle i at time t. The velocity is the
    forward difference over 1 ms, exact on a straight leg."""
    eps = 1e-3
    for i in range(motions.shape[0]):
        ax, ay = obstacle_position(motions, legs, i, t)
        bx, by = obstacle_position(motions, legs, i, t + eps)
        o = out[i]
        o.x = ax
        o.y = ay
        o.vx = (bx - ax) / eps
        o.vy = (by - ay) / eps
        o.half = motions[i].half


@njit
def point_gaps(occ, res, ox, oy, radius, x, y, dyn):
    """The robot's gaps at (x, y) (m, clearance minus radius, SPEC §1): to the static squares and
    the border (exact up to radius + 1 m, then saturated), and to the nearest moving square
    (inf when there is none)."""
    gap_static = point_clearance(occ, res, ox, oy, x, y, radius + 1.0) - radius
    gap_dynamic = math.inf
    for k in range(dyn.shape[0]):
        o = dyn[k]
        g = point_box_dist(x, y, o.x - o.half, o.y - o.half, o.x + o.half, o.y + o.half) - radius
        if g < gap_dynamic:
            gap_dynamic = g
    return gap_static, gap_dynamic


@njit
def obstacle_near(dyn, x, y, radius):
    """Is a moving obstacle's centre closer to (x, y) than ``radius`` plus its half side?"""
    for k in range(dyn.shape[0]):
        o = dyn[k]
        if math.hypot(o.x - x, o.y - y) < radius + o.half:
            return True
    return False


@njit
def advance(occ, res, ox, oy, radius, x, y, theta, v, w, dt, motions, legs, t_next, dyn, near_radius):
    """The world one control cycle on: the robot moves with (v, w), the obstacles go to
    ``t_next`` (into ``dyn``), and the robot's gaps are measured there.

    Returns (x, y, theta, gap_static, gap_dynamic, near): ``near`` = ``obstacle_near`` within
    ``near_radius`` (what pauses the progress clocks)."""
    x, y, theta = move(x, y, theta, v, w, dt)
    obstacle_states(motions, legs, t_next, dyn)
    gap_static, gap_dynamic = point_gaps(occ, res, ox, oy, radius, x, y, dyn)
    return x, y, theta, gap_static, gap_dynamic, obstacle_near(dyn, x, y, near_radius)


@njit
def obstacle_track(motions, legs, times):
    """The obstacles' centres at each time: (len(times), K, 2)."""
    k = motions.shape[0]
    out = np.empty((times.shape[0], k, 2))
    for j in range(times.shape[0]):
        for i in range(k):
            out[j, i, 0], out[j, i, 1] = obstacle_position(motions, legs, i, times[j])
    return out
