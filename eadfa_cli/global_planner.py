"""A* -> chain of optimiser plugins -> PlanResult (SPEC §2-3, §7), and its table rows and JSON document."""

from __future__ import annotations

import difflib
import math
import time
from dataclasses import dataclass

import numpy as np
from pydantic import ValidationError

from . import __version__, registry
from .config import GlobalPlannerConfig, MapConfig, RobotConfig, Scenario, config_hash
from .costmap import Costmap, configuration_space
from .errors import ConfigError, GoalInvalid, NoPathFound, PluginError, StartInvalid
from .loading import load_scenario
from .plugin_api import GlobalOptimizer, OptimiseContext
from .types import Grid, PathStats, PlanResult, Stage


@dataclass(frozen=True)
class ChainLink:
    name: str  # instance name shown in tables
    plugin: str
    optimizer: GlobalOptimizer


def build_chain(cfg: GlobalPlannerConfig, names: list[str] | None = None) -> list[ChainLink]:
    """Instances by name (``cfg.instances``), or plugin names with default parameters."""
    names = cfg.optimizers if names is None else names
    if names == ["none"] and "none" not in cfg.instances:
        return []
    chain = []
    for name in names:
        inst = cfg.instances.get(name)
        plugin = inst.plugin if inst else name
        if inst is None and plugin not in registry.available("optimizer")["optimizer"]:
            choices = list(cfg.instances) + list(registry.available("optimizer")["optimizer"])
            close = difflib.get_close_matches(name, choices, n=3, cutoff=0.5)
            hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
            raise PluginError(f"unknown optimizer {name!r}{hint} (instances: {', '.join(cfg.instances)}; "
                              f"plugins: {', '.join(registry.available('optimizer')['optimizer'])})")
        try:
            cls = registry.get("optimizer", plugin)
        except PluginError as exc:
            raise PluginError(str(exc), source=f"global_planner.instances.{name}.plugin") from None
        try:
            params = cls.Params.model_validate(inst.params if inst else {})
        except ValidationError as exc:
            e = exc.errors()[0]
            key = ".".join(str(p) for p in e["loc"])
            got = f" (got {e['input']!r})" if "input" in e and not isinstance(e["input"], dict) else ""
            raise ConfigError(f"global_planner.instances.{name}.params.{key}: {e['msg']}{got}") from None
        chain.append(ChainLink(name, plugin, cls(params)))
    return chain


def check_endpoint(grid: Grid, point, what: str) -> tuple[int, int]:
    err = StartInvalid if what == "start" else GoalInvalid
    x, y = float(point[0]), float(point[1])
    c, r = grid.world_to_cell(x, y)
    ox, oy = grid.origin
    if not grid.inside(c, r):
        raise err(f"{what} ({x:g}, {y:g}) is outside the map "
                  f"(x {ox:g}..{ox + grid.width_m:g} m, y {oy:g}..{oy + grid.height_m:g} m)")
    if grid.occ[r, c]:
        raise err(f"{what} ({x:g}, {y:g}) lies in blocked cell (col {c}, row {r})")
    return c, r


def check_fit(grid: Grid, point, what: str, inscribed: float) -> None:
    """The robot's inscribed disc must fit at ``point`` (the exact clearance, SPEC §1)."""
    from .costmap import fits

    clearance = fits(grid, point, inscribed)
    if clearance < inscribed:
        err = StartInvalid if what == "start" else GoalInvalid
        raise err(f"the robot (inscribed radius {inscribed:g} m) does not fit at {what} "
                  f"({float(point[0]):g}, {float(point[1]):g}): the nearest obstacle is {clearance:.3g} m away")


def path_stats(points: np.ndarray, grid: Grid, field: np.ndarray, time_s: float) -> PathStats:
    from .kernels.geometry import path_min_clearance
    from .kernels.path_stats import path_shape

    pts = np.ascontiguousarray(points, dtype=np.float64)
    seg = np.diff(pts, axis=0)
    length = float(np.hypot(seg[:, 0], seg[:, 1]).sum()) if len(pts) > 1 else 0.0
    turning, cap = path_shape(pts, field, float(grid.res), float(grid.origin[0]), float(grid.origin[1]))
    # exact minimum, with the band capped by the clearance of the best-placed vertex
    cap = (0.0 if cap == math.inf else cap) + 1e-9
    clearance = float(path_min_clearance(grid.occ, grid.res, grid.origin[0], grid.origin[1], pts, cap))
    return PathStats(length=length, transition_points=max(len(points) - 2, 0),
                     turning_deg=math.degrees(turning), min_clearance=clearance, time_s=time_s)


def warm_kernels(chain: list[ChainLink] = ()) -> None:
    """Load the cached machine code (or compile it) of the planning kernels and those ``chain``'s
    optimisers declare, once per process, before anything is timed, so stage times are warm
    compute times (``warmup.py``)."""
    from .warmup import PLAN, chain_units, ensure

    ensure(PLAN + chain_units(chain))


def astar_points(grid: Grid, start, goal, costmap: Costmap | None = None) -> tuple[np.ndarray, int, float]:
    """Cell-centre polyline from A*, with Start and Target as given. Returns (points, expansions, s).

    With a ``costmap`` A* plans in the robot's configuration space: its lethal cells are
    impassable (but for the start's and the goal's own cells, where the robot fits: checked
    first) and its costs are paid on top of a move's length."""
    from .kernels.astar import astar_grid

    sc, sr = check_endpoint(grid, start, "start")
    gc, gr = check_endpoint(grid, goal, "goal")
    cols = grid.occ.shape[1]
    occ, cost = grid.occ, None
    if costmap is not None:
        check_fit(grid, start, "start", costmap.inscribed)
        check_fit(grid, goal, "goal", costmap.inscribed)
        occ = costmap.lethal
        if occ[sr, sc] or occ[gr, gc]:  # the robot fits at the point, though not at its cell's centre
            occ = occ.copy()
            occ[sr, sc] = occ[gr, gc] = 0
        cost = costmap.cost
    warm_kernels()
    t0 = time.perf_counter()
    cells, _cost, expansions = astar_grid(occ, sr * cols + sc, gr * cols + gc, cost=cost)
    elapsed = time.perf_counter() - t0
    if len(cells) == 0:
        raise NoPathFound(f"no path from ({start[0]:g}, {start[1]:g}) to ({goal[0]:g}, {goal[1]:g}) "
                          f"({expansions} cells reachable)")
    rows_, cols_ = np.divmod(cells, cols)
    pts = np.column_stack([grid.origin[0] + (cols_ + 0.5) * grid.res, grid.origin[1] + (rows_ + 0.5) * grid.res])
    pts[0] = start
    pts[-1] = goal
    if len(pts) == 1:  # start and goal in one cell
        pts = np.array([start, goal], dtype=np.float64)
    return pts, int(expansions), elapsed


def plan(grid: Grid, start, goal, cfg: GlobalPlannerConfig | None = None, robot: RobotConfig | None = None,
         optimizers: list[str] | None = None, field: np.ndarray | None = None,
         map_cfg: MapConfig | None = None) -> PlanResult:
    """Plan Start -> Target (world coordinates, m): A* in the robot's configuration space
    (``costmap.py``: cells within its inscribed radius of an obstacle are lethal; ``map_cfg``'s
    ``inflation_radius`` and ``cost_scaling_factor`` add the cost layer), then each optimiser of
    the chain, every stage timed. ``cfg``/``robot`` left out: those of ``configs/default.toml``.
    ``optimizers`` replaces ``cfg.optimizers`` (instance or plugin names); ``field``: the grid's
    clearance field, if already computed."""
    from .footprint import footprint_of
    from .maps import clearance_field

    if cfg is None or robot is None:
        defaults = load_scenario()[0]
        cfg = defaults.global_planner if cfg is None else cfg
        robot = defaults.robot if robot is None else robot
    chain = build_chain(cfg, optimizers)
    warm_kernels(chain)
    start = (float(start[0]), float(start[1]))
    goal = (float(goal[0]), float(goal[1]))
    if field is None:
        field = clearance_field(grid)
    footprint = footprint_of(robot)
    costmap = configuration_space(grid, field, footprint.inscribed,
                                  map_cfg.inflation_radius if map_cfg is not None else 0.0,
                                  map_cfg.cost_scaling_factor if map_cfg is not None else 3.0, cfg.cost_weight)
    pts, expansions, t_astar = astar_points(grid, start, goal, costmap)
    a_stats = None  # the A* path's statistics, needed first only by the "min" d_th rule
    if cfg.threshold == "d_safe":
        d_th = robot.safety_distance
    else:
        a_stats = path_stats(pts, grid, field, t_astar)
        d_th = min(robot.safety_distance, a_stats.min_clearance)
    ctx = OptimiseContext(grid=grid, field=field, d_th=d_th)
    # the chain runs right after the search and back to back, all statistics after it: each
    # stage's time is its own work, with nothing else between the kernels
    a_pts = pts
    done = []
    for link in chain:
        t0 = time.perf_counter()
        out = link.optimizer.optimise(pts, ctx)
        elapsed = time.perf_counter() - t0
        out = np.ascontiguousarray(out, dtype=np.float64)
        if out.ndim != 2 or out.shape[1] != 2 or len(out) < 2:
            raise PluginError(f"optimizer {link.name!r} returned an array of shape {out.shape}, expected (n>=2, 2)")
        pts = out
        done.append((link, pts, elapsed))
    if a_stats is None:
        a_stats = path_stats(a_pts, grid, field, t_astar)
    stages = [Stage("A*", "astar", a_pts, a_stats)]
    for link, pts, elapsed in done:
        stages.append(Stage(link.name, link.plugin, pts, path_stats(pts, grid, field, elapsed)))
    return PlanResult(start=start, goal=goal, stages=tuple(stages), d_th=d_th, expansions=expansions,
                      costmap=costmap, footprint=footprint)


def stage_rows(result: PlanResult) -> list[dict]:
    """One row per stage (SPEC §7 global-path metrics), with its length change from the A* path in %."""
    base = result.stages[0].stats.length
    rows = []
    for st in result.stages:
        s = st.stats
        rows.append({
            "name": st.name,
            "plugin": st.plugin,
            "length": s.length,
            "change_pct": 100.0 * (s.length - base) / base if base > 0 else 0.0,
            "transition_points": s.transition_points,
            "turning_deg": s.turning_deg,
            "min_clearance": s.min_clearance,
            "time_s": s.time_s,
        })
    return rows


def plan_document(result: PlanResult, scn: Scenario, grid: Grid) -> dict:
    """The one-object JSON of ``eadfa plan --json``: the map, every stage's row, the final path and
    the resolved config with its hash."""
    return {
        "version": __version__,
        "config_hash": config_hash(scn),
        "scenario": scn.name,
        "map": {"file": grid.source, "cols": grid.shape[1], "rows": grid.shape[0], "resolution": grid.res,
                "origin": list(grid.origin), **{k: v for k, v in grid.meta.items() if k != "image"}},
        "robot": {"model": scn.robot.model, "footprint": result.footprint.as_dict() if result.footprint else None},
        "costmap": result.costmap.describe() if result.costmap else None,
        "start": list(result.start),
        "goal": list(result.goal),
        "d_th": result.d_th,
        "expansions": result.expansions,
        "stages": stage_rows(result),
        "path": result.final.points.tolist(),
        "config": scn.model_dump(mode="json"),
    }
