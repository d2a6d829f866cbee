"""Benchmark 4: whole runs, simulated seconds per wall second, for every bundled paper scenario
(configs/scenarios/paper-*.toml) with the ea-dfa and dwa planners.

One run = ``simulate(scn, grid)`` exactly as ``eadfa simulate`` calls it (global plan included),
in-process with the numba kernels already loaded (the warm-up run loads them from the warm cache).
The per-step split comes from an extra, untimed run with ``dwa_rollouts`` wrapped by a timer:
kernel time per step vs the rest of ``LocalPlanner.evaluate`` (Python/numpy scoring) vs the rest of
the simulation loop outside ``evaluate``. A cProfile of one 30×30 S2 run per planner gives the top
functions (also in the JSON).
"""

from __future__ import annotations

import cProfile
import io
import pstats
import time

from .common import ROOT, Table, measure

PLANNERS = ("ea-dfa", "dwa")
PROFILED = "paper-30x30-s2"
TARGET = 1000.0  # issue 5: >= 1000 simulated s per wall s on 30x30 S2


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

    ro.dwa_rollouts = timed_dwa_rollouts  # LocalPlanner imports it from the module at each call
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


def run(quick: bool, out: dict) -> list[Table]:
    from eadfa_cli.commands._common import load_world
    from eadfa_cli.sim import simulate

    runs = 5
    names = [PROFILED] if quick else scenarios()
    cols = [("scenario", "scenario", "s"), ("planner", "planner", "s"), ("outcome", "outcome", "s"),
            ("travel_s", "sim s", "f1"), ("steps", "steps", "d"), ("median_s", "wall median ms", "ms"),
            ("range", "min–max ms", "range_ms"), ("rate", "sim s / wall s", "f0"),
            ("rate_range", "min–max", "range_f0"), ("vs_target", "/ target 1000", "x"),
            ("step_ms", "evaluate ms/step", "f3"), ("kernel_ms", "kernel ms/step", "f3"),
            ("scoring_ms", "scoring ms/step", "f3"), ("loop_ms", "rest of loop ms/step", "f3")]
    table = Table("Whole runs: simulated seconds per wall second (simulate() incl. global plan; numba warm)", cols)
    for name in names:
        for planner in PLANNERS:
            scn, _raw, grid, _ = load_world(name, [], {"planner": planner})
            assert scn.planner == planner
            res = []
            tm, _ = measure(lambda res=res, scn=scn, grid=grid: res.append(simulate(scn, grid)), runs)
            m = res[-1].metrics
            rates = [m["travel_time"] / t for t in tm.times]
            km, kwall, ks, kcalls = _kernel_split(scn, grid)
            steps = max(km["steps"], 1)
            step_ms = km["step_ms"]
            kernel_ms = 1e3 * ks / steps
            table.rows.append({
                "scenario": name, "planner": planner, "outcome": m["outcome"], "travel_s": m["travel_time"],
                "steps": m["steps"], "median_s": tm.median, "range": (tm.lo, tm.hi),
                "rate": m["travel_time"] / tm.median, "rate_range": (min(rates), max(rates)),
                "vs_target": m["travel_time"] / tm.median / TARGET,
                "step_ms": step_ms, "kernel_ms": kernel_ms, "scoring_ms": step_ms - kernel_ms,
                "loop_ms": 1e3 * (kwall - step_ms * 1e-3 * steps) / steps,
                "kernel_calls_per_step": kcalls / steps, "timing": tm.as_dict(),
                "deterministic": len({(r.metrics["travel_time"], r.metrics["steps"]) for r in res}) == 1,
            })
    profiles = {}
    for planner in PLANNERS[:1] if quick else PLANNERS:
        scn, _raw, grid, _ = load_world(PROFILED, [], {"planner": planner})
        profiles[planner] = _profile(scn, grid)
    out["profiles_30x30_s2"] = profiles
    prof_cols = [("planner", "planner", "s"), ("function", "function (top 10 by own time)", "s"),
                 ("calls", "calls", "d"), ("tottime_s", "own ms", "ms"), ("cumtime_s", "cumulative ms", "ms"),
                 ("share", "own % of run", "pct")]
    prof_table = Table(f"cProfile of one {PROFILED} run (profiler overhead inflates Python-heavy code)", prof_cols)
    for planner, p in profiles.items():
        for r in p["top_tottime"]:
            prof_table.rows.append({"planner": planner, **r, "share": r["tottime_s"] / p["wall_s_profiled"]})
        prof_table.notes.append(f"{planner}: profiled wall {p['wall_s_profiled']:.2f} s for {p['steps']} steps.")
    table.notes += [
        f"{runs} timed simulate() calls after 1 warm-up, per scenario and planner, in one process (numba kernels "
        "loaded from the warm cache by the warm-up); sim s = metrics['travel_time'] (steps × dt).",
        "evaluate ms/step = metrics['step_ms'] (LocalPlanner.evaluate); kernel = dwa_rollouts calls inside it "
        "(timed in an extra untimed-for-the-rate run, wrapper overhead ≈ 0.2 µs/call); scoring = the rest of "
        "evaluate (evaluators, normalisation, weighting, choice); rest of loop = the simulation loop outside "
        "evaluate (obstacle states, contact checks, recording, deadlock clocks, global plan) per step.",
        ("--quick: 30×30 S2 only, ea-dfa profiled only. " if quick else "") + f"Target (issue 5): ≥ {TARGET:.0f} sim s per wall s on 30×30 S2.",
    ]
    return [table, prof_table]
