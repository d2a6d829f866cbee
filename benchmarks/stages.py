"""Benchmark 2: the three optimiser stages (once, twice, thrice) on long paths, against the A* time of
the same plan() call. Times are plan()'s own per-stage ``time_s``."""

from __future__ import annotations

import statistics

from . import maps
from .common import COMPILE_COLUMNS, Table, compile_rows, compile_times, measure

PAPER = ("paper-20x20-s1", "paper-20x20-s2", "paper-30x30-s1", "paper-30x30-s2")

COMPILE_CODE = """
import json, time
t0 = time.perf_counter()
from eadfa_cli.world import load_world
from eadfa_cli.global_planner import plan
scn, raw, grid = load_world("paper-20x20-s1", [], {})
t1 = time.perf_counter()
plan(grid, scn.start, scn.goal, scn.global_planner, scn.robot)
t2 = time.perf_counter()
plan(grid, scn.start, scn.goal, scn.global_planner, scn.robot)
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_s": t2 - t1, "second_s": t3 - t2}))
"""


def worlds(quick: bool):
    """(label, Grid, start, goal) in world coordinates: the A* problems and the paper scenarios."""
    from eadfa_cli.types import Grid
    from eadfa_cli.world import load_world

    for p in maps.problems(quick):
        grid = Grid(occ=p.occ, res=1.0)
        rows, cols = p.occ.shape
        yield (p.name, grid, grid.cell_centre(p.start[1], p.start[0]),
               grid.cell_centre(p.goal[1], p.goal[0]))
    for name in PAPER[:1] if quick else PAPER:
        scn, _raw, grid = load_world(name, [], {})
        yield name, grid, tuple(scn.start), tuple(scn.goal)


def bench_world(label, grid, start, goal, cfg, robot, table, runs):
    from eadfa_cli.global_planner import plan
    from eadfa_cli.maps import clearance_field

    field = clearance_field(grid)
    results = []

    def once():
        results.append(plan(grid, start, goal, cfg, robot, field=field))

    measure(once, runs)
    results = results[1:]  # drop the warm-up
    names = [s.name for s in results[0].stages]
    med = {}
    for i, name in enumerate(names):
        ts = [r.stages[i].stats.time_s for r in results]
        med[name] = statistics.median(ts)
        st = results[0].stages[i]
        table.rows.append({"map": label, "stage": name, "median_s": med[name], "range": (min(ts), max(ts)),
                           "ratio": med[name] / med[names[0]], "points": len(st.points),
                           "length": st.stats.length, "times_s": ts})
    tot = [sum(s.stats.time_s for s in r.stages[1:]) for r in results]
    table.rows.append({"map": label, "stage": "once+twice+thrice", "median_s": statistics.median(tot),
                       "range": (min(tot), max(tot)), "ratio": statistics.median(tot) / med[names[0]],
                       "times_s": tot})


def run(quick: bool, out: dict) -> list[Table]:
    from eadfa_cli.loading import load_scenario

    runs = 5
    tiny_runs = 50  # the paper maps plan in ~0.1 ms: more runs for a stable median
    default = load_scenario()[0]
    cfg, robot = default.global_planner, default.robot
    cols = [("map", "map", "s"), ("stage", "stage", "s"), ("median_s", "median ms", "ms"),
            ("range", "min–max ms", "range_ms"), ("ratio", "stage / A*", "x"), ("points", "points", "d"),
            ("length", "length m", "f")]
    table = Table("Three stages vs A* on the same plan() call (ratio = stage median / A* median)", cols)
    for label, grid, start, goal in worlds(quick):
        bench_world(label, grid, start, goal, cfg, robot, table, tiny_runs if label in PAPER else runs)
    table.notes += [
        f"Chain: {' → '.join(cfg.optimizers)} (default config), d_th rule '{cfg.threshold}', "
        f"robot safety distance {robot.safety_distance} m; Moving AI / generated maps at 1 m per cell.",
        f"{runs} timed plan() calls after 1 warm-up ({tiny_runs} on the paper maps, which plan in ~0.1 ms); "
        "the clearance field is computed once outside.",
        "Sum ratio ≤ 1 means the three stages cost no more than the A* search itself.",
        "Stages run as whole-path kernels (eadfa_cli/kernels/stages.py), bit-identical to the former "
        "Python loops. On the tiny paper maps each stage is ~3.5-6 µs: ~0.8 µs of numba dispatch "
        "(3 arrays in, one out), ~0.3 µs of plugin call, the rest visibility tests.",
        "Timed with the garbage collector off (as timeit), after one collection before the timed calls.",
    ]
    ct = compile_times(COMPILE_CODE, 2 if quick else 5)
    out["compile_plan"] = ct
    comp = Table("plan(): first call in a fresh process (A*, geometry and stage kernels; cold = empty "
                 "NUMBA_CACHE_DIR)",
                 COMPILE_COLUMNS, compile_rows("plan() paper-20x20-s1", ct))
    return [table, comp]
