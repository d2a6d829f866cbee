"""Benchmark 4: whole runs, simulated seconds per wall second, for every bundled paper scenario
(configs/scenarios/paper-*.toml) with the ea-dfa, ea-dfa+ and dwa planners.

One run = ``simulate(scn, grid)`` exactly as ``eadfa simulate`` calls it (global plan included),
in-process with the numba kernels already loaded (the warm-up run loads them from the warm cache).
The per-step split comes from an extra, untimed run with ``dwa_rollouts`` wrapped by a timer:
rollout-kernel time per step vs the rest of the timed step (the scorer's kernels, the weighting,
the record row, the world's advance) vs the rest of the simulation loop. A cProfile of one 30×30
S2 run per planner gives the top functions (also in the JSON).
"""

from __future__ import annotations

import cProfile
import io
import pstats
import time

from .common import ROOT, Table, measure

PLANNERS = ("ea-dfa", "ea-dfa+", "dwa")
PROFILED = "paper-30x30-s2"
TARGET = 1000.0  # issue 5: >= 1000 simulated s per wall s on 30x30 S2 (ea-dfa)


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

    # LocalPlanner looks it up in the module when it is built (once per run)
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
    return {"wall_s_profiled": wall, "steps": r.metrics.steps, "top_tottime": by_tot, "top_cumtime": by_cum,
            "pstats_text": buf.getvalue()}


def _measure(scn, grid, runs: int) -> dict:
    """Timed runs of one scenario/planner and the per-step split."""
    from eadfa_cli.sim import simulate

    res = []
    tm, _ = measure(lambda: res.append(simulate(scn, grid)), runs)
    m = res[-1].metrics
    km, kwall, ks, kcalls = _kernel_split(scn, grid)
    steps = max(km.steps, 1)
    step_ms = km.step_ms
    kernel_ms = 1e3 * ks / steps
    return {"result": res[-1], "timing": tm, "rate": m.travel_time / tm.median,
            "rate_range": (min(m.travel_time / t for t in tm.times), max(m.travel_time / t for t in tm.times)),
            "step_ms": step_ms, "kernel_ms": kernel_ms, "scoring_ms": step_ms - kernel_ms,
            "loop_ms": 1e3 * (kwall - step_ms * 1e-3 * steps) / steps, "kernel_calls_per_step": kcalls / steps,
            "us_per_step": 1e6 * tm.median / steps,
            "deterministic": len({(r.metrics.travel_time, r.metrics.steps) for r in res}) == 1}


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
            ("scoring_ms", "scoring+move ms/step", "f3"), ("loop_ms", "rest of loop ms/step", "f3")]
    table = Table("Whole runs: simulated seconds per wall second (simulate() incl. global plan; numba warm)", cols)
    for name in names:
        for planner in planners:
            scn, _raw, grid = load_world(name, [], {"planner": planner})
            assert scn.planner == planner
            f = _measure(scn, grid, runs)
            m = f["result"].metrics
            tm = f["timing"]
            table.rows.append({
                "scenario": name, "planner": planner, "outcome": m.outcome, "travel_s": m.travel_time,
                "steps": m.steps, "median_s": tm.median, "range": (tm.lo, tm.hi),
                "rate": f["rate"], "rate_range": f["rate_range"], "vs_target": f["rate"] / TARGET,
                "us_per_step": f["us_per_step"], "step_ms": f["step_ms"], "kernel_ms": f["kernel_ms"],
                "scoring_ms": f["scoring_ms"], "loop_ms": f["loop_ms"],
                "kernel_calls_per_step": f["kernel_calls_per_step"], "timing": tm.as_dict(),
                "deterministic": f["deterministic"],
            })
    profiles = {}
    for planner in planners[:1] if quick else planners:
        scn, _raw, grid = load_world(PROFILED, [], {"planner": planner})
        profiles[planner] = _profile(scn, grid)
    out["profiles_30x30_s2"] = profiles
    prof_cols = [("planner", "planner", "s"), ("function", "function (top 10 by own time)", "s"),
                 ("calls", "calls", "d"), ("tottime_s", "own ms", "ms"), ("cumtime_s", "cumulative ms", "ms"),
                 ("share", "own % of run", "pct")]
    prof_table = Table(f"cProfile of one {PROFILED} run (profiler overhead inflates Python-heavy code)",
                       prof_cols)
    for planner, pr in profiles.items():
        for r in pr["top_tottime"]:
            prof_table.rows.append({"planner": planner, **r, "share": r["tottime_s"] / pr["wall_s_profiled"]})
        prof_table.notes.append(f"{planner}: profiled wall {pr['wall_s_profiled']:.2f} s for {pr['steps']} steps.")
    table.notes += [
        f"{runs} timed simulate() calls after 1 warm-up, per scenario, planner and path, in one process (numba "
        "kernels loaded from the warm cache by the warm-up); sim s = metrics.travel_time (steps × dt); "
        "µs/step all-in = wall median / steps (global plan included).",
        "rollout kernel = dwa_rollouts calls (timed in an extra untimed-for-the-rate run, wrapper ≈ 0.2 µs/call, "
        "dispatch and result boxing included); scoring+move = the rest of metrics.step_ms: the scorer's kernels "
        "(kernels/scoring.py assess and choose), the weighting plugin, the record row and kernels/world.py advance "
        "(move, obstacle states, gaps); rest of loop = local goals, contacts, clocks, global plan.",
        ("--quick: 30×30 S2 only, ea-dfa and dwa, ea-dfa profiled only. " if quick else "")
        + f"Target (issue 5): ≥ {TARGET:.0f} sim s per wall s on 30×30 S2 with ea-dfa.",
    ]
    return [table, prof_table]
