"""ea-dfa+'s rules beyond the paper, one by one: goal visibility, the replan round moving squares,
turning toward a goal behind, escaping a contact."""

from __future__ import annotations

import numpy as np
from reference_world import SQUARE

from eadfa_cli.config import LocalPlannerConfig, RobotConfig
from eadfa_cli.kernels.layouts import OBSTACLE_STATE
from eadfa_cli.loading import parse_override, planner_preset
from eadfa_cli.local_planner import LocalPlanner
from eadfa_cli.sim.goals import advance_goal, grid_with_obstacles
from eadfa_cli.types import Grid

NO_DYN = np.zeros(0, OBSTACLE_STATE)


def open_grid(n=12):
    occ = np.zeros((n, n), np.uint8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 1
    return occ


def test_passed_transition_point_is_kept_while_the_next_one_is_behind_a_wall():
    # path (1,1) -> (5,1) -> (5,9); the robot at (6,2) is "past" P1 along the incoming segment
    path = np.array([[1.0, 1.0], [5.0, 1.0], [5.0, 9.0]])
    assert advance_goal(path, 1, 6.0, 2.0, 1.0) == 2  # SPEC §5.3 rule alone advances
    assert advance_goal(path, 1, 6.0, 2.0, 1.0, visible=lambda p: False) == 1
    assert advance_goal(path, 1, 6.0, 2.0, 1.0, visible=lambda p: True) == 2
    # near P1 the switch radius still advances, seen or not
    assert advance_goal(path, 1, 5.0, 1.5, 1.0, visible=lambda p: False) == 2


def test_replan_grid_blocks_the_squares_but_not_the_robot():
    grid = Grid(occ=open_grid(), res=1.0)
    dyn = np.zeros(2, OBSTACLE_STATE)
    dyn[SQUARE][0], dyn[SQUARE][1] = (5.5, 5.5, 0.0, 0.0, 0.4), (2.2, 2.2, 0.0, 0.0, 0.4)
    g2 = grid_with_obstacles(grid, dyn, 2.5, 2.5, 0.4)
    assert g2.occ[5, 5] == 1 and g2.occ[5, 4] == 0
    assert g2.occ[2, 2] == 0  # the square at (2.2, 2.2) overlaps the robot's own cell: kept free
    assert grid.occ[5, 5] == 0  # the static grid is untouched


def planner(**lp):
    grid = Grid(occ=open_grid(20), res=1.0)
    return LocalPlanner(LocalPlannerConfig(**lp), RobotConfig(), grid), grid


def test_a_goal_behind_the_robot_is_met_by_turning_slowly():
    lp, _ = planner(turn_in_place_deg=90.0, turn_speed=0.1)
    state = (10.0, 10.0, 0.0, 0.3, 0.0)  # heading east at 0.3 m/s
    dec, ex, _ = lp.explain(state, (5.0, 10.0), (5.0, 10.0), NO_DYN, (10.0, 10.0))
    window_min = float(ex.v.min())
    assert dec.v <= max(0.1, window_min) + 1e-12
    off, _ = planner()
    dec2 = off.decide(state, (5.0, 10.0), (5.0, 10.0), NO_DYN, (10.0, 10.0))
    assert dec2.v > dec.v  # without the rule it keeps its speed


def test_a_robot_already_touching_moves_out_instead_of_freezing():
    lp, grid = planner(dynamic_obstacles="predictive")
    # standing against the top border wall (y = 19), 0.05 m inside it, facing east along it:
    # every rollout starts in contact and the first poses of all are equally deep
    state = (10.0, 18.65, 0.0, 0.0, 0.0)
    dec, ex, _ = lp.explain(state, (15.0, 18.0), (15.0, 18.0), NO_DYN, (10.0, 18.65))
    assert not ex.admissible.any()
    assert dec.v > 0.0 and dec.w < 0.0  # moves off, turning away from the wall (the old ranking took v = 0)


def test_ea_dfa_plus_preset_switches_the_rules_on_and_ea_dfa_does_not():
    lp = planner_preset("ea-dfa+")["local_planner"]
    assert lp["goal_visibility"] and lp["replan_around_obstacles"] and lp["turn_in_place_deg"] == 90.0
    rules = {"goal_visibility", "replan_around_obstacles", "turn_in_place_deg"}
    for name in ("ea-dfa", "dwa"):
        assert not rules & set(planner_preset(name)["local_planner"])
    assert LocalPlannerConfig().goal_visibility is False and LocalPlannerConfig().turn_in_place_deg is None


def test_set_accepts_a_json_object_as_written_by_sweeps():
    keys, value = parse_override('local_planner.weights={"heading": 0.1, "safety": 0.2, "velocity": 0.2}')
    assert keys == ["local_planner", "weights"] and value == {"heading": 0.1, "safety": 0.2, "velocity": 0.2}
    assert parse_override("a.b={heading=0.1}")[1] == {"heading": 0.1}
