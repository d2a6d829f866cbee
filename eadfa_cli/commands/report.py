"""Write DIR/report.md (+ plots) for a sweep folder: our aggregated figures, and for the bundled
paper sweeps (table4-saturation, table5-strategies, compare) the paper's own numbers beside ours
with a verdict computed from the runs for each of the paper's claims.

  eadfa sweep table5-strategies --out out/t5 && eadfa report out/t5
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def report(
    out_dir: Annotated[str, typer.Argument(metavar="DIR", help="A sweep's --out folder (runs.jsonl, sweep.json).")],
) -> int:
    """Write DIR/report.md with plots, the paper's numbers and computed verdicts."""
    from ..report import write_report

    path = write_report(Path(out_dir))
    print(path)
    return 0
