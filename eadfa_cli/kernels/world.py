"""The simulated world between two control steps (SPEC §1, §5.9, §6): the robot's unicycle move,
the moving obstacles' positions as a pure function of time, and the robot's gaps.

Layouts: ``layouts.MOTION`` / ``LEG`` (the obstacles' motions), ``layouts.OBSTACLE_STATE`` (their
state at one time). Plain-Python twins for the tests: ``tests/reference_world.py``.
"""

import math

import numpy as np

from ._jit import inner, njit, twin
from .geometry import border_dist, point_box_dist, point_clearance, point_segment_dist, segment_box_dist


@twin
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


@inner
def _set_state(motions, legs, i, t_now, t_next, eps, o):
    """``o`` = obstacle i where its motion is at ``t_now``, moving as it goes from there to where
    it is at ``t_next`` within ``eps`` s (the forward difference), its half side and shape."""
    ax, ay = obstacle_position(motions, legs, i, t_now)
    bx, by = obstacle_position(motions, legs, i, t_next)
    o.x = ax
    o.y = ay
    o.vx = (bx - ax) / eps
    o.vy = (by - ay) / eps
    o.half = motions[i].half
    o.disc = motions[i].disc


@njit
def obstacle_states(motions, legs, t, out):
    """``out[i]`` = centre, velocity, half side (a disc: radius) and shape of obstacle i at time t.
    The velocity is the forward difference over 1 ms, exact on a straight leg."""
    eps = 1e-3
    for i in range(motions.shape[0]):
        _set_state(motions, legs, i, t, t + eps, eps, out[i])


@inner
def place_polygon(vertices, x, y, theta, out):
    """``out`` = the footprint's vertices (robot frame) at the pose (x, y, theta), in the world."""
    c = math.cos(theta)
    s = math.sin(theta)
    for k in range(vertices.shape[0]):
        out[k, 0] = x + vertices[k, 0] * c - vertices[k, 1] * s
        out[k, 1] = y + vertices[k, 0] * s + vertices[k, 1] * c


@inner
def _inside_polygon(poly, px, py):
    """Even-odd rule: is (px, py) inside the polygon ``poly`` (n, 2)?"""
    inside = False
    n = poly.shape[0]
    for k in range(n):
        x0 = poly[k, 0]
        y0 = poly[k, 1]
        x1 = poly[(k + 1) % n, 0]
        y1 = poly[(k + 1) % n, 1]
        if (y0 > py) != (y1 > py) and px < x0 + (py - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


@twin
def polygon_box_dist(poly, x0, y0, x1, y1):
    """Distance between a simple polygon (n, 2) and a box; 0 when they overlap (an edge meets
    the box, or the box lies inside the polygon)."""
    n = poly.shape[0]
    d = math.inf
    for k in range(n):
        e = segment_box_dist(poly[k, 0], poly[k, 1], poly[(k + 1) % n, 0], poly[(k + 1) % n, 1], x0, y0, x1, y1)
        if e < d:
            d = e
    if d > 0.0 and _inside_polygon(poly, 0.5 * (x0 + x1), 0.5 * (y0 + y1)):
        return 0.0
    return d


@inner
def polygon_point_dist(poly, px, py):
    """Distance from the point (px, py) to a simple polygon (n, 2); 0 inside it."""
    if _inside_polygon(poly, px, py):
        return 0.0
    n = poly.shape[0]
    d = math.inf
    for k in range(n):
        e = point_segment_dist(px, py, poly[k, 0], poly[k, 1], poly[(k + 1) % n, 0], poly[(k + 1) % n, 1])
        if e < d:
            d = e
    return d


@inner
def body_dist(px, py, o):
    """Distance from the point (px, py) to the moving obstacle ``o`` (``OBSTACLE_STATE``): to its
    square, or to its disc (centre distance minus radius); 0 inside it."""
    if o.disc:
        return max(0.0, math.hypot(px - o.x, py - o.y) - o.half)
    return point_box_dist(px, py, o.x - o.half, o.y - o.half, o.x + o.half, o.y + o.half)


@inner
def _polygon_static_gap(occ, res, ox, oy, poly, x, y, inscribed, circumscribed, cap):
    """``min(cap, distance from the placed polygon to the nearest blocked square or the border)``.

    The polygon lies within ``circumscribed`` of its origin (x, y) and holds the disc of
    ``inscribed`` about it, so with the origin's clearance d its gap lies in
    [d - circumscribed, d - inscribed]: only squares within ``circumscribed + min(cap, d -
    inscribed)`` of the origin can be the nearest one."""
    rows, cols = occ.shape
    wx = cols * res
    wy = rows * res
    best = cap
    for k in range(poly.shape[0]):  # the border: the rectangle's nearest side to a vertex
        best = min(best, border_dist(poly[k, 0], poly[k, 1], ox, oy, wx, wy))
    if best <= 0.0:
        return 0.0
    d = point_clearance(occ, res, ox, oy, x, y, circumscribed + cap)
    if d - circumscribed >= best:
        return best
    reach = circumscribed + min(best, d - inscribed)
    c0 = max(0, int(math.floor((x - reach - ox) / res)))
    c1 = min(cols - 1, int(math.floor((x + reach - ox) / res)))
    r0 = max(0, int(math.floor((y - reach - oy) / res)))
    r1 = min(rows - 1, int(math.floor((y + reach - oy) / res)))
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            if occ[r, c] == 0:
                continue
            bx0 = ox + c * res
            by0 = oy + r * res
            if point_box_dist(x, y, bx0, by0, bx0 + res, by0 + res) > reach:
                continue
            g = polygon_box_dist(poly, bx0, by0, bx0 + res, by0 + res)
            if g < best:
                best = g
                if best <= 0.0:
                    return 0.0
    return best


@njit
def footprint_gaps(occ, res, ox, oy, radius, vertices, inscribed, x, y, theta, dyn, poly):
    """The robot's gaps at the pose (x, y, theta) (m, SPEC §1): to the static squares and the
    border (exact up to 1 m, then saturated), and to the nearest moving obstacle (inf when there is
    none). A disc (``vertices`` empty): clearance minus ``radius``, negative when it overlaps (to a
    round obstacle: centre distance minus both radii). A polygon: the distance from the footprint
    itself, 0 when it overlaps; ``poly`` is a buffer of the vertices' shape."""
    if vertices.shape[0] == 0:
        gap_static = point_clearance(occ, res, ox, oy, x, y, radius + 1.0) - radius
        gap_dynamic = math.inf
        for k in range(dyn.shape[0]):
            o = dyn[k]
            if o.disc:
                g = math.hypot(x - o.x, y - o.y) - o.half - radius
            else:
                g = point_box_dist(x, y, o.x - o.half, o.y - o.half, o.x + o.half, o.y + o.half) - radius
            if g < gap_dynamic:
                gap_dynamic = g
        return gap_static, gap_dynamic
    place_polygon(vertices, x, y, theta, poly)
    gap_static = _polygon_static_gap(occ, res, ox, oy, poly, x, y, inscribed, radius, 1.0)
    gap_dynamic = math.inf
    for k in range(dyn.shape[0]):
        o = dyn[k]
        if body_dist(x, y, o) - radius >= gap_dynamic:
            continue
        if o.disc:
            g = max(0.0, polygon_point_dist(poly, o.x, o.y) - o.half)
        else:
            g = polygon_box_dist(poly, o.x - o.half, o.y - o.half, o.x + o.half, o.y + o.half)
        if g < gap_dynamic:
            gap_dynamic = g
    return gap_static, gap_dynamic


@twin
def obstacle_near(dyn, x, y, radius):
    """Is an obstacle that is moving now closer to (x, y) than ``radius`` plus its half side? One
    that has stopped (or not yet started) does not count: waiting for it to pass means nothing."""
    for k in range(dyn.shape[0]):
        o = dyn[k]
        if o.vx * o.vx + o.vy * o.vy > 1e-12 and math.hypot(o.x - x, o.y - y) < radius + o.half:
            return True
    return False


@njit
def advance(occ, res, ox, oy, radius, vertices, inscribed, x, y, theta, v, w, dt, motions, legs, t_next, dyn,
            near_radius, poly):
    """The world one control cycle on: the robot moves with (v, w), the obstacles go to
    ``t_next`` (into ``dyn``), and the robot's gaps are measured there (``footprint_gaps``:
    ``radius`` the disc's, or the polygon's circumscribed radius).

    Returns (x, y, theta, gap_static, gap_dynamic, near): ``near`` = ``obstacle_near`` within
    ``near_radius`` (what pauses the progress clocks)."""
    x, y, theta = move(x, y, theta, v, w, dt)
    obstacle_states(motions, legs, t_next, dyn)
    gap_static, gap_dynamic = footprint_gaps(occ, res, ox, oy, radius, vertices, inscribed, x, y, theta, dyn, poly)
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


# --- perturbed true motion (``sim.motion_stop`` / ``sim.motion_speed``, ``sim/perturb.py``) ---
# ``warp`` (K, m, 2): per obstacle, breakpoints (t, tau) of a piecewise-linear clock at an even
# spacing, rising from (0, 0); obstacle i is at time t where its unperturbed motion is at tau(t).
# A flat piece is a stop, a steeper or shallower one a faster or slower spell; past the last
# breakpoint the clock runs at rate 1.

@njit
def obstacle_clock(warp, i, t):
    """tau of obstacle ``i`` at time ``t`` (s) under ``warp``."""
    m = warp.shape[1]
    if t <= 0.0:
        return t
    last_t = warp[i, m - 1, 0]
    if t >= last_t:
        return warp[i, m - 1, 1] + (t - last_t)
    step = warp[i, 1, 0] - warp[i, 0, 0]
    j = min(int(math.floor(t / step)), m - 2)
    t0 = warp[i, j, 0]
    return warp[i, j, 1] + (t - t0) * (warp[i, j + 1, 1] - warp[i, j, 1]) / step


@njit
def warped_states(motions, legs, warp, t, out):
    """``obstacle_states`` under ``warp``: the velocity is the forward difference over 1 ms of the
    warped motion (0 during a stop)."""
    eps = 1e-3
    for i in range(motions.shape[0]):
        _set_state(motions, legs, i, obstacle_clock(warp, i, t), obstacle_clock(warp, i, t + eps), eps, out[i])


@njit
def advance_warped(occ, res, ox, oy, radius, vertices, inscribed, x, y, theta, v, w, dt, motions, legs, warp, t_next,
                   dyn, near_radius, poly):
    """``advance`` with the obstacles' motion under ``warp``."""
    x, y, theta = move(x, y, theta, v, w, dt)
    warped_states(motions, legs, warp, t_next, dyn)
    gap_static, gap_dynamic = footprint_gaps(occ, res, ox, oy, radius, vertices, inscribed, x, y, theta, dyn, poly)
    return x, y, theta, gap_static, gap_dynamic, obstacle_near(dyn, x, y, near_radius)


@njit
def warped_track(motions, legs, warp, times):
    """``obstacle_track`` under ``warp``."""
    k = motions.shape[0]
    out = np.empty((times.shape[0], k, 2))
    for j in range(times.shape[0]):
        for i in range(k):
            out[j, i, 0], out[j, i, 1] = obstacle_position(motions, legs, i, obstacle_clock(warp, i, times[j]))
    return out
