"""The fast path (``sim.fast``, numba ``kernels/step.py``) against its twin, the Python path
(``LocalPlanner.evaluate`` + the plugins + the loop's move/obstacle/gap code): whole runs must be
identical to the last bit in every metric and every recorded array, timings aside."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from eadfa_cli.bundled import bundled_scenarios
from eadfa_cli.sim import simulate
from eadfa_cli.world import load_world

SCENARIOS = sorted(bundled_scenarios())
PLANNERS = ("ea-dfa", "ea-dfa+", "dwa")
TIMING = {"compute_s", "step_ms"}


def run(name, planner, *sets, seed=None, fast=True):
    scn, _, grid, _ = load_world(name, [*sets, f"sim.fast={'true' if fast else 'false'}"], {"planner": planner})
    assert scn.sim.fast is fast
    return simulate(scn, grid, seed=seed)


def assert_same_run(a, b):
    ma = {k: v for k, v in a.metrics.items() if k not in TIMING}
    mb = {k: v for k, v in b.metrics.items() if k not in TIMING}
    assert json.dumps(ma) == json.dumps(mb)  # repr of every float, so -0.0 != 0.0 too
    assert list(a.steps) == list(b.steps)
    for key in a.steps:
        x, y = a.steps[key], b.steps[key]
        assert x.dtype == y.dtype and x.shape == y.shape, key
        if key != "step_ms":
            assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), (key, int(np.argmin(
                (x == y) | (np.isnan(x) & np.isnan(y)) if x.dtype.kind == "f" else x == y)))
            assert np.array_equal(np.signbit(x), np.signbit(y)) if x.dtype.kind == "f" else True, key
    assert a.obstacles.dtype == b.obstacles.dtype and a.obstacles.shape == b.obstacles.shape
    assert np.array_equal(a.obstacles, b.obstacles)
    assert len(a.global_paths) == len(b.global_paths)
    for p, q in zip(a.global_paths, b.global_paths):
        assert np.array_equal(p, q)
    assert json.dumps(a.events) == json.dumps(b.events)
    assert a.obstacle_sizes == b.obstacle_sizes and a.config == b.config and a.seed == b.seed


def both(name, planner, *sets, seed=None):
    ref = run(name, planner, *sets, seed=seed, fast=False)
    fast = run(name, planner, *sets, seed=seed, fast=True)
    assert ref.metrics["steps"] > 0
    assert ref.extra["fast_path"] is False and fast.extra["fast_path"] is True
    assert_same_run(ref, fast)
    return ref, fast


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("name", SCENARIOS)
def test_bundled_scenarios_default_seed(name, planner):
    both(name, planner)


@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("name", SCENARIOS)
def test_bundled_scenarios_jittered(name, planner, seed):
    both(name, planner, "sim.jitter=true", seed=seed)


@pytest.mark.parametrize("form", ["endpoint", "trajectory"])
@pytest.mark.parametrize("planner", ["ea-dfa", "ea-dfa+", "dwa"])
@pytest.mark.parametrize("name", ["paper-20x20-s2", "paper-30x30-s2"])
def test_other_safety_forms(name, planner, form):
    both(name, planner, f'local_planner.safety_form="{form}"')


@pytest.mark.parametrize("sets", [
    ('local_planner.rho_mode="per-candidate"',),
    ('local_planner.rho_mode="per-candidate"', 'local_planner.weighting="fixed"'),
    ('local_planner.weighting="adaptive-1"',),
    ('local_planner.weighting="adaptive-3"', "local_planner.weighting_params={k = 2.5, rho_th = 0.3}"),
    ('local_planner.predictive_footprints="velocity"', 'local_planner.dynamic_obstacles="predictive"'),
    ("local_planner.goal_speed_cap=false",),
    ("local_planner.weights={heading = 0.0, safety = 0.1, velocity = 0.2}",),
    ("local_planner.weights={velocity = 0.2, heading = 0.05}",),
    ("local_planner.weights={safety = 0.3, heading = 0.05, velocity = 0.2}", 'local_planner.rho_mode="per-candidate"'),
    ("local_planner.saturation=false", 'local_planner.saturation_reference="gap"'),
    ("sim.stop_on_collision=true",),
    ('local_planner.initial_heading="target"', "local_planner.turn_in_place_deg=60.0"),
])
def test_switches(sets):
    both("paper-30x30-s2", "ea-dfa", *sets, "sim.jitter=true", seed=3)


def test_record_growth_beyond_the_first_allocation():
    # a dwa deadlock lasting long enough to need more rows than the first 4096 (sim.max_time
    # large, the deadlock clock off): the record doubles and stays identical
    ref, fast = both("paper-20x20-s1", "dwa", "sim.max_time=450", "sim.deadlock_time=1000",
                     "sim.no_progress_time=1000")
    assert ref.metrics["steps"] > 4096


def test_a_run_that_starts_at_the_target_records_nothing_alike():
    scn, _, grid, _ = load_world("paper-20x20-s1", [], {"planner": "ea-dfa"})
    data = scn.model_dump()
    # a start within the goal tolerance of the target: zero steps, empty float arrays
    data["start"] = (scn.goal[0] + 0.05, scn.goal[1])
    out = []
    for fast in (False, True):
        s2 = type(scn).model_validate({**data, "sim": {**data["sim"], "fast": fast}})
        out.append(simulate(s2, grid))
    assert out[0].metrics["steps"] == 0 and out[1].extra["fast_path"]
    assert_same_run(*out)


def test_a_third_party_evaluator_takes_the_python_path():
    from eadfa_cli import registry
    from eadfa_cli.local_planner import LocalPlanner
    from eadfa_cli.plugin_api import Evaluator

    @registry.register("evaluator", "test-fast-path-progress")
    class Progress(Evaluator):
        def raw(self, cands, ctx):
            return -np.hypot(ctx.goal[0] - cands.end[:, 0], ctx.goal[1] - cands.end[:, 1])

    try:
        sets = ["local_planner.weights={heading = 0.05, safety = 0.1, velocity = 0.2, test-fast-path-progress = 0.01}"]
        scn, _, grid, _ = load_world("paper-20x20-s2", sets, {"planner": "ea-dfa"})
        assert LocalPlanner(scn.local_planner, scn.robot, grid).fast_params() is None
        a = run("paper-20x20-s2", "ea-dfa", *sets, fast=True)
        b = run("paper-20x20-s2", "ea-dfa", *sets, fast=False)
        assert a.extra["fast_path"] is False  # sim.fast = true, yet the Python path
        assert_same_run(a, b)
        # and the plugin really counts: the run differs from the built-in terms alone
        c = run("paper-20x20-s2", "ea-dfa", fast=True)
        assert not np.array_equal(a.steps["x"][:50], c.steps["x"][:50]) or a.metrics != c.metrics
    finally:
        registry.unregister("evaluator", "test-fast-path-progress")


def test_a_third_party_weighting_takes_the_python_path():
    from eadfa_cli import registry
    from eadfa_cli.local_planner import LocalPlanner
    from eadfa_cli.plugin_api import Weighting

    @registry.register("weighting", "test-fast-path-double")
    class Double(Weighting):
        def beta(self, beta0, rho):
            return 2.0 * beta0

    try:
        sets = ['local_planner.weighting="test-fast-path-double"']
        scn, _, grid, _ = load_world("paper-20x20-s2", sets, {"planner": "ea-dfa"})
        assert LocalPlanner(scn.local_planner, scn.robot, grid).fast_params() is None
        a = run("paper-20x20-s2", "ea-dfa", *sets)
        assert a.extra["fast_path"] is False
        assert_same_run(a, run("paper-20x20-s2", "ea-dfa", *sets, fast=False))
    finally:
        registry.unregister("weighting", "test-fast-path-double")


def test_fast_switch_is_not_part_of_the_config_hash():
    from eadfa_cli.config import config_hash
    from eadfa_cli.loading import load_scenario

    a, _ = load_scenario("paper-30x30-s2", ["sim.fast=true"])
    b, _ = load_scenario("paper-30x30-s2", ["sim.fast=false"])
    assert a.sim.fast and not b.sim.fast
    assert config_hash(a) == config_hash(b)


# ---- the pieces, on their own


def test_parameter_and_record_layouts_are_the_kernels_literal_indices():
    from eadfa_cli.kernels import step

    fp = ("res", "ox", "oy", "a_v", "a_w", "dt", "radius", "d_sat", "beta0", "k", "rho_th", "turn_limit",
          "turn_speed", "pause_radius", "weight_0", "weight_1", "weight_2")
    ip = ("safety_form", "goal_speed_cap", "turn_in_place", "weighting", "predictive_fallback", "n_eval",
          "eval_0", "eval_1", "eval_2", "heading", "rho_per_candidate")
    rec_f = ("t", "x", "y", "theta", "v", "w", "goal_x", "goal_y", "beta", "rho", "gap_static", "gap_dynamic",
             "rho_x", "rho_y", "heading", "safety", "velocity", "G", "step_ms")
    assert step.FP_NAMES == fp and step.IP_NAMES == ip and step.REC_F == rec_f
    assert step.REC_I == ("k", "n_cand", "n_adm", "chosen")


def test_pairwise_sum_is_numpys_sum_to_the_last_bit():
    from eadfa_cli.kernels.step import pairwise_sum

    rng = np.random.default_rng(5)
    for n in [*range(0, 140), 255, 256, 257, 1000, 1031, 5000]:
        a = rng.standard_normal(n) * 10.0 ** rng.uniform(-6, 6, n)
        assert pairwise_sum(a, 0, n) == a.sum()
        if n > 5:
            assert pairwise_sum(a, 3, n - 5) == a[3:n - 2].sum()
        mask = rng.random(n) < 0.6
        packed = a[mask].copy()
        assert pairwise_sum(packed, 0, len(packed)) == float(a[mask].sum())


def test_obstacle_positions_match_the_python_motions():
    from eadfa_cli.config import ObstacleConfig
    from eadfa_cli.kernels.step import obstacle_states
    from eadfa_cli.obstacles import build_obstacles, obstacle_arrays, state_arrays

    cfgs = [ObstacleConfig(kind="linear", start=(1.0, 2.0), velocity=(0.3, -0.1), stop_at=(4.0, 1.0)),
            ObstacleConfig(kind="linear", start=(1.0, 2.0), velocity=(0.0, 0.0)),
            ObstacleConfig(kind="linear", start=(5.0, 5.0), velocity=(-0.2, 0.25), stop_time=7.5, start_time=2.0),
            ObstacleConfig(kind="pingpong", points=[(3.5, 6.0), (13.5, 6.0)], speed=0.2, size=0.6),
            ObstacleConfig(kind="pingpong", points=[(3.0, 3.0), (3.0, 3.0)], speed=0.2),
            ObstacleConfig(kind="waypoints", points=[(1, 1), (4, 1), (4, 4), (4, 4), (1.5, 2.5)], speed=0.37),
            ObstacleConfig(kind="waypoints", points=[(1, 1), (4, 1), (4, 5)], speed=0.5, loop=False, start_time=3.0)]
    obstacles = build_obstacles(cfgs, 7, True, 0.1, 0.05)
    of, legs = obstacle_arrays(obstacles)
    dyn = np.zeros((5, len(obstacles)))
    for t in [0.0, 0.1, 1.0, 2.0, 2.05, 3.3, 7.5, 7.6, 19.9, 20.0, 33.7, 61.2, 100.0, 1234.5, *np.arange(0, 80, 0.1)]:
        obstacle_states(of, legs, float(t), dyn)
        ref = np.array(state_arrays(obstacles, float(t)))
        assert np.array_equal(dyn, ref), t


def _random_states(rng, grid, n):
    free = np.argwhere(grid.occ == 0)
    for _ in range(n):
        r, c = free[rng.integers(len(free))]
        x, y = grid.cell_centre(int(c), int(r))
        x += rng.uniform(-0.45, 0.45)
        y += rng.uniform(-0.45, 0.45)
        yield (x, y, rng.uniform(-math.pi, math.pi), rng.choice([0.0, rng.uniform(0, 0.8)]),
               rng.choice([0.0, rng.uniform(-0.7, 0.7)]))


@pytest.mark.parametrize("sets", [
    (), ('local_planner.dynamic_obstacles="predictive"',), ('local_planner.safety_form="endpoint"',),
    ('local_planner.safety_form="trajectory"', 'local_planner.dynamic_obstacles="predictive"'),
    ('local_planner.rho_mode="per-candidate"', "local_planner.turn_in_place_deg=45.0"),
])
def test_single_steps_match_evaluate_including_the_fallbacks(sets):
    from eadfa_cli.local_planner import LocalPlanner

    scn, _, grid, _ = load_world("paper-20x20-s2", list(sets), {"planner": "ea-dfa"})
    lp = LocalPlanner(scn.local_planner, scn.robot, grid)
    rng = np.random.default_rng(11)
    n_fallback = n_brake = 0
    for state in _random_states(rng, grid, 150):
        k = int(rng.integers(0, 4))
        # squares near the robot (some on top of it: nothing admissible), moving toward it or not
        dyn = tuple(np.array(a, dtype=np.float64) for a in (
            state[0] + rng.uniform(-1.5, 1.5, k), state[1] + rng.uniform(-1.5, 1.5, k),
            rng.uniform(-0.4, 0.4, k), rng.uniform(-0.4, 0.4, k), np.full(k, 0.4)))
        goal = (state[0] + rng.uniform(-4, 4), state[1] + rng.uniform(-4, 4))
        target = (float(scn.goal[0]), float(scn.goal[1]))
        rho_point = (state[0] + rng.uniform(-2, 2), state[1] + rng.uniform(-2, 2))
        ref, _, _ = lp.evaluate(state, goal, target, dyn, rho_point)
        got = lp.evaluate_fast(state, goal, target, dyn, rho_point)
        assert got == ref, (state, dyn)
        n_fallback += ref.index >= 0 and ref.n_admissible == 0
        n_brake += ref.index < 0
    assert n_brake + n_fallback > 0  # the no-admissible branches were exercised


def test_runs_without_the_jit_too():
    """NUMBA_DISABLE_JIT=1: the kernels as plain Python give the same short run on both paths."""
    code = (
        "import json, numpy as np\n"
        "from eadfa_cli.world import load_world\n"
        "from eadfa_cli.sim import simulate\n"
        "out = []\n"
        "for fast in ('true', 'false'):\n"
        "    scn, _, grid, _ = load_world('paper-20x20-s2', ['sim.max_time=1.5', 'sim.fast=' + fast,\n"
        "                                 'local_planner.dynamic_obstacles=\"predictive\"'], {'planner': 'ea-dfa+'})\n"
        "    r = simulate(scn, grid)\n"
        "    out.append([r.metrics['steps'], r.metrics['final_pose'], r.steps['x'].tolist(),\n"
        "                r.steps['G'].tolist(), r.obstacles.tolist()])\n"
        "print(json.dumps(out))\n")
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    fast, ref = json.loads(res.stdout)
    assert fast[0] == 15 and fast == ref
