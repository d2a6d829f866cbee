"""Benchmark 5: whole-process CLI latency, with the numba cache warm and cold; the first run's
cost (cold / warm, the target <= 5x for ``eadfa plan``); compiling ahead with ``eadfa warm``."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .common import ROOT, Table, Timing

PLAN = "eadfa plan paper-20x20-s1 --json"
SIMULATE = "eadfa simulate paper-20x20-s1 --json"
COMMANDS = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "python -c 'import numpy, numba'": [sys.executable, "-c", "import numpy, numba"],
    "eadfa --help": ["eadfa", "--help"],
    PLAN: ["eadfa", "plan", "paper-20x20-s1", "--json"],
}
REFERENCES = ("python -c pass", "python -c 'import numpy, numba'")
FIRST_RUN_TARGET = 5.0  # cold / warm of PLAN (issue 16)


def _run(cmd: list[str], cache_dir: str) -> tuple[float, str, str]:
    """(wall seconds, stdout, stderr) of one process with numba's cache in ``cache_dir``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr[-1000:]}")
    return dt, proc.stdout, proc.stderr


def _time(cmd: list[str], cache_dir: str) -> float:
    return _run(cmd, cache_dir)[0]


def _eadfa(args: list[str]) -> list[str]:
    exe = shutil.which("eadfa", path=str(Path(sys.executable).parent)) or shutil.which("eadfa")
    return [exe, *args] if exe else [sys.executable, "-m", "eadfa_cli.cli", *args]


def run(quick: bool, out: dict) -> list[Table]:
    runs = 5
    cold_runs = 2 if quick else runs
    cmds = {k: (_eadfa(v[1:]) if v[0] == "eadfa" else v) for k, v in COMMANDS.items()}
    cols = [("command", "command", "s"), ("cache", "numba cache", "s"), ("median_s", "median ms", "ms"),
            ("range", "min–max ms", "range_ms"), ("vs_python", "/ python -c pass", "x"),
            ("vs_numba", "/ import numpy,numba", "x")]
    table = Table("CLI latency: whole processes (ratio = command median / reference median, same run)", cols)
    med: dict[tuple[str, str], float] = {}
    timings: dict[tuple[str, str], Timing] = {}
    with tempfile.TemporaryDirectory(prefix="eadfa-bench-cli-") as tmp:
        warm = str(Path(tmp) / "warm")
        fresh = iter(range(10_000))

        def cold_dir() -> str:
            return str(Path(tmp) / f"cold-{next(fresh)}")

        for name, cmd in cmds.items():
            _time(cmd, warm)  # warm-up: fills the warm cache, page cache, .pyc
            # warm and cold runs alternate, so that both meet the machine in the same state (a
            # shared host runs 1.5x slower for minutes at a time)
            ts: dict[str, list[float]] = {"warm": [], "cold": []}
            for i in range(max(runs, cold_runs)):
                if i < runs:
                    ts["warm"].append(_time(cmd, warm))
                if i < cold_runs and name not in REFERENCES:
                    ts["cold"].append(_time(cmd, cold_dir()))
            for cache in ("warm", "cold"):
                if not ts[cache]:
                    continue
                tm = timings[(name, cache)] = Timing(ts[cache])
                med[(name, cache)] = tm.median
                table.rows.append({"command": name, "cache": cache, "median_s": tm.median,
                                   "range": (tm.lo, tm.hi), "timing": tm.as_dict()})
        first, record = _first_run(_eadfa(["simulate", "paper-20x20-s1", "--json"]), warm, cold_dir,
                           3 if not quick else 2, runs, timings)
        ahead = _compile_ahead(cold_dir, 1 if quick else 2)
    for r in table.rows:
        r["vs_python"] = r["median_s"] / med[(REFERENCES[0], "warm")]
        r["vs_numba"] = r["median_s"] / med[(REFERENCES[1], "warm")]
    table.notes += [
        f"{runs} runs each (cold: {cold_runs}) after 1 warm-up run, warm and cold alternating; stdout discarded. "
        "'warm' = NUMBA_CACHE_DIR filled "
        "by the warm-up run; 'cold' = a fresh empty NUMBA_CACHE_DIR per run (every kernel the command uses compiles).",
        f"executable: {cmds['eadfa --help'][0]}",
    ]
    ratio = next(r["cold_over_warm"] for r in first.rows if r["command"] == PLAN)
    out["first_run"] = {"command": PLAN, "cold_over_warm": ratio, "target": FIRST_RUN_TARGET,
                        "meets_target": ratio <= FIRST_RUN_TARGET}
    return [table, first, record, ahead]


def _first_run(sim_cmd, warm: str, cold_dir, cold_runs: int, runs: int, timings) -> list[Table]:
    """Cold / warm of the plan (measured above) and of a simulate, whose run record must not
    count the compile: its compute_s cold against warm."""
    _run(sim_cmd, warm)
    sim = {"warm": [], "cold": []}
    for i in range(max(runs, cold_runs)):  # alternating, as above
        for cache, n in (("warm", runs), ("cold", cold_runs)):
            if i < n:
                dt, stdout, _ = _run(sim_cmd, warm if cache == "warm" else cold_dir())
                doc = json.loads(stdout)
                sim[cache].append((dt, doc["compute_s"], doc["step_ms"]))
    for cache in ("warm", "cold"):
        timings[(SIMULATE, cache)] = Timing([w for w, _, _ in sim[cache]])
    cols = [("command", "command", "s"), ("cold_s", "cold median ms", "ms"), ("warm_s", "warm median ms", "ms"),
            ("cold_over_warm", "cold / warm", "x"), ("target", "target", "x"), ("verdict", "meets it", "s")]
    t = Table(f"First run: a cold numba cache against a warm one (same run); target for {PLAN}: "
              f"<= {FIRST_RUN_TARGET:g}x", cols)
    for name in (PLAN, SIMULATE):
        cold, warm_t = timings[(name, "cold")], timings[(name, "warm")]
        ratio = cold.median / warm_t.median
        t.rows.append({"command": name, "cold_s": cold.median, "warm_s": warm_t.median, "cold_over_warm": ratio,
                       "target": FIRST_RUN_TARGET if name == PLAN else None,
                       "verdict": ("yes" if ratio <= FIRST_RUN_TARGET else "no") if name == PLAN else None,
                       "cold": cold.as_dict(), "warm": warm_t.as_dict()})
    import statistics

    rec = Table(f"The run record of {SIMULATE}: compile time is not the algorithm's (medians, same run)",
                [("cache", "numba cache", "s"), ("compute_s", "compute_s", "f"), ("step_ms", "step_ms", "f"),
                 ("wall_s", "whole process ms", "ms")])
    for cache in ("cold", "warm"):
        rec.rows.append({"cache": cache, "compute_s": statistics.median(c for _, c, _ in sim[cache]),
                         "step_ms": statistics.median(s for _, _, s in sim[cache]),
                         "wall_s": statistics.median(w for w, _, _ in sim[cache])})
    rec.notes.append("compute_s: the run's wall time, planning included; step_ms: the mean control step. The "
                     "kernels are compiled or loaded before the run's clock starts, so cold and warm agree up to "
                     "noise.")
    t.notes += [
        "cold = an empty NUMBA_CACHE_DIR per run: the command prints 'eadfa: compiling kernels, once, ~N s' and "
        "compiles the kernels it uses (plan: A*, clearance field and checks, its optimiser chain; simulate: those "
        "and the control step), the cold ones in parallel worker processes, one per core.",
    ]
    return [t, rec]


_UNIT_LINE = re.compile(r"eadfa: (\S+): compiled in ([0-9.]+) s")


def _compile_ahead(cold_dir, n: int) -> Table:
    """``eadfa warm`` on a cold cache: in one process (--jobs 1), and on every core; the compile
    time of each kernel group (the one-process run's report, which warmup.UNITS' cost_s follow)."""
    cols = [("what", "what", "s"), ("median_s", "median ms", "ms"), ("range", "min–max ms", "range_ms")]
    t = Table("Compiling ahead: eadfa warm on a cold numba cache", cols)
    units: dict[str, list[float]] = {}
    for label, args in (("eadfa warm --jobs 1", ["warm", "--jobs", "1"]), ("eadfa warm (every core)", ["warm"])):
        ts = []
        for _ in range(n):
            dt, _, err = _run(_eadfa(args), cold_dir())
            ts.append(dt)
            if "--jobs" in args:
                for name, s in _UNIT_LINE.findall(err):
                    units.setdefault(name, []).append(float(s))
        tm = Timing(ts)
        t.rows.append({"what": label, "median_s": tm.median, "range": (tm.lo, tm.hi), "timing": tm.as_dict()})
    import statistics

    for name, ss in units.items():
        t.rows.append({"what": f"  group {name} (in --jobs 1)", "median_s": statistics.median(ss),
                       "range": (min(ss), max(ss))})
    t.notes.append(f"{n} run(s) each, a fresh empty NUMBA_CACHE_DIR per run; cores usable: "
                   f"{len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else os.cpu_count()}.")
    return t
