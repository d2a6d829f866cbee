"""Write DIR/report.md (+ plots, verdicts.json) for each sweep folder.

Our aggregated figures and, for the bundled paper sweeps (table4-saturation, table5-strategies, compare), the paper's own numbers beside ours with a verdict computed from the runs for each of the paper's claims (eadfa_cli/report/claims.toml). With --reproduction FILE, also one page of every claim of the folders given, with the commit the runs were made at.

Examples:

  # a sweep, then its report
  eadfa sweep table5-strategies --out out/t5 && eadfa report out/t5

  # one metrics table of these
  eadfa report out/t5 --metrics jerk_mean,curvature_mean,ttc_min

  # the reproduction page of three sweeps
  eadfa report out/compare out/t4 out/t5 --reproduction reproduction.md

Each file written is named on stderr. Exit codes: 0 written, 2 bad input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._common import Quiet, Verbose


def report(
    out_dirs: Annotated[list[str], typer.Argument(metavar="DIR", help="Sweep --out folders (runs.jsonl, "
                                                                        "sweep.json).")],
    metrics: Annotated[str | None, typer.Option("--metrics", metavar="A,B,..",
                                                help="The metrics table shows these, or 'all' (default: a "
                                                     "table per metric plugin).")] = None,
    reproduction: Annotated[str | None, typer.Option(
        "--reproduction", metavar="FILE",
        help="Also write the reproduction page (Markdown) of the folders' verdicts to FILE.")] = None,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> int:
    """Write DIR/report.md with plots, the paper's numbers and computed verdicts."""
    from ..report import write_report
    from ._common import files_in, info, set_verbosity, wrote, wrote_since

    set_verbosity(quiet, verbose)
    from ..errors import InputFileError
    from ..io import check_output_dir, check_output_path

    for d in out_dirs:  # every folder and output checked before the first report is written
        if not Path(d).is_dir():
            raise InputFileError("no such sweep folder" if not Path(d).exists() else "is not a folder", source=d)
        check_output_dir(d, "DIR", ("report.md", "verdicts.json"), "report output")
        _check_runs(Path(d) / "runs.jsonl")
    if reproduction is not None:
        check_output_path(reproduction, "--reproduction")
    selected = None
    if metrics is not None:
        from ..metrics.catalogue import parse_selection
        from ..sweep import aggregated_metrics

        selected = parse_selection(metrics, allowed=aggregated_metrics())
    for d in out_dirs:
        info(f"reading {Path(d) / 'sweep.json'} and {Path(d) / 'runs.jsonl'}")
        before = files_in(d)
        wrote_since(d, before, first=write_report(Path(d), selected))
    if reproduction:
        from ..report.reproduction import write_reproduction

        wrote(write_reproduction([Path(d) for d in out_dirs], Path(reproduction)), "the reproduction page")
    return 0


def _check_runs(path: Path) -> None:
    """runs.jsonl holds at least one run record; lines that are not records are a warning."""
    import warnings

    from ..errors import EadfaWarning, InputFileError
    from ..io import read_limited
    from ..runlog import bad_lines_text, count_bad_lines, parse_runs

    if not path.is_file():
        return  # the report names it, with the folder's other files
    data = read_limited(path, 1 << 34, "runs.jsonl")
    bad = count_bad_lines(data)
    if not parse_runs(data)[0]:
        raise InputFileError("no valid run record" + (f" ({bad} lines that are not run records)" if bad else
                                                      " (the file is empty)"), source=str(path))
    if bad:
        warnings.warn(EadfaWarning(f"{path}: {bad_lines_text(bad)} "
                                   "skipped"), stacklevel=2)

