"""Seeded perturbations of the robot's start pose and sensing (``eadfa_cli/sim/perturb.py``): off by
default, each from its own stream of the seed, and a sample for a planner blind to the squares."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eadfa_cli.config import SimConfig
from eadfa_cli.kernels.layouts import OBSTACLE_STATE
from eadfa_cli.results import run_record, with_arrays
from eadfa_cli.sim import simulate
from eadfa_cli.sim.perturb import exact, obstacle_sensor, sensed_at, start_pose
from eadfa_cli.world import load_world

SCEN = "paper-20x20-s2"
SHORT = ("sim.jitter=true", "sim.max_time=12.0")  # 120 steps are enough to see a run diverge


def run(*sets, seed=0):
    scn, _, grid = load_world(SCEN, [*SHORT, *sets], {})
    return scn, grid, simulate(scn, grid, seed=seed)


def test_off_by_default():
    sim = SimConfig()
    assert (sim.jitter_start_pos, sim.jitter_start_heading_deg, sim.sensing_noise) == (0.0, 0.0, 0.0)
    assert start_pose(sim, (1.5, 2.5), 7) == (1.5, 2.5, 0.0)
    assert obstacle_sensor(sim, 7) is exact


def test_start_pose_draws_stay_in_bounds_and_follow_the_seed():
    sim = SimConfig(jitter_start_pos=0.2, jitter_start_heading_deg=10.0)
    poses = np.array([start_pose(sim, (1.5, 2.5), s) for s in range(200)])
    assert np.all(np.abs(poses[:, 0] - 1.5) <= 0.2) and np.all(np.abs(poses[:, 1] - 2.5) <= 0.2)
    assert np.all(np.abs(poses[:, 2]) <= math.radians(10.0))
    assert poses[:, 0].std() > 0.05 and poses[:, 2].std() > 0.05  # they do spread
    assert start_pose(sim, (1.5, 2.5), 3) == start_pose(sim, (1.5, 2.5), 3)
    # the heading's draw does not depend on whether the position is jittered too
    heading_only = SimConfig(jitter_start_heading_deg=10.0)
    assert start_pose(heading_only, (1.5, 2.5), 3)[2] == start_pose(sim, (1.5, 2.5), 3)[2]


def test_a_planner_blind_to_the_squares_gets_a_sample_from_the_start_jitter():
    # dwa does not perceive the squares: obstacle jitter alone repeats one run for every seed
    blind = [run('planner="dwa"', seed=s)[2] for s in (0, 1)]
    assert np.array_equal(blind[0].steps["x"], blind[1].steps["x"])
    start = ("sim.jitter_start_pos=0.1", "sim.jitter_start_heading_deg=5.0")
    a, b, a2 = (run('planner="dwa"', *start, seed=s)[2] for s in (0, 1, 0))
    assert not np.array_equal(a.steps["x"], b.steps["x"])
    assert np.array_equal(a.steps["x"], a2.steps["x"])  # seeded
    x0, y0 = a.steps["x"][0], a.steps["y"][0]
    assert 0 < math.hypot(x0 - 1.5, y0 - 2.5) <= 0.1 * math.sqrt(2)
    # the obstacles' own draws are untouched by the start's stream
    assert np.array_equal(a.obstacles, blind[0].obstacles)


def test_sensing_noise_changes_what_the_planner_reads_not_where_the_squares_are():
    dyn = np.zeros(3, OBSTACLE_STATE)
    dyn["x"], dyn["half"] = [1.0, 2.0, 3.0], 0.4
    sense = obstacle_sensor(SimConfig(sensing_noise=0.05), 5)
    seen = sense(dyn)
    assert not np.array_equal(seen["x"], dyn["x"]) and np.array_equal(seen["half"], dyn["half"])
    assert np.array_equal(dyn["x"], [1.0, 2.0, 3.0])  # the true states are not touched
    assert np.all(np.abs(seen["x"] - dyn["x"]) < 0.05 * 6)
    # a replay of step k draws what the run's k-th read drew
    steps = [sense(dyn) for _ in range(3)]
    assert np.array_equal(sensed_at(SimConfig(sensing_noise=0.05), 5, dyn, 3)["y"], steps[2]["y"])

    # the square of 20x20 S2 comes near the robot from t ~ 15 s: from there the two runs part
    scn, grid, noisy = run("sim.sensing_noise=0.3", "sim.max_time=20.0", seed=0)
    _, _, clean = run("sim.max_time=20.0", seed=0)
    assert np.array_equal(noisy.obstacles, clean.obstacles)
    assert np.array_equal(noisy.steps["w"][:100], clean.steps["w"][:100])
    assert not np.array_equal(noisy.steps["w"], clean.steps["w"])


@pytest.mark.parametrize("k", [160, 190])  # steps where the noise changes the choice (see above)
def test_a_noisy_step_is_re_evaluated_exactly(k):
    from eadfa_cli.render.run import explain_step

    scn, grid, r = run("sim.sensing_noise=0.3", "sim.max_time=20.0", seed=0)
    rec = with_arrays(run_record(r, scn, "map"))
    dec, ex, _ = explain_step(rec, scn, grid, k)
    assert dec.v == pytest.approx(rec["steps"]["v"][k], abs=1e-12)
    assert dec.w == pytest.approx(rec["steps"]["w"][k], abs=1e-12)
