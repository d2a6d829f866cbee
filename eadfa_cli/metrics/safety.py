"""Safety of a run (docs/metrics.md): clearances, time-to-collision with the moving squares,
near misses and time in danger. Arrays in, numbers out.

Bodies: the robot is a disc of radius r, a moving obstacle an axis-aligned square of half side h
(SPEC §1, §6) or a disc of radius h. A gap is the distance between the two bodies (<= 0: in contact).
"""

from __future__ import annotations

import numpy as np


def _box_interval(d: np.ndarray, u: np.ndarray, hx: np.ndarray, hy: np.ndarray):
    """Times [t_in, t_out] a point d + u t spends inside the box |x| <= hx, |y| <= hy (slabs);
    t_in > t_out when never."""
    t_in = np.full(len(d), -np.inf)
    t_out = np.full(len(d), np.inf)
    for axis, half in ((0, hx), (1, hy)):
        p, s = d[:, axis], u[:, axis]
        moving = s != 0
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.where(moving, (-half - p) / s, -np.inf)
            b = np.where(moving, (half - p) / s, np.inf)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        outside = ~moving & (np.abs(p) > half)  # parallel to the slab and outside it: never inside
        lo = np.where(outside, np.inf, lo)
        hi = np.where(outside, -np.inf, hi)
        t_in, t_out = np.maximum(t_in, lo), np.minimum(t_out, hi)
    return t_in, t_out


def _disc_interval(d: np.ndarray, u: np.ndarray, r: float):
    """Times [t_in, t_out] a point d + u t spends within r of the origin; t_in > t_out when never."""
    a = u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1]
    b = 2.0 * (d[:, 0] * u[:, 0] + d[:, 1] * u[:, 1])
    c = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] - r * r
    disc = b * b - 4.0 * a * c
    still = a == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.where(disc >= 0, disc, 0.0))
        t_in = np.where(still, np.where(c <= 0, -np.inf, np.inf), (-b - root) / (2.0 * a))
        t_out = np.where(still, np.where(c <= 0, np.inf, -np.inf), (-b + root) / (2.0 * a))
    never = ~still & (disc < 0)
    return np.where(never, np.inf, t_in), np.where(never, -np.inf, t_out)


def time_to_collision(rel_pos: np.ndarray, rel_vel: np.ndarray, half: np.ndarray, radius: float,
                      horizon: float = np.inf, disc: np.ndarray | None = None) -> np.ndarray:
    """Time (s) until a disc of ``radius`` touches an axis-aligned square of half side ``half``
    (where ``disc`` is True: a disc of radius ``half``) when both keep their velocities:
    ``rel_pos`` (N, 2) is the robot's centre minus the obstacle's, ``rel_vel`` (N, 2) its velocity
    minus the obstacle's. 0 when they touch now, inf when never (or, with a ``horizon``, not
    within it: such pairs are not solved).

    The disc touches the square when its centre enters the square grown by ``radius`` (a rounded
    square: two rectangles and four corner discs); the first entry over the six pieces is the
    exact time of first contact. Two discs touch when the centres come within the sum of the radii."""
    d = np.asarray(rel_pos, dtype=np.float64).reshape(-1, 2)
    u = np.asarray(rel_vel, dtype=np.float64).reshape(-1, 2)
    h = np.broadcast_to(np.asarray(half, dtype=np.float64), (len(d),))
    round_ = np.zeros(len(d), bool) if disc is None else np.broadcast_to(np.asarray(disc, dtype=bool), (len(d),))
    ttc = np.full(len(d), np.inf)
    if np.isfinite(horizon):
        # the bodies are at least |d| - h sqrt 2 - r apart and close at most at |u|
        near = np.hypot(d[:, 0], d[:, 1]) - h * np.sqrt(2.0) - radius <= np.hypot(u[:, 0], u[:, 1]) * horizon
        if not near.all():
            ttc[near] = time_to_collision(d[near], u[near], h[near], radius, disc=round_[near])
            return ttc
    pieces = [_box_interval(d, u, h + radius, h), _box_interval(d, u, h, h + radius)]
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            corner = np.column_stack([sx * h, sy * h])
            pieces.append(_disc_interval(d - corner, u, radius))
    if round_.any():
        square = ~round_
        pieces = [(np.where(square, a, np.inf), np.where(square, b, -np.inf)) for a, b in pieces]
        a, b = _disc_interval(d, u, radius + h)
        pieces.append((np.where(round_, a, np.inf), np.where(round_, b, -np.inf)))
    for t_in, t_out in pieces:
        hit = (t_in <= t_out) & (t_out >= 0)
        ttc = np.where(hit, np.minimum(ttc, np.maximum(t_in, 0.0)), ttc)
    return ttc


def danger(gaps: np.ndarray, d_safe: float) -> tuple[int, int]:
    """(near misses, steps in danger) of a gap series (m; nan = nothing there): a step is in
    danger when its gap is below ``d_safe``; a near miss is a stretch of consecutive steps in
    danger whose gaps all stay above 0 (one that reaches contact is a collision, not a near miss)."""
    g = np.asarray(gaps, dtype=np.float64)
    inside = g < d_safe  # nan compares False
    if not inside.any():
        return 0, 0
    edges = np.diff(np.concatenate([[0], inside.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    near = sum(1 for s, e in zip(starts, ends) if g[s:e].min() > 0.0)
    return near, int(inside.sum())
