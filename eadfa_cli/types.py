"""Frozen result types shared by the planner, the CLI and the renderers.

Frames (SPEC §1): x right, y up, metres. ``Grid.occ[row, col]`` with row 0 at the *bottom*.
Cell (col, row) covers ``origin + [col*res, (col+1)*res) x [row*res, (row+1)*res)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Grid:
    """An occupancy grid. ``occ`` is uint8 (1 = blocked), shape (rows, cols), row 0 at the bottom."""

    occ: np.ndarray
    res: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    source: str = "<memory>"
    meta: dict[str, Any] = field(default_factory=dict)
    #: cells the map marks unknown (a ROS map's cells between its thresholds), for drawing; they
    #: are blocked in ``occ`` when ``map.unknown_as_blocked``
    unknown: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, int]:
        return self.occ.shape  # (rows, cols)

    @property
    def width_m(self) -> float:
        return self.occ.shape[1] * self.res

    @property
    def height_m(self) -> float:
        return self.occ.shape[0] * self.res

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """(col, row) of the cell holding world point (x, y); may lie outside the grid."""
        return (int(np.floor((x - self.origin[0]) / self.res)), int(np.floor((y - self.origin[1]) / self.res)))

    def cell_centre(self, col: int, row: int) -> tuple[float, float]:
        return (self.origin[0] + (col + 0.5) * self.res, self.origin[1] + (row + 0.5) * self.res)

    def inside(self, col: int, row: int) -> bool:
        return 0 <= row < self.occ.shape[0] and 0 <= col < self.occ.shape[1]

    def blocked(self, col: int, row: int) -> bool:
        """Outside the map counts as blocked (SPEC §1)."""
        return not self.inside(col, row) or bool(self.occ[row, col])


@dataclass(frozen=True)
class PathStats:
    """SPEC §7 global-path metrics."""

    length: float  # m
    transition_points: int  # intermediate points (Start and Target excluded)
    turning_deg: float  # sum of |heading change| at the intermediate points, degrees
    min_clearance: float  # m, to obstacle squares / the map border
    time_s: float  # compute time of this stage alone


@dataclass(frozen=True)
class Stage:
    name: str  # "A*" or the optimiser instance name
    plugin: str  # "astar" or the plugin name
    points: np.ndarray  # (n, 2) world coordinates, Start and Target included
    stats: PathStats


@dataclass(frozen=True)
class PlanResult:
    start: tuple[float, float]
    goal: tuple[float, float]
    stages: tuple[Stage, ...]
    d_th: float  # clearance threshold the optimisers kept, m
    expansions: int  # A* node expansions
    costmap: Any = None  # the configuration space A* planned in (costmap.Costmap)
    footprint: Any = None  # the robot's footprint.Footprint

    @property
    def final(self) -> Stage:
        return self.stages[-1]
