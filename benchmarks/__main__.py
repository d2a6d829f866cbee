"""python -m benchmarks [--quick] [--only astar,stages,cli,dwa,runs,sweep,step,gif] [--out benchmarks/results]"""

from __future__ import annotations

import argparse
import importlib
import time
from pathlib import Path

from .common import machine_info, write_results

BENCHMARKS = {"astar": "astar", "stages": "stages", "cli": "cli_latency", "dwa": "dwa", "runs": "runs",
              "sweep": "sweep", "step": "step_cost", "gif": "gif"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer maps and compile runs (< 3 min)")
    ap.add_argument("--only", default=",".join(BENCHMARKS), help=f"comma-separated: {', '.join(BENCHMARKS)}")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"), help="results directory")
    args = ap.parse_args(argv)
    names = [n.strip() for n in args.only.split(",") if n.strip()]
    bad = [n for n in names if n not in BENCHMARKS]
    if bad:
        ap.error(f"unknown benchmark {', '.join(bad)} (choose from {', '.join(BENCHMARKS)})")

    from rich.console import Console

    console = Console()  # the terminal's width (COLUMNS, else 80 when piped): wide tables come in parts
    machine = machine_info()
    console.print("[bold]Machine:[/] " + ", ".join(f"{k} {v}" for k, v in machine.items()))
    t_all = time.perf_counter()
    for name in names:
        mod = importlib.import_module(f".{BENCHMARKS[name]}", __package__)
        t0 = time.perf_counter()
        extra: dict = {}
        tables = mod.run(args.quick, extra)
        elapsed = time.perf_counter() - t0
        for t in tables:
            t.print(console)
            for n in t.notes:
                console.print(f"  • {n}", style="dim")
        meta = {"mode": "quick" if args.quick else "full", "wall_time_s": round(elapsed, 1), **extra}
        paths = write_results(Path(args.out), name, tables, machine, meta)
        console.print(f"[green]{name}[/] took {elapsed:.1f} s → " + ", ".join(str(p) for p in paths))
    console.print(f"[bold]all done in {time.perf_counter() - t_all:.1f} s[/]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
