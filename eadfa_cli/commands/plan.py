"""Plan a global path: A* then the optimiser chain (default: the paper's three stages).

  eadfa plan paper-20x20-s1                         a bundled scenario, by name
  eadfa plan my-scenario.toml --plot path.png       a scenario file; draw every stage
  eadfa plan --map office.yaml --start 1,2 --goal 30,12 --set map.inflation_radius=0.4
  eadfa plan maze.map --scen maze.map.scen --limit 200 --json   check A* against Moving AI optima

Coordinates are metres in the world frame (x right, y up, the map's lower-left corner at
map.origin). Exit codes: 0 planned, 2 bad input, 3 no path (or a Moving AI mismatch).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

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
        help="Bundled scenario name (see `eadfa plan --list`), scenario file (.toml/.yaml/.json), "
             "or with --scen a Moving AI .map.", show_default=False)] = None,
    map_file: Annotated[str | None, typer.Option("--map", help="Map file (text grid, image, ROS .yaml, Moving AI .map).")] = None,
    robot: Annotated[str | None, typer.Option(help="A bundled robot model (see `eadfa robots`), applied over the "
                                                   "scenario's robot.")] = None,
    start: Annotated[str | None, typer.Option(help="Start X,Y in metres (world frame).")] = None,
    goal: Annotated[str | None, typer.Option(help="Target X,Y in metres (world frame).")] = None,
    optimizers: Annotated[str | None, typer.Option(help="Comma-separated chain of optimiser instances or plugins, "
                                                       "e.g. once,twice,thrice or los; 'none' = A* only.")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", help="Override any config key: dotted.key=value (repeatable).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object on stdout, nothing else.")] = False,
    plot: Annotated[str | None, typer.Option(help="Draw the map with every stage's path to this picture (.png, .svg, .pdf, .jpg).")] = None,
    scen: Annotated[str | None, typer.Option(help="Moving AI .scen: plan every problem, compare with its optimal lengths.")] = None,
    limit: Annotated[int | None, typer.Option(min=1, help="With --scen: only the first N problems.")] = None,
    list_: Annotated[bool, typer.Option("--list", help="List the bundled scenarios and exit.")] = False,
) -> int:
    """Plan a global path: A* then the optimiser chain (the paper's three stages by default)."""
    from ..bundled import bundled_scenarios
    from ..errors import ConfigError

    if list_:
        from ..loading import read_config_file

        for name, path in bundled_scenarios().items():
            desc = read_config_file(path).get("description", "")
            print(f"{name}\t{desc}")
        return 0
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
    import json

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
    from ..errors import ConfigError
    from ..global_planner import plan as run_planner
    from ..global_planner import plan_document, stage_rows

    for what in ("start", "goal"):
        if getattr(scn, what) is None:
            raise ConfigError(f"{what} is not set (give --{what} X,Y or a scenario that sets it)")
    chain = None
    if optimizers is not None:
        chain = [s.strip() for s in optimizers.split(",") if s.strip()]
        if not chain:
            raise ConfigError("empty optimiser chain (use 'none' for A* only)", source="--optimizers")
    result = run_planner(grid, scn.start, scn.goal, scn.global_planner, scn.robot, chain, map_cfg=scn.map)
    if plot is not None:
        from ..render.plot import plot_plan

        plot_plan(grid, result, plot, title=scn.name)
    if as_json:
        print(json.dumps(plan_document(result, scn, grid)))
        return 0
    rows = stage_rows(result)
    from rich.console import Console

    from ..render.tables import plan_table

    console = Console()
    console.print(plan_table(rows, title=f"{scn.name}: global path (d_th = {result.d_th:.3f} m, "
                                         f"{result.expansions} A* expansions)"))
    if plot:
        console.print(f"plot written to {plot}")
    return 0
