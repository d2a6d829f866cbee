"""Benchmark 6: sweep scaling, ``eadfa sweep table5-strategies`` with ``--jobs 1`` vs ``--jobs 2``.

Whole processes (start-up, numba cache load, every run, aggregation), each into a fresh ``--out``
directory; the two job counts alternate so load drift hits both alike. The numba cache is the
project's normal one (warm: an untimed warm-up sweep fills it first).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .common import ROOT, Table, Timing

SWEEP = "table5-strategies"
TARGET = 1.8


def _cmd(runs: int, jobs: int, out: str) -> list[str]:
    exe = shutil.which("eadfa")
    base = [exe] if exe else [sys.executable, "-m", "eadfa_cli.cli"]
    return base + ["sweep", SWEEP, "--runs", str(runs), "--jobs", str(jobs), "--quiet", "--out", out]


def _time(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    dt = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.decode()[-1000:]}")
    return dt


def _count_runs(out: str) -> int:
    p = Path(out) / "runs.jsonl"
    return sum(1 for line in p.read_text().splitlines() if line.strip()) if p.exists() else 0


def run(quick: bool, out: dict) -> list[Table]:
    runs = 3 if quick else 10  # per cell; table5-strategies has 8 cells (4 strategies x 2 rho readings)
    repeats = 2 if quick else 3
    times: dict[int, list[float]] = {1: [], 2: []}
    n_runs = {}
    with tempfile.TemporaryDirectory(prefix="eadfa-bench-sweep-") as tmp:
        _time(_cmd(1 if quick else runs, 1, str(Path(tmp) / "warmup")))  # fills the numba cache, page cache, .pyc
        for i in range(repeats):
            for jobs in (1, 2):
                d = str(Path(tmp) / f"j{jobs}-{i}")  # fresh out dir each time (no --resume skipping)
                times[jobs].append(_time(_cmd(runs, jobs, d)))
                n_runs[jobs] = _count_runs(d)
    t1, t2 = Timing(times[1]), Timing(times[2])
    cols = [("jobs", "--jobs", "s"), ("runs", "simulations", "d"), ("median_s", "median s", "f2s"),
            ("range", "min–max s", "range_f2s"), ("per_run", "ms per simulation", "ms"),
            ("speedup", "jobs1 / this", "x"), ("target", "target", "s")]
    table = Table(f"Sweep scaling: eadfa sweep {SWEEP} --runs {runs} (whole processes; speed-up = jobs 1 median / "
                  "jobs N median, same run)", cols)
    for jobs, tm in ((1, t1), (2, t2)):
        table.rows.append({"jobs": str(jobs), "runs": n_runs[jobs], "median_s": tm.median, "range": (tm.lo, tm.hi),
                           "per_run": tm.median / max(n_runs[jobs], 1), "speedup": t1.median / tm.median,
                           "target": f"≥ {TARGET}×" if jobs == 2 else "", "timing": tm.as_dict()})
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    table.notes += [
        f"{repeats} repeats per job count after 1 untimed warm-up sweep (--jobs 1{', --runs 1' if quick else ''}), alternating 1, 2; each into a "
        "fresh --out directory; stdout (the aggregated table) discarded.",
        f"Cores usable by this process: {usable}. A sweep process also pays start-up (imports, numba cache load: "
        "~1 s) and the jobs-2 pool its workers' start-up, which the fixed part of the time does not parallelise.",
    ]
    out["sweep"] = {"runs_per_cell": runs, "repeats": repeats, "jobs1_s": times[1], "jobs2_s": times[2],
                    "ratio_jobs1_over_jobs2": t1.median / t2.median}
    return [table]
