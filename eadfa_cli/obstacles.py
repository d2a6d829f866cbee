"""Moving obstacles as data (SPEC §6): axis-aligned squares or discs (``shape = "disc"``,
pedestrian-like) whose centre is a pure function of time.

Motions:
  linear     start + velocity * t, optionally frozen at ``stop_time`` (s) or at the ``stop_at``
             point (where the line reaches it)
  pingpong   back and forth between ``points[0]`` and ``points[1]`` at ``speed``
  waypoints  along ``points`` at ``speed``; ``loop`` returns to the first point, else it stops at the last
Seeded jitter (SPEC §8) perturbs the start position (±``jitter_pos`` m per axis) and the speed
(±``jitter_speed`` fraction) of every obstacle, deterministically from the seed.

Positions are computed in one place, ``kernels.world.obstacle_position``, from the motion arrays
built here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .kernels.layouts import LEG, MOTION, MOTION_KINDS, OBSTACLE_STATE


@dataclass(frozen=True)
class MovingObstacles:
    """The run's moving obstacles: their motions as the kernels read them, with names and sizes.

    ``motions`` (K,) ``layouts.MOTION``; ``legs`` ``layouts.LEG`` rows, the polylines; ``warp``
    (K, m, 2) or None: each obstacle's perturbed clock (``sim/perturb.py``, ``kernels.world``),
    stops and speed changes that a predictor does not know about.
    """

    motions: np.ndarray
    legs: np.ndarray
    names: tuple[str, ...]
    warp: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.motions)

    @property
    def sizes(self) -> list[float]:
        """Side of each square (a disc: its diameter), m."""
        return [2.0 * float(h) for h in self.motions["half"]]

    @property
    def discs(self) -> list[bool]:
        """Which obstacles are discs (the others are squares)."""
        return [bool(d) for d in self.motions["disc"]]

    def states(self, t: float, out: np.ndarray | None = None) -> np.ndarray:
        """Every obstacle's centre, velocity and half side at time t (``layouts.OBSTACLE_STATE``)."""
        from .kernels.world import obstacle_states, warped_states

        out = np.zeros(len(self), OBSTACLE_STATE) if out is None else out
        if self.warp is None:
            obstacle_states(self.motions, self.legs, float(t), out)
        else:
            warped_states(self.motions, self.legs, self.warp, float(t), out)
        return out

    def position(self, i: int, t: float) -> tuple[float, float]:
        """Centre of obstacle i at time t (m)."""
        from .kernels.world import obstacle_clock, obstacle_position

        tau = float(t) if self.warp is None else obstacle_clock(self.warp, int(i), float(t))
        x, y = obstacle_position(self.motions, self.legs, int(i), tau)
        return float(x), float(y)

    def track(self, times: np.ndarray) -> np.ndarray:
        """Centres at each of ``times``: (len(times), K, 2)."""
        from .kernels.world import obstacle_track, warped_track

        times = np.ascontiguousarray(times, dtype=np.float64)
        if self.warp is None:
            return obstacle_track(self.motions, self.legs, times)
        return warped_track(self.motions, self.legs, self.warp, times)


def _polyline(kind: str, pts: np.ndarray, loop: bool) -> np.ndarray:
    """The points an obstacle travels through: pingpong a, b, a; looping waypoints back to the first."""
    if kind == "pingpong":
        return np.vstack([pts[0], pts[1], pts[0]])
    if kind == "waypoints" and loop:
        return np.vstack([pts, pts[:1]])
    return pts


def build_obstacles(configs, seed: int | None, jitter: bool, jitter_pos: float, jitter_speed: float) -> MovingObstacles:
    """``MovingObstacles`` from ``ObstacleConfig`` models, jittered by ``seed`` when asked."""
    rng = np.random.default_rng(seed) if jitter else None
    draws: dict[str, tuple[np.ndarray, float]] = {}  # group -> (shift, speed factor)
    motions = np.zeros(len(configs), MOTION)
    legs: list[tuple[float, float, float]] = []
    names = []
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
            # one draw per obstacle, or one per group: a group (squares shuttling in phase) is one
            # coordinated system, shifted and sped up as a whole, so its members keep their spacing
            if c.group is not None and c.group in draws:
                shift, factor = draws[c.group]
            else:
                shift = rng.uniform(-jitter_pos, jitter_pos, 2)
                factor = 1.0 + rng.uniform(-jitter_speed, jitter_speed)
                if c.group is not None:
                    draws[c.group] = (shift, factor)
            pts = pts + shift
            speed *= factor
            if c.kind == "linear" and math.isfinite(stop_time) and c.stop_at is not None and speed > 0:
                # keep the stop *point* where it was meant to be, not the stop time
                stop_time = max(0.0, float(np.dot(np.array(c.stop_at) - pts[0], direction)) / speed)
        line = _polyline(c.kind, pts, c.loop)
        seg = np.diff(line, axis=0)
        lengths = np.hypot(seg[:, 0], seg[:, 1])
        m = motions[i]
        m["kind"], m["speed"] = MOTION_KINDS.index(c.kind), speed
        m["dir_x"], m["dir_y"] = direction
        m["stop_time"], m["start_time"], m["loop"] = stop_time, c.start_time, c.loop
        m["total"], m["half"] = float(lengths.sum()), 0.5 * c.size
        m["disc"] = c.shape == "disc"
        m["first_leg"], m["n_points"] = len(legs), len(line)
        for j, p in enumerate(line):
            legs.append((float(p[0]), float(p[1]), float(lengths[j]) if j < len(lengths) else 0.0))
        names.append(c.name or f"obstacle {i + 1}")
    return MovingObstacles(motions=motions, legs=np.array(legs, dtype=LEG).reshape(len(legs)), names=tuple(names))
