"""``blocks``: a block world with moving squares timed against the robot's global path.

The map is ``size`` x ``size`` metres at ``resolution``, walled by its border (``border``).
Rectangular blocks ``block_min``..``block_max`` metres a side are dropped at random until they
cover ``density`` of the cells inside the border; a block is kept only when the robot's free
space (the cells where its inscribed disc fits, A*'s configuration space) stays one 4-connected
region. Start and goal are cell centres where the robot fits with ``clearance_margin`` to spare,
at least ``min_distance`` apart in a straight line.

Then ``obstacles_min``..``obstacles_max`` squares of side ``obstacle_size`` (or discs of that
diameter, as ``shapes`` says) are placed against the global path the robot will plan
(``movers.py``: crossers, oncoming shuttles, stoppers, random walkers; ``kinds`` says which,
taken in a shuffled cycle so that a scene with as many squares as kinds has one of each). Crossers and stoppers are timed from the path: the robot is expected at
arc length s at ``s / u + u / (2 a_v)`` with ``u = robot_speed`` (unset: ``robot_fraction`` of the
robot's ``v_max``). A square never touches a wall on its way and keeps ``clear_radius`` from start
and goal. The scene is kept when it is passable in principle: with every square that stands
still somewhere (a stopper parked, a square waiting to start) blocked there, and an oncoming
shuttle blocked in turn at every half cell of its lane, A* still finds a path for the robot on a
map refined to ``check_resolution`` (the squares blocked on the fine cells they overlap). A disc
lies inside the square of its diameter, so every check made for the square holds for it.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..errors import ConfigError, EadfaError
from ..types import Grid
from . import Scene

Kind = Literal["crosser", "oncoming", "stopper", "walker"]


class Params(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    size: float = Field(30.0, ge=5.0, le=200.0, description="m, the side of the square map")
    resolution: float = Field(1.0, ge=0.05, le=2.0, description="m per cell, the map's resolution")
    density: float = Field(0.15, ge=0.0, le=0.4, description="fraction, the share of the cells inside the border "
                                                              "the blocks cover")
    block_min: float = Field(1.0, gt=0.0, description="m, a block's shortest side")
    block_max: float = Field(4.0, gt=0.0, description="m, a block's longest side")
    border: bool = Field(True, description="a wall one cell thick round the map")
    min_distance: float = Field(20.0, ge=0.0, description="m, straight line from start to goal, at least")
    clearance_margin: float = Field(0.1, ge=0.0, description="m, clearance beyond the robot's inscribed radius at "
                                                             "start and goal")
    obstacles_min: int = Field(2, ge=0, le=50, description="moving squares per scene, at least")
    obstacles_max: int = Field(6, ge=0, le=50, description="moving squares per scene, at most")
    kinds: list[Kind] = Field(default_factory=lambda: ["crosser", "oncoming", "stopper", "walker"], min_length=1,
                              description="the kinds of moving square: crosser | oncoming | stopper | walker")
    obstacle_size: float = Field(0.8, gt=0.0, description="m, the side of a moving square (a disc: its diameter)")
    shapes: list[Literal["square", "disc"]] = Field(default_factory=lambda: ["square"], min_length=1,
                                                    description="the shapes of the moving obstacles, each drawn "
                                                                "from this list: square | disc (pedestrian-like)")
    speed_min: float = Field(0.2, gt=0.0, description="m/s, a moving square's lowest speed")
    speed_max: float = Field(0.5, gt=0.0, description="m/s, a moving square's highest speed")
    robot_speed: float | None = Field(None, gt=0.0, description="m/s, the cruise speed the squares are timed for "
                                                                "(unset: robot_fraction * robot.v_max)")
    robot_fraction: float = Field(0.7, gt=0.0, le=1.0, description="fraction of robot.v_max the squares are timed "
                                                                    "for when robot_speed is unset")
    meet_window: float = Field(2.0, ge=0.0, description="s, a crosser passes the meeting point within +-this of "
                                                        "the robot's expected arrival")
    stop_lead_min: float = Field(2.0, ge=0.0, description="s, a stopper parks on the path at least this long "
                                                          "before the robot is expected there")
    stop_lead_max: float = Field(6.0, ge=0.0, description="s, and at most this long")
    lane_max: float = Field(8.0, gt=0.0, description="m, the longest run a square makes to or along the path")
    walk_radius: float = Field(3.0, ge=0.0, description="m, a walker starts within this of the path")
    clear_radius: float = Field(2.0, ge=0.0, description="m, the squares' centres keep this far from start and goal")
    check_resolution: float = Field(0.25, ge=0.01, description="m, the finest cell of the passability check")
    attempts: int = Field(2000, ge=1, le=1_000_000, description="failed block drops before the map counts as full")
    tries: int = Field(50, ge=1, le=10_000, description="draws of a whole scene before giving up")


def one_region(free: np.ndarray) -> bool:
    """Are the True cells of ``free`` one 4-connected region (and at least one)?"""
    rows, cols = free.shape
    flat = free.ravel()
    cells = np.flatnonzero(flat)
    if len(cells) == 0:
        return False
    seen = np.zeros(flat.shape, bool)
    seen[cells[0]] = True
    queue = deque([int(cells[0])])
    count = 1
    while queue:
        i = queue.popleft()
        r, c = divmod(i, cols)
        for j, ok in ((i - cols, r > 0), (i + cols, r < rows - 1), (i - 1, c > 0), (i + 1, c < cols - 1)):
            if ok and flat[j] and not seen[j]:
                seen[j] = True
                count += 1
                queue.append(j)
    return count == len(cells)


def _robot_free(occ: np.ndarray, res: float, inscribed: float) -> np.ndarray:
    """Cells where the robot's inscribed disc fits (the lethal rule of ``costmap.py`` negated)."""
    from ..maps import clearance_field

    return (occ == 0) & (clearance_field(Grid(occ=occ, res=res)) >= inscribed)


def draw_map(p: Params, rng: np.random.Generator, inscribed: float) -> tuple[np.ndarray, int]:
    """(occ, blocks kept) of one block world."""
    n = int(round(p.size / p.resolution))
    occ = np.zeros((n, n), np.uint8)
    edge = 1 if p.border else 0
    if p.border:
        occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 1
    inner = (n - 2 * edge) ** 2
    lo = max(1, int(round(p.block_min / p.resolution)))
    hi = max(lo, int(round(p.block_max / p.resolution)))
    blocked, failed, kept = 0, 0, 0
    while blocked < p.density * inner and failed < p.attempts:
        w, h = (int(k) for k in rng.integers(lo, hi + 1, 2))
        if w > n - 2 * edge or h > n - 2 * edge:
            failed += 1
            continue
        c = int(rng.integers(edge, n - edge - w + 1))
        r = int(rng.integers(edge, n - edge - h + 1))
        new = int((occ[r:r + h, c:c + w] == 0).sum())
        if new == 0:
            failed += 1
            continue
        cand = occ.copy()
        cand[r:r + h, c:c + w] = 1
        if not one_region(_robot_free(cand, p.resolution, inscribed)):
            failed += 1
            continue
        occ, blocked, kept = cand, blocked + new, kept + 1
    return occ, kept


def _ends(grid: Grid, field: np.ndarray, p: Params, rng, inscribed: float):
    """A start and a goal where the robot fits with ``clearance_margin`` to spare, ``min_distance``
    apart (or None)."""
    rows, cols = np.nonzero(field >= inscribed + p.clearance_margin)
    if len(rows) < 2:
        return None
    xs, ys = (cols + 0.5) * grid.res + grid.origin[0], (rows + 0.5) * grid.res + grid.origin[1]
    i = int(rng.integers(len(xs)))
    far = np.nonzero(np.hypot(xs - xs[i], ys - ys[i]) >= p.min_distance)[0]
    if len(far) == 0:
        return None
    j = int(far[rng.integers(len(far))])
    return (float(xs[i]), float(ys[i])), (float(xs[j]), float(ys[j]))


def passable(scn, grid: Grid, start, goal, movers, check_resolution: float) -> bool:
    """Does A* find a path for the robot with every resting square blocked, and with each
    shuttle blocked in turn at every point of its lane (besides the resting ones)?"""
    from ..global_planner import plan
    from .lanes import blocked_with

    factor = max(1, int(math.ceil(grid.res / check_resolution - 1e-9)))
    half = {id(m): m.table["radius"] if "radius" in m.table else 0.5 * m.table["size"] for m in movers}
    resting = [(x, y, half[id(m)]) for m in movers for x, y in m.rests]
    cases = [resting] + [resting + [(x, y, half[id(m)])] for m in movers for x, y in m.passes]
    for squares in cases:
        try:
            plan(blocked_with(grid, squares, factor), start, goal, scn.global_planner, scn.robot,
                 optimizers=["none"], map_cfg=scn.map)
        except EadfaError:
            return False
    return True


def _movers(scn, grid: Grid, route, p: Params, rng, start, goal):
    """The scene's moving squares (``movers.Mover``), or None when one kind could not be placed."""
    from .movers import BUILDERS, Placement

    pl = Placement(grid=grid, route=route, p=p, spots=(start, goal))
    count = int(rng.integers(p.obstacles_min, p.obstacles_max + 1))
    order = [p.kinds[int(k)] for k in rng.permutation(len(p.kinds))]
    movers = []
    for j in range(count):
        kind = order[j % len(order)]
        for _ in range(30):
            m = BUILDERS[kind](pl, rng, f"{kind}-{j + 1}")
            if m is not None:
                shape = p.shapes[0] if len(p.shapes) == 1 else p.shapes[int(rng.integers(len(p.shapes)))]
                if shape == "disc":
                    # a disc of the square's diameter: it lies inside the square every check was made for
                    m.table = {**{k: v for k, v in m.table.items() if k != "size"}, "shape": "disc",
                               "radius": 0.5 * p.obstacle_size}
                movers.append(m)
                break
        else:
            return None
    return movers


def _check(p: Params) -> None:
    for lo, hi in (("block_min", "block_max"), ("obstacles_min", "obstacles_max"), ("speed_min", "speed_max"),
                   ("stop_lead_min", "stop_lead_max")):
        if getattr(p, hi) < getattr(p, lo):
            raise ConfigError(f"{hi} {getattr(p, hi)} is below {lo} {getattr(p, lo)}", source="scene.params")
    if p.min_distance > p.size * math.sqrt(2.0):
        raise ConfigError(f"min_distance {p.min_distance:g} m exceeds the map's diagonal", source="scene.params")


def generate(scn, p: Params, seed: int, grid: Grid | None = None) -> Scene:
    from ..footprint import footprint_of
    from ..global_planner import plan
    from ..maps import clearance_field
    from .lanes import Route

    _check(p)
    inscribed = footprint_of(scn.robot).inscribed
    speed = p.robot_speed if p.robot_speed is not None else p.robot_fraction * scn.robot.v_max
    rng = np.random.default_rng(seed)
    for attempt in range(1, p.tries + 1):
        occ, kept = draw_map(p, rng, inscribed)
        g = Grid(occ=occ, res=p.resolution, origin=(0.0, 0.0), source=f"<blocks scene {seed}>",
                 meta={"format": "generated", "scene": "blocks", "scene_seed": seed})
        field = clearance_field(g)
        ends = _ends(g, field, p, rng, inscribed)
        if ends is None:
            continue
        start, goal = ends
        try:
            result = plan(g, start, goal, scn.global_planner, scn.robot, field=field, map_cfg=scn.map)
        except EadfaError:
            continue
        route = Route(result.final.points, speed, scn.robot.a_v)
        movers = _movers(scn, g, route, p, rng, start, goal)
        if movers is None or not passable(scn, g, start, goal, movers, p.check_resolution):
            continue
        edge = 1 if p.border else 0
        inner = (occ.shape[0] - 2 * edge) ** 2
        kinds = [m.table["name"].rsplit("-", 1)[0] for m in movers]
        discs = sum(1 for m in movers if m.table.get("shape") == "disc")
        info = {"blocks": kept, "covered": float(occ[edge:occ.shape[0] - edge, edge:occ.shape[1] - edge].sum()) / inner,
                "obstacles": len(movers), "kinds": {k: kinds.count(k) for k in p.kinds if k in kinds}, "discs": discs,
                "draws": attempt, "reference_length": float(result.stages[0].stats.length),
                "path_length": float(result.final.stats.length), "timed_speed": speed}
        return Scene(grid=g, start=start, goal=goal, obstacles=[m.table for m in movers], info=info)
    raise ConfigError(f"no passable blocks scene for seed {seed} in {p.tries} draws (lower scene.params.density, "
                      "obstacles_max or obstacle_size)", source="scene")
