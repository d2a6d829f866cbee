"""Benchmark 4: whole runs, simulated seconds per wall second, for every bundled paper scenario
(configs/scenarios/paper-*.toml) with the ea-dfa, ea-dfa+ and dwa planners, on the fast path
(``sim.fast = true``, the default: numba ``kernels/step.py``) and on the Python path it is
checked against (``sim.fast = false``).

One run = ``simulate(scn, grid)`` exactly as ``eadfa simulate`` calls it (global plan included),
in-process with the numba kernels already loaded (the warm-up run loads them from the warm cache).
The per-step split comes from an extra, untimed run with ``dwa_rollouts`` wrapped by a timer:
rollout-kernel time per step vs the rest of the timed step (fast path: numpy's arctan2 + the fused
step kernel -- scoring, record, move, obstacles, gaps; Python path: the rest of
``LocalPlanner.evaluate``) vs the rest of the simulation loop. A cProfile of one 30×30 S2 run per
planner gives the top functions (also in the JSON).
"""

from __future__ import annotations

import cProfile
import io
import json
import pstats
import time

from .common import ROOT, Table, measure

PLANNERS = ("ea-dfa", "ea-dfa+", "dwa")
PROFILED = "paper-30x30-s2"
TARGET = 1000.0  # issue 5: >= 1000 simulated s per wall s on 30x30 S2 (ea-dfa)
TIMING = ("compute_s", "step_ms")


def scenarios() -> list[str]:
    return sorted(p.stem for p in (ROOT / "configs" / "scenarios").glob("paper-*.toml"))


def _kernel_split(scn, grid):
    """One untimed run with the rollout kernel wrapped: (metrics, wall_s, kernel_s, kernel_calls)."""
    import eadfa_cli.kernels.rollout as ro
    from eadfa_cli.sim import simulate

    orig = ro.dwa_rollouts
    acc = [0.0, 0]

    def timed_dwa_rollouts(*a):
        t0 = time.perf_counter()
        r = orig(*a)
        acc[0] += time.perf_counter() - t0
        acc[1] += 1
        return r

    # both paths look it up in the module: LocalPlanner at each call, the fast loop once per run
    ro.dwa_rollouts = timed_dwa_rollouts
    try:
        t0 = time.perf_counter()
        r = simulate(scn, grid)
        wall = time.perf_counter() - t0
    finally:
        ro.dwa_rollouts = orig
    return r.metrics, wall, acc[0], acc[1]


def _profile(scn, grid, top: int = 10) -> dict:
    from eadfa_cli.sim import simulate

    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    r = simulate(scn, grid)
    prof.disable()
    wall = time.perf_counter() - t0
    st = pstats.Stats(prof)
    rows = []
    for (file, line, func), (_cc, nc, tt, ct, _callers) in st.stats.items():
        short = file.replace(str(ROOT) + "/", "")
        if "site-packages/" in short:
            short = short.split("site-packages/", 1)[1]
        rows.append({"function": f"{short}:{line}({func})", "calls": nc, "tottime_s": tt, "cumtime_s": ct})
    by_tot = sorted(rows, key=lambda r: -r["tottime_s"])[:top]
    by_cum = sorted(rows, key=lambda r: -r["cumtime_s"])[:top]
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(top)
    return {"wall_s_profiled": wall, "steps": r.metrics["steps"], "top_tottime": by_tot, "top_cumtime": by_cum,
            "pstats_text": buf.getvalue()}


def _measure_path(scn, grid, runs: int) -> dict:
    """Timed runs and the per-step split of one scenario/planner on the path ``scn.sim.fast`` selects."""
    from eadfa_cli.sim import simulate

    res = []
    tm, _ = measure(lambda: res.append(simulate(scn, grid)), runs)
    m = res[-1].metrics
    km, kwall, ks, kcalls = _kernel_split(scn, grid)
    steps = max(km["steps"], 1)
    step_ms = km["step_ms"]
    kernel_ms = 1e3 * ks / steps
    return {"result": res[-1], "timing": tm, "rate": m["travel_time"] / tm.median,
            "rate_range": (min(m["travel_time"] / t for t in tm.times), max(m["travel_time"] / t for t in tm.times)),
            "step_ms": step_ms, "kernel_ms": kernel_ms, "scoring_ms": step_ms - kernel_ms,
            "loop_ms": 1e3 * (kwall - step_ms * 1e-3 * steps) / steps, "kernel_calls_per_step": kcalls / steps,
            "us_per_step": 1e6 * tm.median / steps,
            "deterministic": len({(r.metrics["travel_time"], r.metrics["steps"]) for r in res}) == 1,
            "fast_path": bool(res[-1].extra.get("fast_path"))}


def _same(a, b) -> bool:
    """Identical runs (timings aside): metrics, events, every recorded array, obstacle tracks."""
    import numpy as np

    def strip(m):
        return json.dumps({k: v for k, v in m.items() if k not in TIMING})

    if strip(a.metrics) != strip(b.metrics) or json.dumps(a.events) != json.dumps(b.events):
        return False
    for key in a.steps:
        if key != "step_ms" and not np.array_equal(a.steps[key], b.steps[key], equal_nan=a.steps[key].dtype.kind == "f"):
            return False
    return np.array_equal(a.obstacles, b.obstacles)


def run(quick: bool, out: dict) -> list[Table]:
    from eadfa_cli.world import load_world

    runs = 5
    names = [PROFILED] if quick else scenarios()
    planners = ("ea-dfa", "dwa") if quick else PLANNERS
    cols = [("scenario", "scenario", "s"), ("planner", "planner", "s"), ("outcome", "outcome", "s"),
            ("travel_s", "sim s", "f1"), ("steps", "steps", "d"), ("median_s", "wall median ms", "ms"),
            ("range", "min–max ms", "range_ms"), ("rate", "sim s / wall s", "f0"),
            ("rate_range", "min–max", "range_f0"), ("vs_target", "/ target 1000", "x"),
            ("us_per_step", "µs/step all-in", "f1"), ("kernel_ms", "rollout kernel ms/step", "f3"),
            ("scoring_ms", "scoring+move ms/step", "f3"), ("loop_ms", "rest of loop ms/step", "f3"),
            ("py_rate", "Python path sim s / wall s", "f0"), ("py_step_ms", "Python evaluate ms/step", "f3"),
            ("py_loop_ms", "Python rest of loop ms/step", "f3"), ("speedup", "fast / Python", "x"),
            ("identical", "identical", "s")]
    table = Table("Whole runs: simulated seconds per wall second (simulate() incl. global plan; numba warm)", cols)
    for name in names:
        for planner in planners:
            fast_scn, _raw, grid, _ = load_world(name, ["sim.fast=true"], {"planner": planner})
            py_scn, _raw, _grid, _ = load_world(name, ["sim.fast=false"], {"planner": planner})
            assert fast_scn.planner == planner
            f = _measure_path(fast_scn, grid, runs)
            p = _measure_path(py_scn, grid, runs)
            m = f["result"].metrics
            tm = f["timing"]
            table.rows.append({
                "scenario": name, "planner": planner, "outcome": m["outcome"], "travel_s": m["travel_time"],
                "steps": m["steps"], "median_s": tm.median, "range": (tm.lo, tm.hi),
                "rate": f["rate"], "rate_range": f["rate_range"], "vs_target": f["rate"] / TARGET,
                "us_per_step": f["us_per_step"], "step_ms": f["step_ms"], "kernel_ms": f["kernel_ms"],
                "scoring_ms": f["scoring_ms"], "loop_ms": f["loop_ms"],
                "kernel_calls_per_step": f["kernel_calls_per_step"], "timing": tm.as_dict(),
                "deterministic": f["deterministic"] and p["deterministic"], "fast_path": f["fast_path"],
                "py_rate": p["rate"], "py_rate_range": p["rate_range"], "py_us_per_step": p["us_per_step"],
                "py_step_ms": p["step_ms"], "py_kernel_ms": p["kernel_ms"], "py_scoring_ms": p["scoring_ms"],
                "py_loop_ms": p["loop_ms"], "py_timing": p["timing"].as_dict(),
                "speedup": p["timing"].median / tm.median,
                "identical": "yes" if _same(f["result"], p["result"]) else "NO",
            })
    profiles = {}
    for planner in planners[:1] if quick else planners:
        scn, _raw, grid, _ = load_world(PROFILED, [], {"planner": planner})
        profiles[planner] = _profile(scn, grid)
    out["profiles_30x30_s2"] = profiles
    prof_cols = [("planner", "planner", "s"), ("function", "function (top 10 by own time)", "s"),
                 ("calls", "calls", "d"), ("tottime_s", "own ms", "ms"), ("cumtime_s", "cumulative ms", "ms"),
                 ("share", "own % of run", "pct")]
    prof_table = Table(f"cProfile of one {PROFILED} run, fast path (profiler overhead inflates Python-heavy code)",
                       prof_cols)
    for planner, pr in profiles.items():
        for r in pr["top_tottime"]:
            prof_table.rows.append({"planner": planner, **r, "share": r["tottime_s"] / pr["wall_s_profiled"]})
        prof_table.notes.append(f"{planner}: profiled wall {pr['wall_s_profiled']:.2f} s for {pr['steps']} steps.")
    table.notes += [
        f"{runs} timed simulate() calls after 1 warm-up, per scenario, planner and path, in one process (numba "
        "kernels loaded from the warm cache by the warm-up); sim s = metrics['travel_time'] (steps × dt); "
        "µs/step all-in = wall median / steps (global plan included).",
        "Fast path (sim.fast = true, the default): rollout kernel = dwa_rollouts calls (timed in an extra "
        "untimed-for-the-rate run, wrapper ≈ 0.2 µs/call, dispatch and result boxing included); scoring+move = the "
        "rest of metrics['step_ms']: numpy's arctan2 for the heading term and kernels.step.fused_step (scoring, "
        "choice, record, move, obstacle states, gaps); rest of loop = local goals, contacts, clocks, global plan.",
        "Python path (sim.fast = false, the reference the fast path is tested against): evaluate = "
        "LocalPlanner.evaluate (rollouts + plugins + normalisation + choice); rest of loop = obstacle states, "
        "move, gaps, recording, contacts, clocks, global plan. identical = the two paths' runs agree in every "
        "metric, event and recorded array (timings aside).",
        ("--quick: 30×30 S2 only, ea-dfa and dwa, ea-dfa profiled only. " if quick else "")
        + f"Target (issue 5): ≥ {TARGET:.0f} sim s per wall s on 30×30 S2 with ea-dfa.",
    ]
    return [table, prof_table]
