"""``pairs``: a start and a goal drawn on the scenario's own map (``map.file``).

Both are cell centres where the robot fits with ``clearance_margin`` to spare (the clearance
field: at least the inscribed radius plus the margin), ``min_distance``..``max_distance`` apart
in a straight line, and joined by a path A* finds for the robot (its configuration space). The
map itself is not changed.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..errors import ConfigError, EadfaError
from ..types import Grid
from . import Scene


class Params(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    min_distance: float = Field(5.0, ge=0.0, description="m, straight line from start to goal, at least")
    max_distance: float = Field(25.0, gt=0.0, description="m, straight line from start to goal, at most")
    clearance_margin: float = Field(0.1, ge=0.0, description="m, clearance beyond the inscribed radius at start and goal")
    tries: int = Field(200, ge=1, le=100_000, description="draws before giving up")


def generate(scn, p: Params, seed: int, grid: Grid | None = None) -> Scene:
    from ..footprint import footprint_of
    from ..global_planner import plan
    from ..maps import clearance_field

    if grid is None:
        raise ConfigError("the pairs generator places start and goal on map.file: set it", source="scene")
    if p.max_distance < p.min_distance:
        raise ConfigError(f"max_distance {p.max_distance} is below min_distance {p.min_distance}",
                          source="scene.params")
    field = clearance_field(grid)
    inscribed = footprint_of(scn.robot).inscribed
    rows, cols = np.nonzero(field >= inscribed + p.clearance_margin)
    if len(rows) < 2:
        raise ConfigError(f"no cell of {grid.source} has {inscribed + p.clearance_margin:g} m of clearance",
                          source="scene")
    xs, ys = grid.origin[0] + (cols + 0.5) * grid.res, grid.origin[1] + (rows + 0.5) * grid.res
    rng = np.random.default_rng(seed)
    for attempt in range(1, p.tries + 1):
        i = int(rng.integers(len(xs)))
        d = np.hypot(xs - xs[i], ys - ys[i])
        ok = np.nonzero((d >= p.min_distance) & (d <= p.max_distance))[0]
        if len(ok) == 0:
            continue
        j = int(ok[rng.integers(len(ok))])
        start, goal = (float(xs[i]), float(ys[i])), (float(xs[j]), float(ys[j]))
        try:
            result = plan(grid, start, goal, scn.global_planner, scn.robot, optimizers=["none"], field=field,
                          map_cfg=scn.map)
        except EadfaError:
            continue
        info = {"distance": math.hypot(goal[0] - start[0], goal[1] - start[1]), "draws": attempt,
                "reference_length": float(result.stages[0].stats.length)}
        return Scene(grid=grid, start=start, goal=goal, obstacles=[], info=info)
    raise ConfigError(f"no start/goal pair {p.min_distance:g}-{p.max_distance:g} m apart joined by a path for the "
                      f"robot in {p.tries} draws (seed {seed})", source="scene")
