"""The first run: which kernels compile, the note that says so, and compile time kept out of a
run's compute_s and step_ms (eadfa_cli/warmup.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import replace

import pytest
from conftest import ROOT, eadfa_cmd

from eadfa_cli import warmup

# cheap units to compile for real in a fresh cache (under a second each)
SMALL = ("path-shape", "clearance-field")

PROBE = """
import json, signal, sys
from eadfa_cli import interrupts, warmup
signal.signal(signal.SIGTERM, interrupts.on_sigterm)  # as eadfa's main installs it
from eadfa_cli.commands._common import prepare_kernels, set_verbosity
units = {units!r}
before = warmup.cold(units)
set_verbosity(False, True)
prepare_kernels(units, jobs={jobs})
print(json.dumps({{"before": before, "after": warmup.cold(units)}}))
"""


def _probe(cache: str, jobs: int) -> tuple[dict, list[str]]:
    code = PROBE.format(units=list(SMALL), jobs=jobs)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300,
                       env={**os.environ, "NUMBA_CACHE_DIR": cache})
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.splitlines()[-1]), r.stderr.splitlines()


def test_cold_says_what_would_compile_and_the_note_appears_only_then(tmp_path):
    cache = str(tmp_path / "numba-cache")
    doc, err = _probe(cache, jobs=2)  # two cold units: compiled at once in two forked workers
    assert doc == {"before": list(SMALL), "after": []}
    expected = warmup.estimate_s(list(SMALL), 2)
    assert err[0] == f"eadfa: compiling kernels, once, ~{expected} s"
    assert [line.split(":")[1].strip() for line in err[1:]] == [f"kernels {u}" for u in SMALL]
    assert all(" compiled in " in line for line in err[1:])
    doc, err = _probe(cache, jobs=2)  # another process: numba's cache holds them now
    assert doc == {"before": [], "after": []}
    assert err and not any("compiling" in line for line in err) and all(" loaded in " in line for line in err)


def test_compile_workers_take_the_default_sigterm_and_leave_ctrl_c_to_the_parent():
    """The pool ends its idle workers with SIGTERM: a worker that kept eadfa's handler printed a
    traceback each on a cold first run."""
    import multiprocessing as mp
    import signal

    from eadfa_cli import interrupts

    old = signal.signal(signal.SIGTERM, interrupts.on_sigterm)
    try:
        with mp.get_context("fork").Pool(1, warmup._worker_signals) as pool:
            handlers = pool.map(signal.getsignal, [signal.SIGTERM, signal.SIGINT])
    finally:
        signal.signal(signal.SIGTERM, old)
    assert handlers == [signal.SIG_DFL, signal.SIG_IGN]


LOAD_PROBE = """
import json
from eadfa_cli import warmup
from eadfa_cli.kernels.field import square_distance_sq
from eadfa_cli.kernels.path_stats import path_shape
report = warmup.ensure({units!r}, jobs=2, load=False)
print(json.dumps({{"report": report, "cold": warmup.cold({units!r}),
                   "loaded": [len(k.signatures) for k in (path_shape, square_distance_sq)]}}))
"""


def test_load_false_fills_the_cache_and_loads_nothing_here(tmp_path):
    """A sweep's parent with workers: it compiles what is cold (in forked workers) and loads
    nothing itself; with a warm cache it does nothing at all."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}

    def probe():
        r = subprocess.run([sys.executable, "-c", LOAD_PROBE.format(units=list(SMALL))], capture_output=True,
                           text=True, cwd=ROOT, timeout=300, env=env)
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout.splitlines()[-1])

    cold = probe()
    assert sorted(cold["report"]) == sorted(SMALL) and all(how == "compiled" for how, _ in cold["report"].values())
    assert cold["cold"] == [] and cold["loaded"] == [0, 0]  # compiled by the workers, not loaded here
    warm = probe()
    assert warm == {"report": {}, "cold": [], "loaded": [0, 0]}


def test_estimate_is_the_longest_worker_when_the_costliest_group_goes_first(monkeypatch):
    monkeypatch.setattr(warmup, "_can_fork", lambda: True)
    monkeypatch.setattr(warmup, "NUMBA_START_S", 0.5)
    costs = {"astar": 3.0, "stages": 4.0, "clearance": 2.0, "line-of-sight": 4.5, "clearance-field": 1.0}
    for name, c in costs.items():
        monkeypatch.setitem(warmup.UNITS, name, replace(warmup.UNITS[name], cost_s=c))
    units = list(costs)
    # groups: geometry (clearance + line-of-sight: 6.5, one worker: they share helpers), stages 4,
    # astar 3, field 1. One worker: 0.5 + 14.5 = 15; two: geometry, field (7.5) | stages, astar (7)
    # -> 0.5 + 7.5 = 8; four: the geometry group alone, 0.5 + 6.5 = 7
    assert warmup._batches(units) == [("clearance", "line-of-sight"), ("stages",), ("astar",), ("clearance-field",)]
    assert [warmup.estimate_s(units, j) for j in (1, 2, 4)] == [15, 8, 7]
    assert warmup.estimate_s(["astar", "clearance"], 2) == 4  # 0.5 + max(3, 2)
    assert warmup.estimate_s([], 2) == 0


def test_unknown_unit_and_unit_of():
    assert warmup.unit_of("stages.path_stage") == "stages"
    assert warmup.unit_of("stages.relax") == "stages"  # a Python entry that calls the unit's kernel
    with pytest.raises(KeyError, match="no warm-up unit compiles kernel 'stages.nothing'"):
        warmup.unit_of("stages.nothing")
    with pytest.raises(KeyError, match="unknown warm-up unit"):
        warmup.ensure(["nothing"])


RUN = """
import gc, json, sys
from numba.core.dispatcher import Dispatcher
from eadfa_cli import warmup
from eadfa_cli.sim import simulate
from eadfa_cli.world import load_world

def overloads():
    return {{f"{{d.py_func.__module__}}.{{d.py_func.__qualname__}}": sorted(map(str, d.overloads))
            for d in gc.get_objects() if isinstance(d, Dispatcher) and d.py_func.__module__.startswith("eadfa_cli")}}

scn, _, grid = load_world("paper-20x20-s2", {overrides!r} + ["sim.max_time=4"], {{}})
warmup.ensure(warmup.units_for(scn, loop=True))
before = overloads()
simulate(scn, grid)
print(json.dumps({{k: v for k, v in overloads().items() if v != before.get(k, [])}}))
"""


@pytest.mark.parametrize("overrides", [['planner="ea-dfa+"', 'robot.model="jackal"'],
                                       ['planner="dwa"', 'global_planner.optimizers=["line-of-sight"]']],
                         ids=["ea-dfa+-polygon", "dwa-line-of-sight"])
def test_a_run_calls_no_kernel_its_warm_up_did_not_load(overrides):
    """What ``units_for`` loads before the clock is every kernel signature the run then calls,
    whatever the planner, robot shape or optimiser chain (a fresh process: nothing else loaded)."""
    r = subprocess.run([sys.executable, "-c", RUN.format(overrides=overrides)], capture_output=True, text=True,
                       cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.splitlines()[-1]) == {}


def test_warm_up_time_is_not_counted_in_compute_s_or_step_ms(monkeypatch):
    """A slow warm-up (as a compile is) happens before the run's clock starts."""
    from eadfa_cli.sim import simulate
    from eadfa_cli.world import load_world

    scn, _, grid = load_world("paper-20x20-s1", ["sim.max_time=2"], {})
    unit = warmup.UNITS["control-step"]

    def slow():
        time.sleep(1.0)
        unit.warm()

    monkeypatch.setitem(warmup.UNITS, "control-step", replace(unit, warm=slow))
    monkeypatch.setattr(warmup, "_done", set())
    t0 = time.perf_counter()
    run = simulate(scn, grid)
    assert time.perf_counter() - t0 >= 1.0  # the slow warm-up did run
    # counted, the second would be in compute_s, and in step_ms 1000 ms / 20 steps = 50 ms
    assert run.metrics.steps == 20 and run.metrics.compute_s < 0.8 and run.metrics.step_ms < 20.0


def test_eadfa_warm_reports_every_group(tmp_path):
    """``eadfa warm`` on a warm cache: every group loads; on stderr one line each, then the total."""
    r = subprocess.run([*eadfa_cmd(), "warm"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0 and r.stdout == ""
    lines = r.stderr.splitlines()
    groups = [line.split(":")[1].strip() for line in lines[:-1] if "compiled" in line]
    assert [g for g in groups if g in warmup.UNITS] == [g for g in warmup.UNITS if g in groups]
    assert set(groups) == set(warmup.UNITS)
    assert lines[-1].startswith(f"eadfa: {len(warmup.UNITS)} kernel groups ready in ")
    q = subprocess.run([*eadfa_cmd(), "warm", "-q"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert q.returncode == 0 and q.stderr == ""


@pytest.mark.slow
def test_first_plan_says_it_compiles_and_gives_the_warm_plan(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    args = [*eadfa_cmd(), "plan", "paper-20x20-s1", "--json"]
    cold = subprocess.run(args, capture_output=True, text=True, cwd=ROOT, env=env, timeout=900)
    warm = subprocess.run(args, capture_output=True, text=True, cwd=ROOT, env=env, timeout=900)
    assert cold.stderr.startswith("eadfa: compiling kernels, once, ~") and warm.stderr == ""
    a, b = json.loads(cold.stdout), json.loads(warm.stdout)
    assert a["path"] == b["path"] and [s["length"] for s in a["stages"]] == [s["length"] for s in b["stages"]]


CALL_ACROSS_FILES = """
import json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
from kpkg.clearance import nearby_dynamic
from kpkg.layouts import OBSTACLE_STATE
dyn = np.zeros(1, OBSTACLE_STATE)
dyn[0]["x"], dyn[0]["y"], dyn[0]["half"] = 3.0, 4.0, 0.5
# the square is 4.5 m from the origin: within reach 5.0
print(json.dumps(int(nearby_dynamic(0.0, 0.0, 5.0, 1.0, dyn, 1, np.zeros((0, 1, 2))).shape[0])))
"""


def test_a_cached_kernel_recompiles_when_a_helper_in_another_file_changes(tmp_path):
    """numba stamps a cached kernel with its own file only; ``clearance.nearby_dynamic`` calls
    ``geometry.point_box_dist``, so without the digest of all kernel files in the stamp the
    second run below loads the first run's machine code and still counts the square."""
    pkg = tmp_path / "kpkg"
    pkg.mkdir()
    src = ROOT / "eadfa_cli" / "kernels"
    for f in src.glob("*.py"):
        (pkg / f.name).write_text(f.read_text())

    def run() -> int:
        r = subprocess.run([sys.executable, "-c", CALL_ACROSS_FILES, str(tmp_path)], capture_output=True,
                           text=True, timeout=300, env={k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"})
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout.splitlines()[-1])

    assert run() == 1
    assert list(pkg.glob("__pycache__/clearance.nearby_dynamic*.nbi"))  # cached, not only compiled
    geometry = pkg / "geometry.py"
    text = geometry.read_text()
    body = "    return math.sqrt(dx * dx + dy * dy)\n"
    assert text.count(body) >= 1
    geometry.write_text(text.replace(body, "    return 100.0 + math.sqrt(dx * dx + dy * dy)\n", 1))
    assert run() == 0
