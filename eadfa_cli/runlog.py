"""runs.jsonl: a sweep's runs, one JSON record a line, appended as they finish. Reading it keeps
every valid record: a line that is not one (garbage, a record without its run_id, cell_id or
seed, a metric that is not a number) is skipped, and the records after it are kept; a torn last
line (the sweep killed mid-write) is not a line."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

METRICS = ("length", "travel_time", "avg_speed", "min_gap", "heading_change_deg", "steps", "step_ms",
           "collisions.static", "collisions.dynamic")


def get_dotted(rec: dict, dotted: str):
    """``rec[a][b]...`` of ``a.b...``; None where a part is missing."""
    v: Any = rec
    for p in dotted.split("."):
        if not isinstance(v, dict) or p not in v:
            return None
        v = v[p]
    return v


def parse_runs(data: bytes) -> tuple[dict[str, dict], int]:
    """Records of runs.jsonl by run_id (the last line of a run wins), and the byte length of the
    complete lines (a torn last line, killed mid-write, is not one). A line that is not a run
    record (garbage, a record without its run_id, cell_id or seed) is skipped: the valid records
    after it are kept; ``count_bad_lines`` counts them."""
    return _parse(data)[:2]


def count_bad_lines(data: bytes) -> int:
    """How many complete lines of a runs.jsonl are not run records."""
    return _parse(data)[2]


def _is_record(rec) -> bool:
    return (isinstance(rec, dict) and isinstance(rec.get("run_id"), str) and isinstance(rec.get("cell_id"), str)
            and isinstance(rec.get("seed"), int) and not isinstance(rec.get("seed"), bool)
            and all(_metric_ok(get_dotted(rec, m)) for m in METRICS))


def _metric_ok(v) -> bool:
    return v is None or (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v))


def _parse(data: bytes) -> tuple[dict[str, dict], int, int]:
    done: dict[str, dict] = {}
    good_end = data.rfind(b"\n") + 1
    bad = 0
    for line in data[:good_end].splitlines():
        try:
            rec = json.loads(line)
        except (ValueError, RecursionError):  # not JSON, not UTF-8
            rec = None
        if _is_record(rec):
            done[rec["run_id"]] = rec
        elif line.strip():
            bad += 1
    return done, good_end, bad


def read_done(path: Path) -> dict[str, dict]:
    """Finished runs in runs.jsonl by run_id: a record of an error is not finished (``--resume``
    runs it again), nor is a line that is not a run record (skipped, with a warning; a file of
    nothing else is refused). A torn last line is cut off the file."""
    if not path.exists():
        return {}
    data = path.read_bytes()
    done, good_end, bad = _parse(data)
    if bad and not done:
        from .errors import InputFileError

        raise InputFileError(f"not a runs.jsonl: none of its {bad} lines is a run record (choose another --out)",
                             source=str(path))
    if bad:
        import warnings

        from .errors import EadfaWarning

        warnings.warn(EadfaWarning(f"{path}: {bad_lines_text(bad)} "
                                   "skipped (their runs are run again)"), stacklevel=2)
    if good_end != len(data):  # cut the torn tail so appends start on a fresh line
        with path.open("r+b") as f:
            f.truncate(good_end)
    return {k: r for k, r in done.items() if not r.get("error")}


def bad_lines_text(bad: int) -> str:
    """'1 line that is not a run record', 'N lines that are not run records'."""
    return "1 line that is not a run record" if bad == 1 else f"{bad} lines that are not run records"
