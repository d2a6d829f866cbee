"""The map as the global planner sees it: the robot's configuration space (SPEC §2).

A cell is **lethal** when it is blocked or its centre lies closer than the robot's inscribed
radius to an obstacle square (or the border): no orientation of the robot fits there. Beyond
that radius and out to ``map.inflation_radius`` a cell carries a traversal **cost** that decays
with its distance d (Nav2's inflation layer): ``exp(-cost_scaling_factor * (d - inscribed))``,
1 at the inscribed radius; A* pays ``cost_weight`` times it on top of a move's length, so paths
keep clear where there is room and still use gaps the footprint fits through.

This is a planning model only: gaps, contacts and clearances are always measured between the
true footprint and the true map.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .types import Grid


@dataclass(frozen=True)
class Costmap:
    lethal: np.ndarray  # uint8 (rows, cols), 1 = no robot origin may be there
    cost: np.ndarray | None  # float64 (rows, cols): cost_weight * the decaying cost, or None (no cost layer)
    inscribed: float  # m
    inflation_radius: float  # m (0: no cost layer)
    cost_scaling_factor: float  # 1/m
    cost_weight: float

    def describe(self) -> dict:
        return {"inscribed_radius": self.inscribed, "inflation_radius": self.inflation_radius,
                "cost_scaling_factor": self.cost_scaling_factor, "cost_weight": self.cost_weight,
                "lethal_cells": int(self.lethal.sum()),
                "cost_cells": int((self.cost > 0).sum()) if self.cost is not None else 0}


def configuration_space(grid: Grid, field: np.ndarray, inscribed: float, inflation_radius: float = 0.0,
                        cost_scaling_factor: float = 3.0, cost_weight: float = 0.0) -> Costmap:
    """The costmap of ``grid`` for a robot of ``inscribed`` radius (``field``: the grid's
    clearance field, ``maps.clearance_field``)."""
    lethal = ((grid.occ != 0) | (field < inscribed)).astype(np.uint8)
    cost = None
    if inflation_radius > inscribed and cost_weight > 0:
        band = (field >= inscribed) & (field < inflation_radius)
        cost = np.where(band, cost_weight * np.exp(-cost_scaling_factor * (field - inscribed)), 0.0)
        cost = np.ascontiguousarray(cost, dtype=np.float64)
    return Costmap(lethal, cost, float(inscribed), float(inflation_radius), float(cost_scaling_factor),
                   float(cost_weight))


def fits(grid: Grid, point, inscribed: float) -> float:
    """The exact clearance of ``point`` (m): the robot's inscribed disc fits there when it is
    at least ``inscribed``."""
    from .kernels.geometry import point_clearance

    return float(point_clearance(grid.occ, grid.res, grid.origin[0], grid.origin[1], float(point[0]),
                                 float(point[1]), inscribed + 1.0))

