"""Write DIR/report.md (+ plots) for a sweep folder: our aggregated figures, and for the bundled
paper sweeps (table4-saturation, table5-strategies, compare) the paper's own numbers beside ours
with a verdict computed from the runs for each of the paper's claims.

  eadfa sweep table5-strategies --out out/t5 && eadfa report out/t5
  eadfa report out/t5 --metrics jerk_mean,curvature_mean,ttc_min     one metrics table of these
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def report(
    out_dir: Annotated[str, typer.Argument(metavar="DIR", help="A sweep's --out folder (runs.jsonl, sweep.json).")],
    metrics: Annotated[str | None, typer.Option("--metrics", help="The metrics table shows these: a,b,c or 'all' "
                                                                  "(default: a table per metric plugin).")] = None,
) -> int:
    """Write DIR/report.md with plots, the paper's numbers and computed verdicts."""
    from ..report import write_report

    selected = None
    if metrics is not None:
        from ..metrics.catalogue import parse_selection
        from ..sweep import aggregated_metrics

        selected = parse_selection(metrics, allowed=aggregated_metrics())
    path = write_report(Path(out_dir), selected)
    print(path)
    return 0
