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


def _cmd(runs: int | None, jobs: int, out: str, sweep: str = SWEEP) -> list[str]:
    exe = shutil.which("eadfa")
    base = [exe] if exe else [sys.executable, "-m", "eadfa_cli.cli"]
    return base + ["sweep", sweep, *(["--runs", str(runs)] if runs else []), "--jobs", str(jobs), "--quiet",
                   "--out", out]


def _spin(n: int) -> int:
    s = 0
    for i in range(n):
        s += i * i
    return s


def _ceiling(repeats: int, n: int = 6_000_000) -> list[float]:
    """The machine's own 2-process ceiling, in the same run: two pure-Python loops one after the
    other vs in a 2-worker forkserver pool (the sweep's start method), workers started beforehand."""
    import multiprocessing as mp

    ctx = mp.get_context("forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn")
    out = []
    with ctx.Pool(2) as pool:
        pool.map(_spin, [1, 1])
        for _ in range(repeats):
            t0 = time.perf_counter()
            _spin(n)
            _spin(n)
            serial = time.perf_counter() - t0
            t0 = time.perf_counter()
            pool.map(_spin, [n, n])
            out.append(serial / (time.perf_counter() - t0))
    return out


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


def _scaling(sweep: str, runs: int | None, repeats: int, tmp: str, ceiling: Timing, note: str) -> tuple[Table, dict]:
    times: dict[int, list[float]] = {1: [], 2: []}
    n_runs = {}
    for i in range(repeats):
        for jobs in (1, 2):
            d = str(Path(tmp) / f"{sweep}-r{runs}-j{jobs}-{i}")  # fresh out dir each time (no --resume skipping)
            times[jobs].append(_time(_cmd(runs, jobs, d, sweep)))
            n_runs[jobs] = _count_runs(d)
    t1, t2 = Timing(times[1]), Timing(times[2])
    cols = [("jobs", "--jobs", "s"), ("runs", "simulations", "d"), ("median_s", "median s", "f2s"),
            ("range", "min–max s", "range_f2s"), ("per_run", "ms per simulation", "ms"),
            ("speedup", "jobs1 / this", "x"), ("target", "target", "s")]
    label = f"--runs {runs}" if runs else "(the file's runs per cell)"
    table = Table(f"Sweep scaling: eadfa sweep {sweep} {label} (whole processes; speed-up = jobs 1 median / "
                  "jobs N median, same run)", cols)
    for jobs, tm in ((1, t1), (2, t2)):
        table.rows.append({"jobs": str(jobs), "runs": n_runs[jobs], "median_s": tm.median, "range": (tm.lo, tm.hi),
                           "per_run": tm.median / max(n_runs[jobs], 1), "speedup": t1.median / tm.median,
                           "target": (f"≥ {TARGET}×" if sweep == SWEEP else "") if jobs == 2 else "",
                           "timing": tm.as_dict()})
    table.notes += [
        f"{repeats} repeats per job count, alternating 1, 2; each into a fresh --out directory; stdout (the "
        "aggregated table) discarded. " + note,
        f"The machine's own ceiling in this run: two pure-Python loops in a 2-worker pool ran "
        f"{ceiling.median:.2f}× (min {ceiling.lo:.2f}, max {ceiling.hi:.2f}) faster than one after the other "
        f"(5 repeats); this sweep reached {t1.median / t2.median / ceiling.median:.0%} of that.",
    ]
    return table, {"runs_per_cell": runs, "repeats": repeats, "n": n_runs[1], "jobs1_s": times[1],
                   "jobs2_s": times[2], "ratio_jobs1_over_jobs2": t1.median / t2.median}


def _decompose(small: dict, big: dict) -> Table:
    """Two sizes of one sweep give, per job count, T = F + N * w: the start-up F that does not
    parallelise and the cost w of one more simulation (medians, two-point fit)."""
    import statistics

    cols = [("jobs", "--jobs", "s"), ("fixed", "start-up F s", "f2s"), ("per_run", "ms per extra simulation", "ms"),
            ("marginal", "marginal speed-up (w1 / w)", "x"), ("bound", "whole-process bound at N", "s")]
    table = Table(f"Sweep scaling, decomposed: T = F + N·w from {SWEEP} at {small['n']} and {big['n']} simulations",
                  cols)
    fit = {}
    for jobs in (1, 2):
        ta = statistics.median(small[f"jobs{jobs}_s"])
        tb = statistics.median(big[f"jobs{jobs}_s"])
        w = (tb - ta) / (big["n"] - small["n"])
        fit[jobs] = (ta - small["n"] * w, w)
    f1, w1 = fit[1]
    for jobs in (1, 2):
        f, w = fit[jobs]
        n = small["n"]
        bound = "" if jobs == 1 else (f"{(f1 + n * w1) / (f + n * w):.2f}× at N = {n}; "
                                      f"{(f1 + 4 * n * w1) / (f + 4 * n * w):.2f}× at N = {4 * n}")
        table.rows.append({"jobs": str(jobs), "fixed": f, "per_run": w, "marginal": w1 / w, "bound": bound})
    table.notes += [
        "F includes Python start-up, imports (numpy, numba, scipy, pydantic, typer) and loading the cached kernels "
        "(in the jobs-2 fork server, before any worker runs); w is the cost of one more simulation once warm.",
        f"The whole-process speed-up is (F1 + N·w1) / (F2 + N·w2): with F ≈ {f1:.1f} s it cannot exceed "
        f"{(f1 + small['n'] * w1) / (fit[2][0] + small['n'] * w1 / 2):.2f}× at N = {small['n']} even if w halved "
        "exactly.",
    ]
    return table


def run(quick: bool, out: dict) -> list[Table]:
    repeats = 2 if quick else 3
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    with tempfile.TemporaryDirectory(prefix="eadfa-bench-sweep-") as tmp:
        _time(_cmd(1, 1, str(Path(tmp) / "warmup")))  # fills the numba cache, page cache, .pyc
        ceiling = Timing(_ceiling(5))
        fixed = (f"Cores usable by this process: {usable}. Each sweep process first pays a start-up that does not "
                 "parallelise (imports, loading the cached kernels; in the jobs-2 fork server before any worker "
                 "starts)" + ("." if quick else ": see the decomposed table."))
        t5, r5 = _scaling(SWEEP, 5 if quick else None, repeats, tmp, ceiling, fixed)
        tables = [t5]
        res = {SWEEP: r5, "cpu_ceiling": ceiling.as_dict()}
        if not quick:  # twice the runs: split each job count's time into start-up + per-run work
            t5b, r5b = _scaling(SWEEP, 60, repeats, tmp, ceiling, fixed)
            tables += [t5b, _decompose(r5, r5b)]
            res[SWEEP + "-runs60"] = r5b
        if not quick:  # a sweep whose work outweighs the fixed cost
            tc, rc = _scaling("compare", None, repeats, tmp, ceiling, fixed)
            tables.append(tc)
            res["compare"] = rc
    out["sweep"] = res
    return tables
