"""Benchmark 5: whole-process CLI latency, with the numba cache warm and cold."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .common import ROOT, Table, Timing

COMMANDS = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "python -c 'import numpy, numba'": [sys.executable, "-c", "import numpy, numba"],
    "eadfa --help": ["eadfa", "--help"],
    "eadfa plan paper-20x20-s1 --json": ["eadfa", "plan", "paper-20x20-s1", "--json"],
}
REFERENCES = ("python -c pass", "python -c 'import numpy, numba'")


def _time(cmd: list[str], cache_dir: str) -> float:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    dt = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.decode()[-1000:]}")
    return dt


def run(quick: bool, out: dict) -> list[Table]:
    runs = 5
    exe = shutil.which("eadfa")
    cmds = {k: ([exe] + v[1:] if v[0] == "eadfa" and exe else
                ([sys.executable, "-m", "eadfa_cli.cli"] + v[1:] if v[0] == "eadfa" else v))
            for k, v in COMMANDS.items()}
    cols = [("command", "command", "s"), ("cache", "numba cache", "s"), ("median_s", "median ms", "ms"),
            ("range", "min–max ms", "range_ms"), ("vs_python", "/ python -c pass", "x"),
            ("vs_numba", "/ import numpy,numba", "x")]
    table = Table("CLI latency: whole processes (ratio = command median / reference median, same run)", cols)
    med = {}
    with tempfile.TemporaryDirectory(prefix="eadfa-bench-cli-") as tmp:
        warm = str(Path(tmp) / "warm")
        for name, cmd in cmds.items():
            _time(cmd, warm)  # warm-up: fills the warm cache, page cache, .pyc
            for cache in ("warm", "cold"):
                if cache == "cold" and name in REFERENCES:
                    continue
                ts = []
                for i in range(2 if quick and cache == "cold" else runs):
                    d = warm if cache == "warm" else str(Path(tmp) / f"cold-{len(med)}-{i}")
                    ts.append(_time(cmd, d))
                tm = Timing(ts)
                med[(name, cache)] = tm.median
                table.rows.append({"command": name, "cache": cache, "median_s": tm.median,
                                   "range": (tm.lo, tm.hi), "timing": tm.as_dict()})
    for r in table.rows:
        r["vs_python"] = r["median_s"] / med[(REFERENCES[0], "warm")]
        r["vs_numba"] = r["median_s"] / med[(REFERENCES[1], "warm")]
    table.notes += [
        f"{runs} runs each (cold: {2 if quick else runs}) after 1 warm-up run; stdout discarded. 'warm' = NUMBA_CACHE_DIR filled by the "
        "warm-up run; 'cold' = a fresh empty NUMBA_CACHE_DIR per run (every jitted kernel compiles).",
        f"executable: {cmds['eadfa --help'][0]}",
    ]
    return [table]
