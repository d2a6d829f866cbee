"""Simulate a run: the global path, then the DWA local planner among moving obstacles.

Examples:

  # the bundled default scenario (paper-20x20-s1); --list names the others
  eadfa simulate

  # the traditional DWA baseline
  eadfa simulate paper-30x30-s2 --planner dwa

  # metrics as JSON, the run record, an animation and a plot
  eadfa simulate paper-30x30-s2 --json --out run.json --gif run.gif --plot run.png

  # your own map, start and goal
  eadfa simulate --map office.yaml --start 1,2 --goal 30,12 --set map.inflation_radius=0.4

  # choose the table's metrics
  eadfa simulate paper-30x30-s2 --metrics jerk_max,ttc_min,time_in_danger

Planners: ea-dfa (the paper's method, default), ea-dfa+ (ours: + predictive moving obstacles and a global replan after a deadlock), dwa (traditional). Exit codes: 0 reached, 3 not reached (deadlock, no progress, timeout, collision with --stop-on-collision), 2 bad input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..bundled import bundled_planners
from ..io import finite_json
from ._common import Quiet, Verbose, complete

DEFAULT_SCENARIO = "paper-20x20-s1"
#: the metric plugins' values the table shows after the SPEC §7 rows when --metrics is not given
TABLE_METRICS = ("path_efficiency", "spl", "time_score", "stalled_time", "jerk_mean", "curvature_mean",
                 "cusps", "oscillations", "clearance_dynamic_min", "ttc_min", "near_misses", "time_in_danger")


def simulate(
    scenario: Annotated[str | None, typer.Argument(
        metavar="SCENARIO", autocompletion=complete("scenarios"),
        help=f"Bundled scenario name (see --list) or scenario file (default: {DEFAULT_SCENARIO}).",
        show_default=False)] = None,
    planner: Annotated[str | None, typer.Option(metavar="NAME", autocompletion=complete("planners"),
                                                help=f"{' | '.join(bundled_planners())}: a preset of "
                                                     "configs/planners/ (default: the scenario's, else "
                                                     "ea-dfa).")] = None,
    map_file: Annotated[str | None, typer.Option("--map", metavar="FILE",
                                                 help="Run on this map (default robot and planner).")] = None,
    robot: Annotated[str | None, typer.Option(metavar="NAME", autocompletion=complete("robots"),
                                              help="A bundled robot model (see `eadfa robots`), applied over the "
                                                   "scenario's robot.")] = None,
    start: Annotated[str | None, typer.Option(metavar="X,Y", help="Start in metres.")] = None,
    goal: Annotated[str | None, typer.Option(metavar="X,Y", help="Target in metres.")] = None,
    seed: Annotated[int | None, typer.Option(min=0, metavar="N", help="Seed (recorded; drives obstacle jitter "
                                                                      "with --set sim.jitter=true).")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", metavar="KEY=VALUE",
                                                   help="Override any config key (repeatable).")] = None,
    stop_on_collision: Annotated[bool, typer.Option("--stop-on-collision", help="End the run at the first "
                                                                                "contact.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object of metrics on stdout, "
                                                         "nothing else.")] = False,
    out: Annotated[str | None, typer.Option(metavar="FILE", help="Save the full run record (JSON) for "
                                                                 "`eadfa render`.")] = None,
    gif: Annotated[str | None, typer.Option(metavar="FILE", help="Write an animation of the run: .gif, or .mp4 "
                                                                 "(needs imageio-ffmpeg).")] = None,
    plot: Annotated[str | None, typer.Option(metavar="FILE", help="Write a picture (.png, .svg, .pdf, .jpg): "
                                                                  "trajectory over the map + linear-velocity "
                                                                  "curve.")] = None,
    stride: Annotated[int, typer.Option(min=1, metavar="N", help="GIF: draw every N-th control step.")] = 5,
    fps: Annotated[float, typer.Option(min=0.5, max=60, metavar="FPS", help="GIF frames per second.")] = 10.0,
    metrics: Annotated[str | None, typer.Option("--metrics", metavar="A,B,..",
                                                help="The table shows these metrics, or 'all' "
                                                     "(`eadfa metrics --list` names them).")] = None,
    list_: Annotated[bool, typer.Option("--list", help="List the bundled scenarios and exit.")] = False,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> int:
    """Simulate a run: the global path, then the improved DWA among moving obstacles."""

    from ..bundled import unknown_planner
    from ..errors import ConfigError
    from ..io import check_output_path
    from ..world import load_world
    from ._common import info, is_quiet, prepare_kernels, print_list, scenario_source, set_verbosity, wrote
    from .plan import _point

    set_verbosity(quiet, verbose)
    if list_:
        return print_list("scenarios", as_json)
    for opt, val in (("--out", out), ("--gif", gif), ("--plot", plot)):
        if val is not None:
            check_output_path(val, opt)
    from ..render.formats import animation_format, plot_format

    if plot is not None:
        plot_format(plot, "--plot")
    if gif is not None:
        animation_format(gif, "--gif")
    if metrics is not None:
        from ..metrics.catalogue import parse_selection

        selected = parse_selection(metrics)
    from .robots import robot_override

    overrides = robot_override(robot) + list(set_ or [])
    if planner is not None:
        problem = unknown_planner(planner)
        if problem:
            raise ConfigError(problem, source="--planner")
        overrides.insert(0, f'planner="{planner}"')
    if stop_on_collision:
        overrides.append("sim.stop_on_collision=true")
    if seed is not None:
        overrides.append(f"sim.seed={seed}")
    extra = {}
    if map_file:
        extra["map"] = {"file": str(Path(map_file).resolve())}
        extra["name"] = Path(map_file).stem
    if start:
        extra["start"] = _point(start, "start")
    if goal:
        extra["goal"] = _point(goal, "goal")
    if scenario is None and not map_file:
        scenario = DEFAULT_SCENARIO
    scn, _raw, grid = load_world(scenario, overrides, extra)
    for what in ("start", "goal"):
        if getattr(scn, what) is None:
            raise ConfigError(f"{what} is not set (give --{what} X,Y or a scenario that sets it)")
    from ..config import config_hash
    from ..results import run_record, run_summary, with_arrays
    from ..sim import simulate as run_sim
    from ..warmup import units_for

    info(f"scenario {scn.name} ({scenario_source(_raw)}); planner {scn.planner}, robot "
         f"{scn.robot.model}, seed {scn.sim.seed}, config hash {config_hash(scn)}")
    prepare_kernels(units_for(scn, loop=True))
    run = run_sim(scn, grid)
    summary = run_summary(run, scn)
    record = None
    if out or gif or plot:
        record = run_record(run, scn, grid.source)
    if out:
        from ..io import atomic_write_text

        atomic_write_text(out, finite_json(record), "--out")
        wrote(out, "the run record")
    if plot or gif:
        drawn = with_arrays(record)
    if plot:
        from ..render.run import plot_run

        plot_run(drawn, grid, plot)
        wrote(plot, "trajectory and speed")
    if gif:
        from ..render.animation import write_animation

        write_animation(drawn, scn, grid, gif, stride=stride, fps=fps, progress=not (as_json or is_quiet()))
        wrote(gif, "the animation")
    if as_json:
        print(finite_json(summary))
    else:
        from rich.console import Console

        from ..metrics.catalogue import catalogue
        from ..render.tables import metric_label, metric_text, run_table

        cat = catalogue()
        flat = {**summary, **{f"collisions.{k}": v for k, v in summary["collisions"].items()}}
        names = selected if metrics is not None else [n for n in TABLE_METRICS if n in cat]
        rows = [(metric_label(n, cat[n].unit), metric_text(flat.get(n))) for n in names]
        Console().print(run_table(summary, rows, only=metrics is not None))
    return 0 if summary["outcome"] == "reached" else 3
