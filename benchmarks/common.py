"""Shared by the benchmarks: timing, machine details, numba compile time, tables and result files."""

from __future__ import annotations

import gc
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PEERS = ("networkx", "scikit-image", "pyastar2d")


@dataclass
class Timing:
    times: list[float]

    @property
    def median(self) -> float:
        return statistics.median(self.times)

    @property
    def lo(self) -> float:
        return min(self.times)

    @property
    def hi(self) -> float:
        return max(self.times)

    def as_dict(self) -> dict:
        return {"median_s": self.median, "min_s": self.lo, "max_s": self.hi, "runs": len(self.times),
                "times_s": self.times}


def measure(fn, runs: int = 5, warmup: int = 1):
    """Call ``fn`` ``warmup`` times untimed, then ``runs`` times timed. Returns (Timing, last result).

    As ``timeit`` does, the timed calls run with the garbage collector off, after one collection
    before them. (A collection before *each* call, as here until 2026-12-13, left the next call
    cold in a way that depended on the process's history: on the paper maps it added 10-55 us to
    whichever kernel came first, the A*, and the same A* measured 20 us in one run and 60 us in
    another.)"""
    out = None
    for _ in range(warmup):
        out = fn()
    times = []
    gc.collect()
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(runs):
            t0 = time.perf_counter()
            out = fn()
            times.append(time.perf_counter() - t0)
    finally:
        if enabled:
            gc.enable()
    return Timing(times), out


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def machine_info() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                                text=True, timeout=5).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        commit = None
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "cores_usable": usable,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": _version("numpy"),
        "numba": _version("numba"),
        "eadfa": _version("eadfa"),
        "git_commit": commit,
        "peers": {p: _version(p) for p in PEERS},
        "date": time.strftime("%Y-%m-%d %H:%M:%S %z"),
    }


def run_python(code: str, env_extra: dict | None = None, timeout: float = 600) -> dict:
    """Run ``code`` in a fresh interpreter; it prints one JSON object as its last stdout line."""
    env = {**os.environ, **(env_extra or {})}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=timeout, cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(f"subprocess failed ({proc.returncode}): {proc.stderr.strip()[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def compile_times(code: str, runs: int) -> dict:
    """Numba compile time, separate from warm time. ``code`` must print JSON with ``first_s`` (the first
    jitted call) and ``second_s`` (the same call again). Cold: a fresh NUMBA_CACHE_DIR each run (compiles);
    warm: one cache dir filled once, then reused (loads the cached machine code)."""
    cold, warm, import_s, second = [], [], [], []
    with tempfile.TemporaryDirectory(prefix="eadfa-bench-cache-") as tmp:
        for i in range(runs):
            d = Path(tmp) / f"cold{i}"
            r = run_python(code, {"NUMBA_CACHE_DIR": str(d)})
            cold.append(r["first_s"])
            second.append(r["second_s"])
        warm_dir = str(Path(tmp) / "warm")
        run_python(code, {"NUMBA_CACHE_DIR": warm_dir})  # fill the cache
        for _ in range(runs):
            r = run_python(code, {"NUMBA_CACHE_DIR": warm_dir})
            warm.append(r["first_s"])
            import_s.append(r["import_s"])
            second.append(r["second_s"])
    return {"cold_first_call": Timing(cold).as_dict(), "warm_cache_first_call": Timing(warm).as_dict(),
            "import": Timing(import_s).as_dict(), "warm_call": Timing(second).as_dict()}


def compile_rows(what: str, ct: dict) -> list[dict]:
    labels = {"import": "import (warm cache)", "cold_first_call": "first call, cold cache (compile)",
              "warm_cache_first_call": "first call, warm cache (load)", "warm_call": "second call (warm)"}
    return [{"kernel": what, "phase": labels[k], "median_s": v["median_s"], "min_s": v["min_s"],
             "max_s": v["max_s"], "runs": v["runs"]} for k, v in ct.items()]


COMPILE_COLUMNS = [("kernel", "kernel", "s"), ("phase", "phase", "s"), ("median_s", "median", "ms"),
                   ("min_s", "min", "ms"), ("max_s", "max", "ms"), ("runs", "runs", "d")]


# ---------------------------------------------------------------------------------------------
# tables


def fmt(value, kind: str) -> str:
    if value is None or value == "":
        return "n/a"
    if kind == "ms":
        v = value * 1e3
        if v >= 1000:
            return f"{v:,.0f}"
        return f"{v:.1f}" if v >= 10 else (f"{v:.2f}" if v >= 0.1 else f"{v:.4f}")  # 0.1 ms: 4 places, µs
    if kind == "range_ms":
        return f"{fmt(value[0], 'ms')}–{fmt(value[1], 'ms')}"
    if kind == "x":
        return f"{value:.2f}×" if value < 10 else f"{value:,.0f}×"
    if kind == "f":
        return f"{value:.3f}"
    if kind == "d":
        return f"{value:,}"
    if kind == "M":
        return f"{value / 1e6:.2f} M"
    if kind in ("f0", "f1", "f3"):
        return f"{value:,.{kind[1]}f}"
    if kind == "f2s":
        return f"{value:.2f}"
    if kind == "range_f2s":
        return f"{value[0]:.2f}–{value[1]:.2f}"
    if kind == "range_f0":
        return f"{value[0]:,.0f}–{value[1]:,.0f}"
    if kind == "pct":
        return f"{100 * value:.1f} %"
    if kind == "rate":  # events per second, 3 significant digits with k / M suffix
        for div, suf in ((1e6, " M"), (1e3, " k"), (1.0, "")):
            if abs(value) >= div or div == 1.0:
                v = value / div
                return f"{v:.3g}{suf}" if v < 1000 else f"{v:,.0f}{suf}"
    return str(value)


@dataclass
class Table:
    title: str
    columns: list[tuple[str, str, str]]  # (key, header, format)
    rows: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def cells(self, row: dict) -> list[str]:
        return [fmt(row.get(k), f) for k, _, f in self.columns]

    def print(self, console) -> None:
        """The table on ``console``, as wide as it is: the leading text columns name a row and
        are repeated in each part of a table too wide for it; no value is cut."""
        from eadfa_cli.tablefit import Column, print_fitted

        cells = [self.cells(row) for row in self.rows]
        lead = next((i for i, (_, _, f) in enumerate(self.columns) if f != "s"), len(self.columns))
        cols = [Column(header, [c[i] for c in cells], key=i < lead, justify="left" if f == "s" else "right")
                for i, (_, header, f) in enumerate(self.columns)]
        print_fitted(console, self.title, cols)

    def markdown(self) -> str:
        out = [f"### {self.title}", "", "| " + " | ".join(h for _, h, _ in self.columns) + " |",
               "|" + "|".join("---" if f == "s" else "---:" for _, _, f in self.columns) + "|"]
        for row in self.rows:
            out.append("| " + " | ".join(c.replace("|", "\\|") for c in self.cells(row)) + " |")
        if self.notes:
            out.append("")
            out.extend(f"- {n}" for n in self.notes)
        return "\n".join(out) + "\n"

    def as_dict(self) -> dict:
        return {"title": self.title, "columns": [k for k, _, _ in self.columns], "rows": self.rows,
                "notes": self.notes}


def _atomic_write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def write_results(out_dir: Path, name: str, tables: list[Table], machine: dict, meta: dict) -> list[Path]:
    """``<name>.json`` and ``<name>.md`` in ``out_dir``, each written atomically (temp file + rename)."""
    doc = {"benchmark": name, "machine": machine, **meta, "tables": [t.as_dict() for t in tables]}
    js = out_dir / f"{name}.json"
    md = out_dir / f"{name}.md"
    _atomic_write(js, json.dumps(doc, indent=1, default=str) + "\n")
    lines = [f"## Benchmark: {name}", "", "Machine: " + ", ".join(
        f"{k} {v}" for k, v in machine.items() if k != "peers") + "; peers: " + ", ".join(
        f"{k} {v}" for k, v in machine["peers"].items()), ""]
    lines += [f"{k}: {v}" if isinstance(v, (str, int, float, bool, type(None))) else f"{k}: (in {js.name})"
              for k, v in meta.items()] + [""]
    _atomic_write(md, "\n".join(lines) + "\n" + "\n".join(t.markdown() for t in tables))
    return [js, md]
