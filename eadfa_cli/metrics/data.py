"""What a metric reads of a run (``RunData``), built from a finished run or from a saved run record,
and how a metric describes itself (``MetricInfo``).

The record holds, per control step i = 0..n-1, the state the planner saw at the step's start
(x, y, theta; m, rad), the command it chose (v, w; m/s, rad/s; the unicycle moves with exactly
that command over the step), and the robot's gaps after the move (gap_static, gap_dynamic:
clearance minus the robot's radius, m; nan when there is no moving obstacle). ``final_pose`` is
the pose after the last step and ``obstacles`` the moving squares' centres at every step's start
and at the end, so positions and obstacle centres share the times 0, dt, ..., n*dt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import cached_property
from typing import Any

import numpy as np

from ..errors import InputFileError
from ..runlog import get_dotted as _get


@dataclass(frozen=True)
class MetricInfo:
    """One metric: its name (a column of every record, table and sweep), unit ("" for a pure
    number, "count" for a count), a one-line definition and where it comes from."""

    name: str
    unit: str
    definition: str
    reference: str = ""
    plugin: str = ""  # the metric plugin that computes it; "" for the run's own (SPEC §7) metrics


#: Where each ``RunData`` field is found in a run record (``eadfa simulate --out``): what a
#: refusal names when a record lacks one.
SOURCES = {
    "dt": "config.local_planner.dt", "x": "steps.x", "y": "steps.y", "theta": "steps.theta", "v": "steps.v",
    "w": "steps.w", "gap_static": "steps.gap_static", "gap_dynamic": "steps.gap_dynamic",
    "final_pose": "final_pose", "obstacles": "obstacles", "obstacle_sizes": "obstacle_sizes",
    "obstacle_discs": "config.obstacles",
    "radius": "config.robot.radius", "d_safe": "config.robot.safety_distance", "v_max": "config.robot.v_max",
    "moving_threshold": "config.sim.moving_threshold", "target": "config.goal",
    "reference_length": "global_length", "outcome": "outcome",
}
STEP_COLUMNS = ("x", "y", "theta", "v", "w", "gap_static", "gap_dynamic")


class MissingRunData(InputFileError):
    """A run record lacks what a metric needs (exit 2)."""


@dataclass(frozen=True)
class RunData:
    """A run as the metrics read it. A field is ``None`` when the source lacks it; a metric
    plugin names the fields it needs in ``requires`` and is refused on a record without them.

    Per step (length n): ``x``, ``y``, ``theta``, ``v``, ``w``, ``gap_static``, ``gap_dynamic``.
    ``obstacles`` (n + 1, K, 2) and ``obstacle_sizes`` (K,) side of each square (m; a disc: its
    diameter), ``obstacle_discs`` (K,) which are discs (``config.obstacles``' shapes). The settings
    of the run: ``dt`` (s), ``radius``, ``d_safe`` (``robot.safety_distance``) and
    ``reference_length`` (the first optimised global path, m), ``v_max`` (m/s),
    ``moving_threshold`` (m/s), ``target`` (x, y) and ``outcome``.
    """

    dt: float | None = None
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    theta: np.ndarray | None = None
    v: np.ndarray | None = None
    w: np.ndarray | None = None
    gap_static: np.ndarray | None = None
    gap_dynamic: np.ndarray | None = None
    final_pose: tuple[float, float, float] | None = None
    obstacles: np.ndarray | None = None
    obstacle_sizes: np.ndarray | None = None
    obstacle_discs: np.ndarray | None = None
    radius: float | None = None
    d_safe: float | None = None
    v_max: float | None = None
    moving_threshold: float | None = None
    target: tuple[float, float] | None = None
    reference_length: float | None = None
    outcome: str | None = None

    # -- derived (each reads only the fields named in its docstring) --------------------------

    @property
    def n(self) -> int:
        """Control steps (from ``x``)."""
        return len(self.x)

    @property
    def reached(self) -> bool:
        """outcome."""
        return self.outcome == "reached"

    @property
    def travel_time(self) -> float:
        """x, dt: n * dt (s)."""
        return self.n * self.dt

    @cached_property
    def positions(self) -> np.ndarray:
        """x, y, final_pose: the n + 1 positions (m), at times 0, dt, ..., n * dt."""
        return np.column_stack([np.append(self.x, self.final_pose[0]), np.append(self.y, self.final_pose[1])])

    @cached_property
    def headings(self) -> np.ndarray:
        """theta, final_pose: the n + 1 headings (rad, wrapped)."""
        return np.append(self.theta, self.final_pose[2])

    @cached_property
    def length(self) -> float:
        """x, y, final_pose: the driven length (m)."""
        return float(np.hypot(*np.diff(self.positions, axis=0).T).sum())

    @cached_property
    def obstacle_velocities(self) -> np.ndarray:
        """obstacles, dt: each square's mean velocity over each step (n, K, 2), m/s; exact on a
        straight leg."""
        return np.diff(self.obstacles, axis=0) / self.dt

    def missing(self, names) -> list[str]:
        """The record paths (``SOURCES``) of the fields in ``names`` that are ``None``."""
        return [SOURCES.get(n, n) for n in names if getattr(self, n) is None]

    # -- construction -------------------------------------------------------------------------

    @classmethod
    def from_steps(cls, steps: np.ndarray, final_pose, dt: float, outcome: str, obstacles, obstacle_sizes,
                   config: dict[str, Any], reference_length: float) -> RunData:
        """From a finished run: its ``layouts.STEP`` rows, the pose after the last step, the
        obstacle track and the resolved scenario (``Scenario.model_dump(mode="json")``)."""
        cols = {c: np.asarray(steps[c], dtype=np.float64) for c in STEP_COLUMNS}
        settings = {**_settings(config), "dt": float(dt)}
        return cls(final_pose=tuple(float(c) for c in final_pose), outcome=outcome,
                   obstacles=np.asarray(obstacles, dtype=np.float64),
                   obstacle_sizes=np.asarray(obstacle_sizes, dtype=np.float64).reshape(-1),
                   reference_length=float(reference_length), **cols, **settings)

    @classmethod
    def from_record(cls, doc: dict[str, Any], source: str = "run record") -> RunData:
        """From a run record as read from its JSON; fields it lacks are ``None``. A field that
        is there but malformed (a column of another length, a pose of two numbers) is an
        ``InputFileError`` naming it."""
        steps = doc.get("steps") if isinstance(doc.get("steps"), dict) else {}
        cols: dict[str, Any] = {}
        n = None
        for c in STEP_COLUMNS:
            if c not in steps:
                continue
            arr = _floats(steps[c], f"steps.{c}", source)
            if arr.ndim != 1 or (n is not None and len(arr) != n):
                raise InputFileError(f"steps.{c} has {arr.size} values where steps.x has {n}", source=source)
            n = len(arr) if n is None else n
            cols[c] = arr
        final = doc.get("final_pose")
        if final is not None:
            final = tuple(_floats(final, "final_pose", source).tolist())
            if len(final) != 3:
                raise InputFileError("final_pose must be [x, y, theta]", source=source)
        track = doc.get("obstacles")
        if track is not None:
            track = _floats(track, "obstacles", source)
            if n is not None and track.size == 0 and len(track) == n + 1:
                track = track.reshape(n + 1, 0, 2)  # no moving obstacle: n + 1 empty lists
            if n is not None and (track.ndim != 3 or track.shape[0] != n + 1 or track.shape[2] != 2):
                raise InputFileError(f"obstacles must be {n + 1} lists of [x, y] centres", source=source)
        sizes = doc.get("obstacle_sizes")
        if sizes is not None:
            sizes = _floats(sizes, "obstacle_sizes", source).reshape(-1)
            if track is not None and track.ndim == 3 and len(sizes) != track.shape[1]:
                raise InputFileError(f"obstacle_sizes has {len(sizes)} sizes for {track.shape[1]} obstacles",
                                     source=source)
        config = doc.get("config") if isinstance(doc.get("config"), dict) else {}
        settings = _settings(config)
        ref = doc.get("global_length")
        outcome = doc.get("outcome")
        return cls(final_pose=final, obstacles=track, obstacle_sizes=sizes,
                   reference_length=float(ref) if _is_number(ref) else None,
                   outcome=outcome if isinstance(outcome, str) else None, **cols, **settings)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _floats(value, key: str, source: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputFileError(f"{key} is not a list of numbers", source=source) from None


def _settings(config: dict[str, Any]) -> dict[str, Any]:
    """The run settings the metrics read, from a resolved scenario as JSON (``None`` where absent)."""
    out: dict[str, Any] = {}
    for name in ("dt", "radius", "d_safe", "v_max", "moving_threshold"):
        v = _get(config, SOURCES[name].removeprefix("config."))
        out[name] = float(v) if _is_number(v) else None
    footprint = _get(config, "robot.footprint")
    if isinstance(footprint, list) and footprint and all(isinstance(p, list) and len(p) == 2 for p in footprint):
        # a polygon: the metrics that model the robot as a disc take its circumscribed one
        out["radius"] = max(math.hypot(float(p[0]), float(p[1])) for p in footprint)
    obstacles = config.get("obstacles")
    ok = isinstance(obstacles, list) and all(isinstance(o, dict) for o in obstacles)
    out["obstacle_discs"] = np.array([o.get("shape") == "disc" for o in obstacles], bool) if ok else None
    goal = config.get("goal")
    ok = isinstance(goal, (list, tuple)) and len(goal) == 2 and all(_is_number(c) for c in goal)
    out["target"] = (float(goal[0]), float(goal[1])) if ok else None
    return out


RUN_FIELDS = tuple(f.name for f in fields(RunData))
