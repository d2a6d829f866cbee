"""Plan a global path: A* then the optimiser chain (default: the paper's three stages).

Examples:

  # a bundled scenario, by name (eadfa plan --list names them)
  eadfa plan paper-20x20-s1

  # a scenario file; draw every stage
  eadfa plan my-scenario.toml --plot path.png

  # your own map, start and goal
  eadfa plan --map office.yaml --start 1,2 --goal 30,12 --set map.inflation_radius=0.4

  # check A* against Moving AI's optimal lengths
  eadfa plan maze.map --scen maze.map.scen --limit 200 --json

Coordinates are metres in the world frame (x right, y up, the map's lower-left corner at map.origin). With --json, stdout holds one JSON object, also when no path exists (its "outcome" says "no_path"). Exit codes: 0 planned, 2 bad input, 3 no path (or a Moving AI mismatch).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..io import finite_json
from ._common import Quiet, Verbose, complete

_MAP_SUFFIXES = {".map", ".png", ".pgm", ".bmp", ".gif", ".jpg", ".jpeg", ".txt"}


def _point(text: str | None, what: str):
    if text is None:
        return None
    from ..errors import ConfigError

    parts = text.replace(" ", "").split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise ConfigError(f"expected X,Y in metres, got {text!r}", source=f"--{what}") from None
    import math

    if not (math.isfinite(x) and math.isfinite(y)):
        raise ConfigError(f"coordinates must be finite, got {text!r}", source=f"--{what}")
    return [x, y]


def plan(
    scenario: Annotated[str | None, typer.Argument(
        metavar="SCENARIO", autocompletion=complete("scenarios"),
        help="Bundled scenario name (see --list), scenario file (.toml/.yaml/.json), "
             "or with --scen a Moving AI .map.", show_default=False)] = None,
    map_file: Annotated[str | None, typer.Option("--map", metavar="FILE",
                                                 help="Map file (text grid, image, ROS .yaml, Moving AI .map).")] = None,
    robot: Annotated[str | None, typer.Option(metavar="NAME", autocompletion=complete("robots"),
                                              help="A bundled robot model (see `eadfa robots`), applied over the "
                                                   "scenario's robot.")] = None,
    start: Annotated[str | None, typer.Option(metavar="X,Y", help="Start in metres (world frame).")] = None,
    goal: Annotated[str | None, typer.Option(metavar="X,Y", help="Target in metres (world frame).")] = None,
    optimizers: Annotated[str | None, typer.Option(metavar="A,B,..", help="Chain of optimiser instances or "
                                                                         "plugins, e.g. once,twice,thrice or "
                                                                         "line-of-sight; 'none' = A* only.")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", metavar="KEY=VALUE",
                                                   help="Override any config key (repeatable).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object on stdout, nothing else.")] = False,
    plot: Annotated[str | None, typer.Option(metavar="FILE", help="Draw the map with every stage's path to this "
                                                                  "picture (.png, .svg, .pdf, .jpg).")] = None,
    scen: Annotated[str | None, typer.Option(metavar="FILE", help="Moving AI .scen: plan every problem, compare "
                                                                  "with its optimal lengths.")] = None,
    limit: Annotated[int | None, typer.Option(min=1, metavar="N", help="With --scen: only the first N problems.")] = None,
    list_: Annotated[bool, typer.Option("--list", help="List the bundled scenarios and exit.")] = False,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> int:
    """Plan a global path: A* then the optimiser chain (the paper's three stages by default)."""
    from ..errors import ConfigError
    from ._common import print_list, set_verbosity

    set_verbosity(quiet, verbose)
    if list_:
        return print_list("scenarios", as_json)
    if scenario and scen is None and map_file is None and Path(scenario).suffix.lower() in _MAP_SUFFIXES \
            and not scenario.endswith((".toml", ".yaml", ".yml", ".json")):
        map_file, scenario = scenario, None
    if scen is not None:
        if map_file is None and scenario is None:
            raise ConfigError("--scen needs the Moving AI .map it belongs to (eadfa plan MAP.map --scen MAP.map.scen)")
        from ._scen import run_scen

        return run_scen(Path(map_file or scenario), Path(scen), limit, as_json, set_ or [])
    if limit is not None:
        raise ConfigError("--limit only applies with --scen", source="--limit")
    from .robots import robot_override

    return _run_plan(scenario, map_file, _point(start, "start"), _point(goal, "goal"), optimizers,
                     robot_override(robot) + list(set_ or []), as_json, plot)


def _run_plan(scenario, map_file, start, goal, optimizers, overrides, as_json, plot) -> int:

    from ..io import check_output_path
    from ..world import load_world

    extra = {}
    if map_file:
        extra["map"] = {"file": str(Path(map_file).resolve())}
        if not scenario:
            extra["name"] = Path(map_file).stem
    if start:
        extra["start"] = start
    if goal:
        extra["goal"] = goal
    if plot is not None:
        from ..render.formats import plot_format

        check_output_path(plot, "--plot")
        plot_format(plot, "--plot")
    scn, _raw, grid = load_world(scenario, overrides, extra)
    from ..errors import ConfigError, NoPathFound
    from ..global_planner import build_chain, plan_document, stage_rows
    from ..global_planner import plan as run_planner
    from ..warmup import PLAN, chain_units
    from ._common import info, prepare_kernels, scenario_source, wrote

    for what in ("start", "goal"):
        if getattr(scn, what) is None:
            raise ConfigError(f"{what} is not set (give --{what} X,Y or a scenario that sets it)")
    chain = None
    if optimizers is not None:
        chain = [s.strip() for s in optimizers.split(",") if s.strip()]
        if not chain:
            raise ConfigError("empty optimiser chain (use 'none' for A* only)", source="--optimizers")
    info(f"scenario {scn.name} ({scenario_source(_raw)}); map {grid.source}, "
         f"{grid.shape[1]}x{grid.shape[0]} cells of {grid.res:g} m; robot {scn.robot.model}")
    prepare_kernels(PLAN + chain_units(build_chain(scn.global_planner, chain)))
    try:
        result = run_planner(grid, scn.start, scn.goal, scn.global_planner, scn.robot, chain, map_cfg=scn.map)
    except NoPathFound as exc:
        if as_json:  # the failure as a result too: scripts read stdout, the exit code stays 3
            print(finite_json(failure_document(scn, grid, "no_path", str(exc))))
        raise
    if plot is not None:
        from ..render.plot import plot_plan

        plot_plan(grid, result, plot, title=scn.name)
        wrote(plot, "the map with every stage's path")
    if as_json:
        print(finite_json({**plan_document(result, scn, grid), "outcome": "planned"}))
        return 0
    rows = stage_rows(result)
    from rich.console import Console

    from ..render.tables import plan_table

    Console().print(plan_table(rows, title=f"{scn.name}: global path (d_th = {result.d_th:.3f} m, "
                                           f"{result.expansions} A* expansions)"))
    return 0


def failure_document(scn, grid, outcome: str, error: str) -> dict:
    """The JSON of ``plan --json`` when planning fails: what was asked, the outcome, the error."""
    from .. import __version__
    from ..config import config_hash

    return {"version": __version__, "config_hash": config_hash(scn), "scenario": scn.name,
            "map": {"file": grid.source, "cols": grid.shape[1], "rows": grid.shape[0], "resolution": grid.res,
                    "origin": list(grid.origin)},
            "start": list(scn.start), "goal": list(scn.goal), "outcome": outcome, "error": error,
            "stages": [], "path": None, "config": scn.model_dump(mode="json")}
