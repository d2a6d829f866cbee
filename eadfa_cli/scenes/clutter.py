"""``clutter``: a field of small round obstacles the robot crosses from one side to the other.

The map is ``width`` x ``height`` metres at ``resolution``, walled by its border. Round obstacles
of radius ``radius_min``..``radius_max`` are dropped at random into the band between two clear
strips ``margin`` wide, until they cover ``density`` of the band or ``attempts`` drops have
failed; each keeps ``2 * inscribed radius + gap_margin`` clear of every other one and of the
walls (measured on the cells it blocks), so every gap is just wider than the robot. The start
lies in the left strip and the goal in the right one, at random heights. The scene is kept
when A* finds a path for the robot (its configuration space), else the generator draws again.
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
    width: float = Field(12.0, gt=1.0, le=200.0, description="m, the map's width")
    height: float = Field(6.0, gt=1.0, le=200.0, description="m, the map's height")
    resolution: float = Field(0.05, ge=0.01, le=1.0, description="m per cell, the map's resolution")
    margin: float = Field(1.5, gt=0.0, description="m, the clear strips at the left and right ends")
    radius_min: float = Field(0.05, gt=0.0, description="m, the smallest obstacle radius")
    radius_max: float = Field(0.15, gt=0.0, description="m, the largest obstacle radius")
    density: float = Field(0.12, ge=0.0, le=0.5, description="fraction, the share of the band the obstacles cover")
    gap_margin: float = Field(0.2, ge=0.0, description="m, gaps are the robot's width plus this")
    attempts: int = Field(20000, ge=1, le=1_000_000, description="failed drops before the field is full")
    tries: int = Field(20, ge=1, le=1000, description="draws of a whole scene before giving up")


def _draw(p: Params, rng: np.random.Generator, gap: float):
    """(occ, discs, start, goal) of one draw."""
    cols, rows = int(round(p.width / p.resolution)), int(round(p.height / p.resolution))
    res = p.resolution
    # a disc blocks the cells whose centre it holds: those reach res/sqrt(2) beyond it, so the
    # spacing is checked on the disc grown by that much
    grow = res / math.sqrt(2.0)
    x0, x1 = p.margin, p.width - p.margin
    band = (x1 - x0) * p.height
    discs: list[tuple[float, float, float]] = []
    covered = 0.0
    failed = 0
    while covered < p.density * band and failed < p.attempts:
        r = float(rng.uniform(p.radius_min, p.radius_max))
        re = r + grow
        lo, hi = re + gap, p.height - re - gap
        if hi <= lo:
            failed += 1
            continue
        cx, cy = float(rng.uniform(x0 + re, x1 - re)), float(rng.uniform(lo, hi))
        if any(math.hypot(cx - ox, cy - oy) - re - orr - grow < gap for ox, oy, orr in discs):
            failed += 1
            continue
        discs.append((cx, cy, r))
        covered += math.pi * r * r
    occ = np.zeros((rows, cols), np.uint8)
    yy, xx = np.mgrid[0:rows, 0:cols]
    cx_cells, cy_cells = (xx + 0.5) * res, (yy + 0.5) * res
    for cx, cy, r in discs:
        c0, c1 = max(0, int((cx - r) / res) - 1), min(cols, int((cx + r) / res) + 2)
        r0, r1 = max(0, int((cy - r) / res) - 1), min(rows, int((cy + r) / res) + 2)
        inside = (cx_cells[r0:r1, c0:c1] - cx) ** 2 + (cy_cells[r0:r1, c0:c1] - cy) ** 2 <= r * r
        occ[r0:r1, c0:c1][inside] = 1
    edge = gap / 2 + 0.05
    start = (p.margin / 2, float(rng.uniform(edge, p.height - edge)))
    goal = (p.width - p.margin / 2, float(rng.uniform(edge, p.height - edge)))
    return occ, discs, start, goal


def generate(scn, p: Params, seed: int, grid: Grid | None = None) -> Scene:
    from ..footprint import footprint_of
    from ..global_planner import plan

    if p.radius_max < p.radius_min:
        raise ConfigError(f"radius_max {p.radius_max} is below radius_min {p.radius_min}", source="scene.params")
    inscribed = footprint_of(scn.robot).inscribed
    gap = 2.0 * inscribed + p.gap_margin
    if 2 * (gap / 2 + 0.05) >= p.height or p.margin < 2 * inscribed + 0.1:
        raise ConfigError(f"a {p.width:g} x {p.height:g} m field with {p.margin:g} m strips is too small for a robot "
                          f"of inscribed radius {inscribed:g} m", source="scene.params")
    rng = np.random.default_rng(seed)
    for attempt in range(1, p.tries + 1):
        occ, discs, start, goal = _draw(p, rng, gap)
        g = Grid(occ=occ, res=p.resolution, origin=(0.0, 0.0), source=f"<clutter scene {seed}>",
                 meta={"format": "generated", "scene": "clutter", "scene_seed": seed})
        try:
            result = plan(g, start, goal, scn.global_planner, scn.robot, optimizers=["none"], map_cfg=scn.map)
        except EadfaError:
            continue
        covered = sum(math.pi * r * r for _, _, r in discs) / ((p.width - 2 * p.margin) * p.height)
        info = {"obstacles": len(discs), "covered": covered, "gap": gap, "draws": attempt,
                "reference_length": float(result.stages[0].stats.length)}
        return Scene(grid=g, start=start, goal=goal, obstacles=[], info=info)
    raise ConfigError(f"no passable clutter scene for seed {seed} in {p.tries} draws (lower scene.params.density "
                      "or gap_margin)", source="scene")
