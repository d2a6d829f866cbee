"""Run a parameter sweep: every cell (scenario x planner x grid) x its seeded runs.

  eadfa sweep table5-strategies --jobs 2 --out out/t5        a bundled sweep
  eadfa sweep my-sweep.toml --runs 5 --format csv > cells.csv
  eadfa sweep table4-saturation --out out/t4 --resume         continue a killed sweep
  eadfa sweep compare --dask tcp://scheduler:8786             the same runs on a Dask cluster
  eadfa sweep compare --metrics jerk_mean,ttc_min,time_in_danger --report

Finished runs stream to OUT/runs.jsonl (one JSON line each, readable by pandas/duckdb);
the aggregated table (mean, std, 95 % CI per metric; success and collision-free rates) goes to
stdout; --metrics chooses its columns (`eadfa metrics --list` names every metric). Exit codes:
0 done, 2 bad input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

FORMATS = ("table", "csv", "json", "markdown", "latex")


def sweep(
    sweep_ref: Annotated[str, typer.Argument(metavar="SWEEP", help="Bundled sweep name or sweep file (.toml).")],
    runs: Annotated[int | None, typer.Option(min=1, help="Runs per cell (overrides the file's).")] = None,
    robot: Annotated[str | None, typer.Option(help="A bundled robot model (see `eadfa robots`) for every run.")] = None,
    jobs: Annotated[int | None, typer.Option(min=1, help="Local worker processes (default: all cores).")] = None,
    out: Annotated[str | None, typer.Option(help="Output folder (default: out/sweeps/NAME).")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue OUT/runs.jsonl: run only what is missing.")] = False,
    dask: Annotated[str | None, typer.Option(help="Address of a Dask distributed scheduler to run on.")] = None,
    fmt: Annotated[str, typer.Option("--format", help="table | csv | json | markdown | latex (stdout).")] = "table",
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
    report: Annotated[bool, typer.Option("--report", help="Also write OUT/report.md (see `eadfa report`).")] = False,
    metrics: Annotated[str | None, typer.Option("--metrics", help="Table columns (and the report's metrics "
                                                                  "table): a,b,c or 'all' (mean, 95 % CI).")] = None,
) -> int:
    """Run a parameter sweep (cells x seeded runs), streaming every run to OUT/runs.jsonl."""
    import os

    from ..errors import ConfigError
    from ..sweep import aggregate, load_sweep, run_specs, run_sweep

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
    out_dir = Path(out or Path("out") / "sweeps" / sw.name)
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError("--out must be a folder", source=str(out_dir))
    total = len(run_specs(sw))
    jobs = jobs or os.cpu_count() or 1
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
        if progress is not None:
            progress.update(task, advance=1, failed=failed)

    if progress is not None:
        progress.start()
        task = progress.add_task("runs", total=total, failed=0)
        already = 0
        runs_path = out_dir / "runs.jsonl"
        if resume and runs_path.exists():
            from ..sweep import read_done

            already = len(read_done(runs_path))
        progress.update(task, completed=min(already, total))
    try:
        records = run_sweep(sw, out_dir, jobs, resume, dask, on_done)
    finally:
        if progress is not None:
            progress.stop()
    rows = aggregate(records, sw)
    _emit(rows, fmt, sw, selected)
    import json

    from ..io import atomic_write_text

    atomic_write_text(out_dir / "cells.json", json.dumps({"sweep": sw.model_dump(mode="json"), "cells": rows}))
    if report:
        from ..report import write_report

        write_report(out_dir, selected)
    return 0


def _emit(rows, fmt, sw, selected=None):
    import csv
    import io
    import json
    import sys

    from ..sweep import aggregate_key

    swept = ["scenario", "planner", *sw.grid, *sw.zip]
    if selected is None:
        stats = ["avg_speed_mean", "avg_speed_ci95", "length_mean", "length_ci95", "travel_time_mean",
                 "contacts_static_mean", "contacts_dynamic_mean"]
    else:
        stats = [f"{aggregate_key(m)}_{s}" for m in selected for s in ("mean", "ci95")]
    cols = swept + ["n", "success_rate", "clean_success_rate", *stats]
    if fmt == "json":
        print(json.dumps({"sweep": sw.name, "cells": rows}))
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
            return "-"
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
    from rich.table import Table

    t = Table(title=f"sweep {sw.name}: {len(rows)} cells")
    body = [[cell_text(r.get(c)) for c in cols] for r in rows]
    # no cell is cut: each column is as wide as its longest cell, the console as wide as them all
    widths = [max([len(w) for w in c.split("_")] + [len(b[i]) for b in body]) for i, c in enumerate(cols)]
    for c, width in zip(cols, widths):
        t.add_column(c.replace("_", " "), justify="right" if c not in swept else "left", min_width=width)
    for cells in body:
        t.add_row(*cells)
    Console(width=max(Console().width, 160, sum(widths) + 3 * len(cols) + 1)).print(t)
