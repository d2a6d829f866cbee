"""Predictor plugins on a hand-built scene (gaps worked out by hand), the dynamic_obstacles mapping,
and the perturbed true motion the predictors are judged against."""

from __future__ import annotations

import numpy as np
import pytest
from reference_world import SQUARE

from eadfa_cli.config import LocalPlannerConfig, RobotConfig, SimConfig
from eadfa_cli.kernels.layouts import OBSTACLE_STATE
from eadfa_cli.local_planner import LocalPlanner
from eadfa_cli.obstacles import build_obstacles
from eadfa_cli.sim.perturb import motion_warp
from eadfa_cli.types import Grid


def open_grid(n=20):
    occ = np.zeros((n, n), np.uint8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 1
    return Grid(occ=occ, res=1.0)


def standing_gap(vx: float, **lp) -> float:
    """The robot (radius 0.4) standing at (5, 10); a square of side 0.8 at (6.5, 10) moving at vx:
    the least gap to it of the rollout (v, w) = (0, 0) over 3 s (gaps are exact below 1.6 m)."""
    planner = LocalPlanner(LocalPlannerConfig(**lp), RobotConfig(), open_grid())
    dyn = np.zeros(1, OBSTACLE_STATE)
    dyn[SQUARE][0] = (6.5, 10.0, vx, 0.0, 0.4)
    cands, _ = planner.rollouts((5.0, 10.0, 0.0, 0.0, 0.0), dyn)
    c = cands[(cands["v"] == 0.0) & (cands["w"] == 0.0)][0]
    return float(c["dynamic_gap"])


def test_each_predictor_sees_an_oncoming_square_where_it_says():
    # present gap 6.5 - 0.4 - 5 - 0.4 = 0.7 m; at 0.2 m/s toward the robot, after 3 s: 0.1 m
    assert standing_gap(-0.2, predictor="current") == pytest.approx(0.7)
    assert standing_gap(-0.2, predictor="constant-velocity") == pytest.approx(0.1)
    # the half side grows by 0.02 m/s * 3 s = 0.06 m: 0.1 - 0.06 = 0.04 m
    assert standing_gap(-0.2, predictor="constant-velocity-growing", predictor_params={"grow": 0.02}) \
        == pytest.approx(0.04)
    assert standing_gap(-0.2, predictor="none") == pytest.approx(1.6, abs=1e-5)  # not seen: the gap cap
    # a square moving away: the prediction alone sees it at 0.72 m after the first 0.1 s; with its
    # present footprint (the default) it still blocks at 0.7 m
    assert standing_gap(0.2, predictor="constant-velocity", predictor_params={"present": False}) \
        == pytest.approx(0.72)
    assert standing_gap(0.2, predictor="constant-velocity") == pytest.approx(0.7)


@pytest.mark.parametrize("mode, footprints, name, present", [
    ("ignore", "both", "none", False), ("current", "both", "current", False),
    ("predictive", "both", "constant-velocity", True), ("predictive", "velocity", "constant-velocity", False)])
def test_dynamic_obstacles_names_a_predictor(mode, footprints, name, present):
    lp = LocalPlanner(LocalPlannerConfig(dynamic_obstacles=mode, predictive_footprints=footprints), RobotConfig(),
                      open_grid(8))
    assert lp.predictor.plugin_name == name and lp.both_footprints == present


def test_an_unknown_predictor_is_named_in_the_error():
    from eadfa_cli.errors import PluginError

    with pytest.raises(PluginError, match="constant-velocity"):
        LocalPlanner(LocalPlannerConfig(predictor="constant-velocty"), RobotConfig(), open_grid(8))


def test_perturbed_motion_keeps_the_path_but_not_the_timing():
    from eadfa_cli.config import ObstacleConfig

    line = [ObstacleConfig(kind="linear", start=(2.0, 3.0), velocity=(0.3, 0.4))]  # 0.5 m/s along (0.6, 0.8)
    assert motion_warp(SimConfig(), 0, 1, 100.0) is None  # off by default: every run as before
    stopped = build_obstacles(line, 0, False, 0, 0)
    from dataclasses import replace

    stopped = replace(stopped, warp=motion_warp(SimConfig(motion_stop=1.0), 7, 1, 100.0))
    s = stopped.states(50.0)[0]
    assert (s["x"], s["y"], s["vx"], s["vy"]) == (2.0, 3.0, 0.0, 0.0)  # stands still in every interval
    warp = motion_warp(SimConfig(motion_stop=0.3, motion_speed=0.5), 7, 1, 100.0)
    moved = replace(build_obstacles(line, 0, False, 0, 0), warp=warp)
    track = moved.track(np.arange(0.0, 60.0, 0.5))[:, 0]
    along = (track[:, 0] - 2.0) / 0.6
    assert np.allclose(track[:, 1], 3.0 + 0.8 * along)  # on its line
    assert np.all(np.diff(along) >= -1e-12)  # never backwards
    # distance covered = 0.5 m/s * the clock: each 2 s interval at rate 0 or 1 +- 0.5
    rates = np.diff(warp[0, :, 1]) / 2.0
    assert np.all((rates == 0.0) | ((rates >= 0.5) & (rates <= 1.5))) and (rates == 0.0).any()
    assert along[-1] == pytest.approx(0.5 * np.interp(59.5, warp[0, :, 0], warp[0, :, 1]))  # d = speed * tau


def test_truth_sees_a_square_stop_where_constant_velocity_sees_it_come_on():
    from eadfa_cli.config import ObstacleConfig

    # the robot (radius 0.4) stands at (5, 10); a square of side 0.8 drives at it from (7.5, 10)
    # at 0.5 m/s and stops at (6.5, 10) after 2 s. Rollout (0, 0) over 3 s, least gap to it:
    # truth 6.5 - 0.4 - 5 - 0.4 = 0.7 m; constant velocity 7.5 - 1.5 - 0.4 - 5.4 = 0.2 m
    line = [ObstacleConfig(kind="linear", start=(7.5, 10.0), velocity=(-0.5, 0.0), stop_at=(6.5, 10.0))]
    obstacles = build_obstacles(line, 0, False, 0, 0)

    def gap(t, **lp):
        planner = LocalPlanner(LocalPlannerConfig(**lp), RobotConfig(), open_grid())
        planner.begin(obstacles)
        dyn = obstacles.states(t)
        planner.observe(t, dyn)
        cands, _ = planner.rollouts((5.0, 10.0, 0.0, 0.0, 0.0), dyn)
        return float(cands[(cands["v"] == 0.0) & (cands["w"] == 0.0)][0]["dynamic_gap"])

    assert gap(0.0, predictor="truth") == pytest.approx(0.7)
    assert gap(0.0, predictor="constant-velocity") == pytest.approx(0.2)
    assert gap(1.0, predictor="truth") == pytest.approx(0.7)  # at 7.0 now, still stopping at 6.5
    assert gap(1.0, predictor="constant-velocity") == pytest.approx(-0.3)  # 7.0 - 1.5 = 5.5: overlaps the robot
    # the present footprint counts too (the truth's default, as constant velocity's): a square
    # moving away from 5.9 at 0.5 m/s is seen where it stands, 0.1 m off
    away = build_obstacles([ObstacleConfig(kind="linear", start=(5.9, 10.0), velocity=(0.5, 0.0))], 0, False, 0, 0)
    planner = LocalPlanner(LocalPlannerConfig(predictor="truth"), RobotConfig(), open_grid())
    planner.begin(away)
    planner.observe(0.0, away.states(0.0))
    cands, _ = planner.rollouts((5.0, 10.0, 0.0, 0.0, 0.0), away.states(0.0))
    assert float(cands[(cands["v"] == 0.0) & (cands["w"] == 0.0)][0]["dynamic_gap"]) == pytest.approx(0.1)


def test_truth_outside_a_simulation_says_so():
    from eadfa_cli.errors import PluginError

    planner = LocalPlanner(LocalPlannerConfig(predictor="truth"), RobotConfig(), open_grid())
    dyn = np.zeros(1, OBSTACLE_STATE)
    dyn[SQUARE][0] = (6.5, 10.0, -0.2, 0.0, 0.4)
    with pytest.raises(PluginError, match="needs the run's obstacles"):
        planner.rollouts((5.0, 10.0, 0.0, 0.0, 0.0), dyn)


def test_a_table_of_constant_velocity_centres_gives_the_constant_velocity_rollouts_to_the_bit():
    from eadfa_cli.plugin_api import Predictor

    class TableCV(Predictor):  # mode 3, its table the centre + velocity * t of each square
        mode = 3
        present = True

        def centres(self, dyn, times):
            return np.stack([np.column_stack([o["x"] + o["vx"] * times, o["y"] + o["vy"] * times]) for o in dyn])

    rng = np.random.default_rng(3)
    occ = open_grid().occ.copy()
    occ[8:12, 9] = 1  # a wall for the static search as well
    grid = Grid(occ=occ, res=1.0)
    cv = LocalPlanner(LocalPlannerConfig(predictor="constant-velocity"), RobotConfig(), grid)
    table = LocalPlanner(LocalPlannerConfig(predictor="constant-velocity"), RobotConfig(), grid)
    table.predictor, table.dyn_mode = TableCV(), 3
    for _ in range(20):
        dyn = np.zeros(4, OBSTACLE_STATE)
        dyn["x"], dyn["y"] = rng.uniform(3.0, 9.0, 4), rng.uniform(7.0, 13.0, 4)
        dyn["vx"], dyn["vy"] = rng.uniform(-0.5, 0.5, 4), rng.uniform(-0.5, 0.5, 4)
        dyn["half"], dyn["disc"] = 0.4, [False, True, False, True]
        state = (5.0 + rng.uniform(-0.5, 0.5), 10.0 + rng.uniform(-0.5, 0.5), rng.uniform(-3, 3), 0.3, 0.1)
        a, _ = cv.rollouts(state, dyn)
        b, _ = table.rollouts(state, dyn)
        assert a.tobytes() == b.tobytes()
    # a centre the table moves (here: the first square 1 m to the side at every pose) moves the gaps
    moved = TableCV()
    moved.centres = lambda dyn, times: TableCV.centres(moved, dyn, times) + np.array([0.0, 1.0])
    table.predictor = moved
    assert table.rollouts(state, dyn)[0].tobytes() != cv.rollouts(state, dyn)[0].tobytes()
    # a table of the wrong shape is the plugin's error, said as such
    from eadfa_cli.errors import PluginError

    moved.centres = lambda dyn, times: np.zeros((len(dyn), 3, 2))
    with pytest.raises(PluginError, match=r"centres\(\) returned shape \(4, 3, 2\), not \(4, 31, 2\)"):
        table.rollouts(state, dyn)


def test_a_truth_run_is_re_evaluated_exactly():
    from eadfa_cli.render.run import Replay, explain_step
    from eadfa_cli.results import run_record, with_arrays
    from eadfa_cli.sim import simulate
    from eadfa_cli.world import load_world

    # 30x30 S1: its squares come near enough in 30 s that a replay reading the truth 0.5 s late
    # chooses otherwise at 8 steps
    scn, _, grid = load_world("paper-30x30-s1", ["planner=ea-dfa+", "local_planner.predictor=truth",
                                                 "sim.max_time=30.0"], {})
    r = simulate(scn, grid, seed=0)
    rec = with_arrays(run_record(r, scn, "map"))
    replay = Replay(rec, scn, grid)
    got = [replay.explain(k)[0] for k in range(len(rec["steps"]["v"]))]
    assert [(d.v, d.w) for d in got] == list(zip(rec["steps"]["v"], rec["steps"]["w"]))
    assert explain_step(rec, scn, grid, 200)[0].w == rec["steps"]["w"][200]


def test_the_documented_predictors_run():
    """The examples of docs/recovery-and-predictors.md ("Writing a predictor"), as written."""
    from pathlib import Path

    from doc_blocks import fenced_blocks

    page = (Path(__file__).resolve().parents[1] / "docs" / "recovery-and-predictors.md").read_text(encoding="utf-8")
    section = page[page.index("## Writing a predictor"):page.index("## Writing a recovery behaviour")]
    blocks = fenced_blocks(section, "python")
    assert len(blocks) == 2
    for code in blocks:
        exec(compile(code, "docs/recovery-and-predictors.md", "exec"), {})
    # half speed: the square 0.7 m off, coming at 0.2 m/s, is seen at 0.1 m/s: 0.7 - 0.3 = 0.4 m
    assert standing_gap(-0.2, predictor="half-speed") == pytest.approx(0.4)
    # stops soon: it comes on for 1 s only: 0.7 - 0.2 = 0.5 m
    assert standing_gap(-0.2, predictor="stops-soon") == pytest.approx(0.5)
