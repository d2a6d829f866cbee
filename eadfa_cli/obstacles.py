"""Moving obstacles as data (SPEC §6): axis-aligned squares whose centre is a pure function of time.

Motions:
  linear     start + velocity * t, optionally frozen at ``stop_time`` (s) or at the ``stop_at``
             point (where the line reaches it)
  pingpong   back and forth between ``points[0]`` and ``points[1]`` at ``speed``
  waypoints  along ``points`` at ``speed``; ``loop`` returns to the first point, else it stops at the last
Seeded jitter (SPEC §8) perturbs the start position (±``jitter_pos`` m per axis) and the speed
(±``jitter_speed`` fraction) of every obstacle, deterministically from the seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MovingObstacle:
    kind: str  # linear | pingpong | waypoints
    points: np.ndarray  # (k, 2): linear: [start]; pingpong: [a, b]; waypoints: the polyline
    speed: float  # m/s (linear: |velocity|)
    direction: np.ndarray  # linear: unit velocity direction
    size: float = 0.8  # side of the square, m
    stop_time: float = math.inf  # linear: s
    loop: bool = True  # waypoints
    start_time: float = 0.0  # s: the obstacle stays at its first point until then
    name: str = ""

    def __post_init__(self):
        # the legs of the path, computed once: position(t) is called twice per control step
        pts = self.points
        if self.kind == "pingpong":
            pts = np.vstack([pts[0], pts[1], pts[0]])
        elif self.kind == "waypoints" and self.loop:
            pts = np.vstack([pts, pts[:1]])
        seg = np.diff(pts, axis=0)
        lens = np.hypot(seg[:, 0], seg[:, 1])
        object.__setattr__(self, "_leg_pts", pts.tolist())
        object.__setattr__(self, "_leg_lens", lens.tolist())
        object.__setattr__(self, "_total", float(lens.sum()))

    @property
    def half(self) -> float:
        return 0.5 * self.size

    def position(self, t: float) -> tuple[float, float]:
        """Centre at time t (s)."""
        t = max(0.0, t - self.start_time)
        if self.kind == "linear":
            t = min(t, self.stop_time)
            d = self.speed * t
            p = self._leg_pts[0]
            return p[0] + float(self.direction[0]) * d, p[1] + float(self.direction[1]) * d
        pts, lens, total = self._leg_pts, self._leg_lens, self._total
        if total == 0.0 or self.speed == 0.0:
            return pts[0][0], pts[0][1]
        s = self.speed * t
        if self.kind == "pingpong" or self.loop:
            s = math.fmod(s, total)
        elif s >= total:
            return pts[-1][0], pts[-1][1]
        for k, ln in enumerate(lens):
            if s <= ln or k == len(lens) - 1:
                f = 0.0 if ln == 0 else min(1.0, s / ln)
                a, b = pts[k], pts[k + 1]
                return a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])
            s -= ln
        return pts[-1][0], pts[-1][1]  # pragma: no cover

    def velocity(self, t: float, eps: float = 1e-3) -> tuple[float, float]:
        """Velocity at time t (m/s), a finite difference of ``position`` (exact on straight legs)."""
        a = self.position(t)
        b = self.position(t + eps)
        return (b[0] - a[0]) / eps, (b[1] - a[1]) / eps


def build_obstacles(configs, seed: int | None, jitter: bool, jitter_pos: float, jitter_speed: float):
    """MovingObstacle list from ``ObstacleConfig`` models, jittered by ``seed`` when asked."""
    rng = np.random.default_rng(seed) if jitter else None
    draws: dict[str, tuple[np.ndarray, float]] = {}  # group -> (shift, speed factor)
    out = []
    for i, c in enumerate(configs):
        pts = np.array(c.points if c.kind != "linear" else [c.start], dtype=np.float64)
        speed = c.speed
        direction = np.zeros(2)
        stop_time = c.stop_time if c.stop_time is not None else math.inf
        if c.kind == "linear":
            vel = np.array(c.velocity, dtype=np.float64)
            speed = float(np.hypot(*vel))
            direction = vel / speed if speed > 0 else np.zeros(2)
            if c.stop_at is not None and speed > 0:
                d = float(np.dot(np.array(c.stop_at) - pts[0], direction))
                stop_time = min(stop_time, max(0.0, d / speed))
        if rng is not None:
            # one draw per obstacle, or per group: a group (e.g. the four squares shuttling in
            # phase in the 30x30 S2 corridor) is one coordinated system, so it is shifted and
            # sped up as a whole; independent speed draws desynchronised its members, and within
            # a minute two of them closed the gap the scenario leaves between them
            if c.group is not None and c.group in draws:
                shift, factor = draws[c.group]
            else:
                shift = rng.uniform(-jitter_pos, jitter_pos, 2)
                factor = 1.0 + rng.uniform(-jitter_speed, jitter_speed)
                if c.group is not None:
                    draws[c.group] = (shift, factor)
            pts = pts + shift
            speed *= factor
            if c.kind == "linear" and math.isfinite(stop_time):
                # keep the stop *point* where it was meant to be, not the stop time
                if c.stop_at is not None and speed > 0:
                    stop_time = max(0.0, float(np.dot(np.array(c.stop_at) - pts[0], direction)) / speed)
        out.append(MovingObstacle(kind=c.kind, points=pts, speed=speed, direction=direction, size=c.size,
                                  stop_time=stop_time, loop=c.loop, start_time=c.start_time,
                                  name=c.name or f"obstacle {i + 1}"))
    return out


def state_arrays(obstacles, t: float):
    """(x, y, vx, vy, half) float64 arrays at time t, for the kernels."""
    k = len(obstacles)
    arr = np.zeros((5, k))
    for i, o in enumerate(obstacles):
        arr[0, i], arr[1, i] = o.position(t)
        arr[2, i], arr[3, i] = o.velocity(t)
        arr[4, i] = o.half
    return arr[0].copy(), arr[1].copy(), arr[2].copy(), arr[3].copy(), arr[4].copy()


def obstacle_arrays(obstacles):
    """The obstacles as the arrays of ``kernels.step`` (``of`` (K, 11), ``legs`` (L, 3)): the very
    leg points, leg lengths and totals ``MovingObstacle.position`` uses, so positions agree bitwise."""
    kinds = {"linear": 0.0, "pingpong": 1.0, "waypoints": 2.0}
    of = np.zeros((len(obstacles), 11))
    rows: list[list[float]] = []
    for i, o in enumerate(obstacles):
        pts, lens = o._leg_pts, o._leg_lens
        of[i] = (kinds[o.kind], o.speed, float(o.direction[0]), float(o.direction[1]), o.stop_time, o.start_time,
                 1.0 if o.loop else 0.0, o._total, o.half, len(rows), len(pts))
        for j, p in enumerate(pts):
            rows.append([p[0], p[1], lens[j] if j < len(lens) else 0.0])
    legs = np.array(rows, dtype=np.float64).reshape(len(rows), 3)
    return of, legs
