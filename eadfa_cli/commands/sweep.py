"""Run a parameter sweep: every cell (scenario x planner x grid) x its seeded runs.

Examples:

  # a bundled sweep (--list names them)
  eadfa sweep table5-strategies --jobs 2 --out out/t5

  # a sweep file of your own, its cells as CSV
  eadfa sweep my-sweep.toml --runs 5 --format csv > cells.csv

  # continue a killed sweep
  eadfa sweep table4-saturation --out out/t4 --resume

  # a bundled sweep with a key of its runs changed
  eadfa sweep blocks --set local_planner.predictor=truth --out out/blocks-truth

  # the same runs on a Dask cluster
  eadfa sweep compare --dask tcp://scheduler:8786

  # other metrics in the table, and the report
  eadfa sweep compare --metrics jerk_mean,ttc_min,time_in_danger --report

Finished runs stream to OUT/runs.jsonl (one JSON line each, readable by pandas or duckdb). The aggregated table (mean and 95 % CI per metric; success and collision-free rates) goes to stdout, as wide as the terminal: a table too wide comes in parts, each with the cells' keys; a statistic that is undefined (the CI of one run) shows n/a. --metrics chooses its columns (`eadfa metrics --list` names every metric). Exit codes: 0 done, 2 bad input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..io import finite_json
from ._common import Quiet, Verbose, complete

FORMATS = ("table", "csv", "json", "markdown", "latex")
#: the files a sweep writes in its --out folder (and those of --report): checked before the first run
OUT_FILES = ("runs.jsonl", "sweep.json", "cells.json")
REPORT_FILES = ("report.md", "verdicts.json")


def _set_items(items: list[str], sw) -> dict:
    """``--set`` items as [base] entries (validated with every cell, as the file's own are)."""
    from ..errors import ConfigError
    from ..loading import parse_override

    out = {}
    for item in items:
        parts, value = parse_override(item)
        key = ".".join(parts)
        if key == "planner":
            raise ConfigError("the planners are the sweep file's 'planners' list", source="--set")
        if key in sw.grid or key in sw.zip:
            table = "grid" if key in sw.grid else "zip"
            raise ConfigError(f"{key} is swept by the file's [{table}]: --set cannot fix it", source="--set")
        out[key] = value
    return out


def sweep(
    sweep_ref: Annotated[str | None, typer.Argument(metavar="SWEEP", autocompletion=complete("sweeps"),
                                                    help="Bundled sweep name (see --list) or sweep file (.toml).",
                                                    show_default=False)] = None,
    runs: Annotated[int | None, typer.Option(min=1, metavar="N", help="Runs per cell (overrides the file's).")] = None,
    robot: Annotated[str | None, typer.Option(metavar="NAME", autocompletion=complete("robots"),
                                              help="A bundled robot model (see `eadfa robots`) for every "
                                                   "run.")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", metavar="KEY=VALUE",
                                                   help="Set a config key for every run, over the file's base "
                                                        "table (repeatable; not a key its grid or zip tables "
                                                        "sweep, nor planner).")] = None,
    jobs: Annotated[int | None, typer.Option(min=1, metavar="N", help="Local worker processes (default: all "
                                                                      "cores).")] = None,
    out: Annotated[str | None, typer.Option(metavar="DIR", help="Output folder (default: out/sweeps/NAME).")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue OUT/runs.jsonl: run only what is "
                                                          "missing (and the runs that ended in an "
                                                          "error).")] = False,
    force: Annotated[bool, typer.Option("--force", help="With --resume: continue even though the sweep's "
                                                        "configuration (or a cell's) changed since its "
                                                        "runs.")] = False,
    dask: Annotated[str | None, typer.Option(metavar="ADDRESS", help="A Dask distributed scheduler to run "
                                                                     "on (tcp://HOST:PORT).")] = None,
    dask_timeout: Annotated[float, typer.Option("--dask-timeout", min=0.1, max=3600, metavar="S",
                                                help="Give up connecting to --dask after this many "
                                                     "seconds (exit 2).")] = 10.0,
    fmt: Annotated[str, typer.Option("--format", metavar="FORMAT", help="table | csv | json | markdown | "
                                                                        "latex (stdout).")] = "table",
    report: Annotated[bool, typer.Option("--report", help="Also write OUT/report.md (see `eadfa report`).")] = False,
    metrics: Annotated[str | None, typer.Option("--metrics", metavar="A,B,..",
                                                help="Table columns (and the report's metrics table), or "
                                                     "'all' (mean, 95 % CI).")] = None,
    list_: Annotated[bool, typer.Option("--list", help="List the bundled sweeps and exit.")] = False,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> int:
    """Run a parameter sweep (cells x seeded runs), streaming every run to OUT/runs.jsonl."""
    import os

    from ..errors import ConfigError
    from ..sweep import aggregate, check_sweep_size, load_sweep, run_sweep
    from ..sweepguard import validate_sweep
    from ._common import info, prepare_kernels, print_list, set_verbosity, wrote

    set_verbosity(quiet, verbose)
    if list_:
        return print_list("sweeps", fmt == "json")
    if sweep_ref is None:
        raise ConfigError("give a sweep: a bundled name (eadfa sweep --list) or a sweep file (.toml)")
    if fmt not in FORMATS:
        raise ConfigError(f"unknown format {fmt!r} (one of {', '.join(FORMATS)})", source="--format")
    from .robots import robot_override

    selected = None
    if metrics is not None:
        from ..metrics.catalogue import parse_selection
        from ..sweep import aggregated_metrics

        selected = parse_selection(metrics, allowed=aggregated_metrics())
    sw = load_sweep(sweep_ref)
    if runs is not None:
        sw = sw.model_copy(update={"runs": runs})
    if robot is not None:
        robot_override(robot)  # a known name, or a one-line error
        sw = sw.model_copy(update={"base": {**sw.base, "robot.model": robot}})
    if set_:
        sw = sw.model_copy(update={"base": {**sw.base, **_set_items(set_, sw)}})
    out_dir = Path(out or Path("out") / "sweeps" / sw.name)
    from ..io import check_output_dir

    check_output_dir(out_dir, "--out", OUT_FILES + (REPORT_FILES if report else ()), "sweep output")
    if force and not resume:
        raise ConfigError("--force only applies with --resume", source="--force")
    if dask is not None:
        from ..executors import check_dask_address

        check_dask_address(dask)
    total = check_sweep_size(sw)
    jobs = jobs or os.cpu_count() or 1
    info(f"sweep {sw.name}: {total} runs, {jobs} worker(s){', dask ' + dask if dask else ''}; out {out_dir}")
    if (out_dir / "runs.jsonl").exists() and not resume:
        raise ConfigError(f"{out_dir / 'runs.jsonl'} exists: pass --resume to continue it, or choose another --out")
    cell_hashes = validate_sweep(sw)
    info(f"checked the configuration of {len(cell_hashes)} cells")
    if dask is None:  # the workers fork from a process that loads the kernels: compile them first, once
        from ..loading import load_scenario
        from ..warmup import units_for

        # with workers, this process runs nothing: it only fills the cache the fork server loads from
        prepare_kernels(units_for(load_scenario(None)[0], loop=True), jobs, load=jobs == 1)
    progress = None
    if not quiet:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        progress = Progress(TextColumn(f"[bold]{sw.name}"), BarColumn(), MofNCompleteColumn(),
                            TextColumn("{task.fields[failed]} failed"), TimeRemainingColumn(),
                            console=Console(stderr=True), transient=True)
    failed = 0

    def on_done(rec):
        nonlocal failed
        if not rec.get("reached"):
            failed += 1
        if progress is not None and task is not None:
            progress.update(task, advance=1, failed=failed)

    def on_start(already, total):  # every check passed: the bar appears with the first run
        nonlocal task
        if progress is not None:
            progress.start()
            task = progress.add_task("runs", total=total, failed=0)
            progress.update(task, completed=already)

    task = None
    try:
        records = run_sweep(sw, out_dir, jobs, resume, dask, on_done, validate=False, force=force,
                            on_start=on_start, dask_timeout=dask_timeout, cell_hashes=cell_hashes)
    finally:
        if progress is not None and task is not None:
            progress.stop()
    rows = aggregate(records, sw)
    wrote(out_dir / "runs.jsonl", f"{len(records)} runs")
    wrote(out_dir / "sweep.json", "the sweep config")
    from ..io import atomic_write_text, finite_json

    # the files first, stdout last: a reader that closes the pipe early (| head) loses no file
    atomic_write_text(out_dir / "cells.json", finite_json({"sweep": sw.model_dump(mode="json"), "cells": rows}))
    wrote(out_dir / "cells.json", f"{len(rows)} cells")
    if report:
        from ..report import write_report
        from ._common import files_in, wrote_since

        before = files_in(out_dir)
        wrote_since(out_dir, before, first=write_report(out_dir, selected))
    _emit(rows, fmt, sw, selected)
    return 0


def _emit(rows, fmt, sw, selected=None):
    """The aggregated cells on stdout in ``fmt``."""
    import csv
    import io
    import json
    import sys

    from ..sweep import aggregate_key
    from ..tablefit import NA

    swept = ["scenario", "planner", *sw.grid, *sw.zip]
    if selected is None:
        stats = ["avg_speed_mean", "avg_speed_ci95", "length_mean", "length_ci95", "travel_time_mean",
                 "contacts_static_mean", "contacts_dynamic_mean"]
    else:
        stats = [f"{aggregate_key(m)}_{s}" for m in selected for s in ("mean", "ci95")]
    cols = swept + ["n", "success_rate", "clean_success_rate", *stats]
    if fmt == "json":
        print(finite_json({"sweep": sw.name, "cells": rows}))
        return
    if fmt == "csv":
        flat = [{k: (json.dumps(v) if isinstance(v, dict) else v) for k, v in r.items()} for r in rows]
        keys = list(flat[0]) if flat else cols
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=keys)
        w.writeheader()
        w.writerows(flat)
        sys.stdout.write(buf.getvalue())
        return

    def cell_text(v):
        if v is None:
            return NA
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)

    if fmt in ("markdown", "latex"):
        from ..render.tables import text_table

        head = [c.replace("_", " ") for c in cols]
        body = [[cell_text(r.get(c)) for c in cols] for r in rows]
        print("\n".join(text_table(head, body, fmt)))
        return
    from rich.console import Console

    from ..tablefit import print_fitted

    print_fitted(Console(), f"sweep {sw.name}: {len(rows)} cells", table_columns(rows, sw, selected),
                 caption=f"metrics: mean ± 95 % CI half-width over a cell's runs; {NA}: undefined "
                         "(the CI of one run, or no run with a value)")


def key_text(v) -> str:
    """A swept value in full: a whole float without its ``.0``, any other as Python writes it."""
    if isinstance(v, float) and v.is_integer():
        return f"{v:g}"
    return str(v)


def mean_ci_text(mean, ci) -> str:
    """``mean ± CI`` (4 and 2 significant digits); n/a for what is undefined (the CI of one value)."""
    from ..tablefit import NA

    if mean is None:
        return NA
    return f"{mean:.4g} ± " + (NA if ci is None else f"{ci:.2g}")


def table_columns(rows: list[dict], sw, selected: list[str] | None = None):
    """The sweep table's columns (``tablefit.Column``): the swept keys (a dotted key by its last
    part), n, the success rates, then mean ± 95 % CI of the metrics (``selected``, else length,
    speed, travel time and contacts)."""
    from ..metrics.catalogue import catalogue
    from ..sweep import aggregate_key
    from ..tablefit import Column

    cols = [Column(k.rsplit(".", 1)[-1], [key_text(r.get(k)) for r in rows], key=True, justify="left")
            for k in ["scenario", "planner", *sw.grid, *sw.zip]]
    cols += [Column("n", [str(r["n"]) for r in rows]),
             Column("success rate", [f"{r['success_rate']:.3g}" for r in rows]),
             Column("clean success rate", [f"{r['clean_success_rate']:.3g}" for r in rows])]
    cat = catalogue()
    shown = selected or ["avg_speed", "length", "travel_time", "collisions.static", "collisions.dynamic"]
    for m in shown:
        key = aggregate_key(m)
        unit = cat[m].unit if m in cat else ""
        name = f"{m.split('.')[1]} contacts" if m.startswith("collisions.") else m.replace("_", " ")
        cols.append(Column(f"{name}{' (' + unit + ')' if unit not in ('', 'count') else ''}",
                           [mean_ci_text(r.get(f"{key}_mean"), r.get(f"{key}_ci95")) for r in rows]))
    return cols
