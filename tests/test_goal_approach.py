"""ea-dfa+'s rules from the generated block worlds (docs/dynamic-scenes.md): near the Target the
robot turns onto it in place (``local_planner.face_goal_deg``); while only oncoming squares are
near, the braking check measures the walls (``local_planner.brake_for_oncoming = false``); and a
replan round the moving squares keeps a square the robot is pressed against blocked
(``sim.goals.grid_with_obstacles``)."""

from __future__ import annotations

import math

import numpy as np

from eadfa_cli.config import Scenario
from eadfa_cli.kernels.layouts import CANDIDATE, OBSTACLE_STATE, REASONS, SCORING, one
from eadfa_cli.kernels.scoring import assess
from eadfa_cli.loading import load_scenario
from eadfa_cli.sim.goals import grid_with_obstacles
from eadfa_cli.types import Grid


def room(n):
    occ = np.zeros((n, n), np.uint8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 1
    return Grid(occ=occ, res=1.0)


def scoring(face_deg=None, radius=1.5, oncoming=False):
    return one(SCORING, safety_form=1, d_sat=0.6, a_v=0.2, a_w=math.radians(50), dt=0.1, w_max=math.radians(40),
               goal_speed_cap=False, turn_in_place=False, turn_limit=0.0, turn_speed=0.1, rho_per_candidate=False,
               least_bad_fallback=False, reach=2.4, face_radius=radius if face_deg else 0.0,
               face_limit=math.radians(face_deg or 0.0), face_horizon=3.0, walls_only_oncoming=oncoming)


def cands(vs, static_gap=2.0, dynamic_gap=2.0):
    """Candidates for a robot at (5, 5) facing +x: speeds, or (v, w) pairs (w in rad/s)."""
    pairs = [p if isinstance(p, tuple) else (p, 0.0) for p in vs]
    c = np.zeros(len(pairs), CANDIDATE)
    for i, (v, w) in enumerate(pairs):
        c[i]["v"], c[i]["w"], c[i]["end_x"], c[i]["end_y"] = v, w, 5.0 + 3 * v, 5.0
        c[i]["static_gap"], c[i]["dynamic_gap"] = static_gap, dynamic_gap
        c[i]["end_gap"] = c[i]["min_gap"] = min(static_gap, dynamic_gap)
        c[i]["first_contact"] = -1 if min(static_gap, dynamic_gap) > 0 else 3
    return c


def run_assess(c, sc, goal=(8.0, 5.0), d_goal=10.0, dyn=None):
    occ = np.zeros((10, 10), np.uint8)
    dyn = np.zeros(0, OBSTACLE_STATE) if dyn is None else dyn
    reason, _, _ = assess(occ, 1.0, 0.0, 0.0, sc, np.zeros(1, np.int64), c, 5.0, 5.0, 0.0, goal[0], goal[1],
                          d_goal, 5.0, 5.0, dyn)
    return [REASONS[r] for r in reason]


def reasons(vs, goal, d_goal, face_deg=45.0, radius=1.5):
    """The reasons ``assess`` gives the candidates ``vs`` with the face rule."""
    return run_assess(cands(vs), scoring(face_deg, radius), goal, d_goal)


def square(x, y, vx, vy):
    out = np.zeros(1, OBSTACLE_STATE)
    out[0]["x"], out[0]["y"], out[0]["vx"], out[0]["vy"], out[0]["half"] = x, y, vx, vy, 0.4
    return out


def test_face_goal_stops_the_robot_near_the_target_until_it_faces_the_local_goal():
    turning = "near the Target: turning onto it in place"
    left, right = (0.0, 0.3), (0.0, -0.3)
    # the local goal 1 m to the left (90 deg off, more than 45) and the Target 1 m away (within
    # 1.5 m): only the window's slowest speed turning left (toward it) stays admissible
    assert reasons([left, right, (0.0, 0.0), (0.1, 0.3), (0.2, 0.0)], (5.0, 6.0), 1.0) == \
        ["", turning, turning, turning, turning]
    assert reasons([(0.28, 0.3), (0.3, 0.3), (0.28, -0.3)], (5.0, 6.0), 1.0) == ["", turning, turning]  # moving: it slows
    # it turns at least fast enough to face it within the 3 s horizon, (pi / 2) / 3 = 0.524 rad/s
    assert reasons([(0.0, 0.05), (0.0, 0.3), (0.0, 0.6)], (5.0, 6.0), 1.0) == [turning, turning, ""]
    # the window turns toward it at up to 0.6 rad/s, but that turn would touch: no change, so a
    # polygon robot whose corner would swing into a wall is not held on the spot
    c = cands([(0.0, 0.05), (0.0, 0.6), (0.2, 0.0)])
    c[1]["min_gap"] = c[1]["static_gap"] = c[1]["end_gap"] = -0.01
    c[1]["first_contact"] = 4
    assert run_assess(c, scoring(45.0), (5.0, 6.0), 1.0) == ["", "contact along the rollout", ""]
    # no admissible candidate turns toward it (a corner of a polygon robot would touch): no change
    assert reasons([(0.0, 0.0), (0.1, -0.3)], (5.0, 6.0), 1.0) == ["", ""]
    # 40 deg off (atan2(0.839, 1)): within the limit, nothing changes; 50 deg off: it turns
    assert reasons([left, (0.2, 0.0)], (6.0, 5.0 + math.tan(math.radians(40))), 1.3) == ["", ""]
    assert reasons([left, (0.2, 0.0)], (6.0, 5.0 + math.tan(math.radians(50))), 1.3) == ["", turning]
    # the Target 1.6 m away (beyond face_goal_radius) or the rule off: nothing changes
    assert reasons([left, (0.2, 0.0)], (5.0, 6.0), 1.6) == ["", ""]
    assert reasons([left, (0.2, 0.0)], (5.0, 6.0), 1.0, face_deg=None) == ["", ""]


def _run(face_deg):
    from eadfa_cli.sim import simulate

    data = load_scenario(None, ["planner=ea-dfa+"])[0].model_dump()
    data["local_planner"]["face_goal_deg"] = face_deg
    # the Target 0.5 m from the east wall (0.1 m to spare for the 0.8 m robot), reached diagonally
    data.update(start=[1.5, 1.5], goal=[6.5, 5.5], obstacles=[])
    data["sim"]["max_time"] = 60.0
    return simulate(Scenario.model_validate(data), room(8))


def test_a_goal_beside_a_wall_is_reached_by_turning_onto_it():
    # ea-dfa+ without the rule veers away from the wall beside the Target, misses it and circles
    # in the corner until the time runs out; with it, it stops within 1.5 m, faces the Target and reaches
    without = _run(None)
    assert without.metrics.outcome == "timeout"
    run = _run(45.0)
    assert run.metrics.outcome == "reached"
    assert run.metrics.collisions.static == 0
    s = run.steps
    near = np.hypot(s["x"] - 6.5, s["y"] - 5.5) < 1.5
    assert (s["v"][near] < 0.1).any()  # it slowed to turn near the Target
    assert (s["chosen"] >= 0).all()


def test_the_braking_check_measures_the_walls_while_only_oncoming_squares_are_near():
    brake = "cannot brake before the obstacle"
    # 0.5 m/s needs 0.5^2 / (2 * 0.2) = 0.625 m to stop: the square's predicted gap of 0.3 m is
    # too short, the walls' 1.0 m is not
    c = cands([0.3, 0.5], static_gap=1.0, dynamic_gap=0.3)  # 0.3 m/s needs 0.225 m: admissible either way
    coming = square(7.0, 5.0, -0.3, 0.0)  # 2 m ahead (within reach 2.4 + 0.4), driving at the robot
    going = square(7.0, 5.0, 0.3, 0.0)  # the same square driving away
    assert run_assess(c, scoring(), dyn=coming) == ["", brake]  # the rule off: as before
    assert run_assess(c, scoring(oncoming=True), dyn=coming) == ["", ""]
    assert run_assess(c, scoring(oncoming=True), dyn=going) == ["", brake]
    # one oncoming and one receding square near: the check measures both, as before
    both = np.concatenate([coming, square(5.0, 7.0, 0.3, 0.0)])
    assert run_assess(c, scoring(oncoming=True), dyn=both) == ["", brake]
    # an oncoming square beyond reach (4 m) leaves the check as it was
    assert run_assess(c, scoring(oncoming=True), dyn=square(9.0, 5.0, -0.3, 0.0)) == ["", brake]
    # the walls still count, and a rollout touching the square is never admissible
    assert run_assess(cands([0.5], static_gap=0.5, dynamic_gap=1.0), scoring(oncoming=True), dyn=coming) == [brake]
    touching = cands([0.3], static_gap=1.0, dynamic_gap=-0.1)
    assert run_assess(touching, scoring(oncoming=True), dyn=coming) == ["contact along the rollout"]


def _corridor_run(brake_for_oncoming):
    from eadfa_cli.sim import simulate

    occ = np.ones((5, 16), np.uint8)
    occ[1:4, 1:15] = 0  # a corridor 3 m wide, y 1-4
    data = load_scenario(None, ["planner=ea-dfa+"])[0].model_dump()
    data["local_planner"]["brake_for_oncoming"] = brake_for_oncoming
    # a square drives along the corridor's centre line at the robot, 0.25 m/s
    data.update(start=[14.5, 2.5], goal=[1.5, 2.5],
                obstacles=[{"kind": "linear", "start": [3.0, 2.5], "velocity": [0.25, 0.0], "stop_at": [15.0, 2.5]}])
    data["sim"]["max_time"] = 80.0
    return simulate(Scenario.model_validate(data), Grid(occ=occ, res=1.0))


def test_a_robot_steps_aside_from_an_oncoming_square_instead_of_waiting_in_its_lane():
    # braking for the square too, the robot slows to a stop in its lane and is run over standing
    before = _corridor_run(True).metrics
    assert before.reached and before.collisions.dynamic_standing == 1
    # braking for the walls only while the square comes at it, it keeps moving and passes beside it
    after = _corridor_run(False).metrics
    assert after.reached and after.collisions.static == 0 and after.collisions.dynamic == 0


def test_a_replan_keeps_the_square_the_robot_is_pressed_against_blocked():
    grid = room(8)
    sq = np.zeros(1, OBSTACLE_STATE)
    sq[0]["x"], sq[0]["y"], sq[0]["half"] = 3.6, 3.5, 0.4  # covers x 3.2-4.0, y 3.1-3.9: cells (3, 3) and (4, 3)
    x, y = 3.5, 4.42  # the robot (radius 0.4) 0.12 m above it; its disc touches the cells of rows 3 and 4
    occ = grid_with_obstacles(grid, sq, x, y, 0.4).occ
    assert occ[3, 3] == 1 and occ[3, 4] == 1  # the square's cells stay blocked though the robot touches them
    assert occ[4, 3] == 0  # the robot's own cell stays free
    assert occ[3, 2] == 0 and occ[4, 4] == 0  # what the robot touches that no square covers stays free
    assert grid.cell_centre(*grid.world_to_cell(x, y)) == (3.5, 4.5)  # where that replan starts
    # the robot's centre in a cell a square covers: that cell stays free, so a replan can start
    occ = grid_with_obstacles(grid, sq, 3.6, 3.5, 0.4).occ
    assert occ[3, 3] == 0 and occ[3, 4] == 1


def test_goal_visibility_near_keeps_a_transition_point_until_the_next_one_is_in_sight():
    from eadfa_cli.config import LocalPlannerConfig
    from eadfa_cli.sim.goals import LocalGoalTracker

    grid = room(8)
    grid.occ[3, 4] = 1  # a block x 4-5, y 3-4
    path = np.array([[6.5, 4.5], [3.5, 4.5], [3.5, 1.5]])  # P2 lies behind the block from the east
    x, y = 4.3, 4.45  # 0.8 m from P1 (within switch_radius 1 m); the line to P2 crosses the block

    def local_goal(near):
        cfg = LocalPlannerConfig(goal_visibility=True, goal_visibility_near=near)
        return LocalGoalTracker(path, grid, cfg, lambda *a: path).goal(x, y, 0.0, np.zeros(0, OBSTACLE_STATE), [])

    assert local_goal(False) == (3.5, 1.5)  # within switch_radius: passed, though P2 cannot be seen
    assert local_goal(True) == (3.5, 4.5)  # kept until P2 is in sight
    x, y = 3.6, 4.2  # from here P2 is in sight (the line stays west of x = 4): passed either way
    assert local_goal(True) == (3.5, 1.5)


def test_braking_for_the_walls_alone_needs_a_predictor_that_moves_the_squares():
    from eadfa_cli.config import LocalPlannerConfig, RobotConfig
    from eadfa_cli.local_planner import LocalPlanner

    def rule(**kw):
        lp = LocalPlanner(LocalPlannerConfig(brake_for_oncoming=False, **kw), RobotConfig(), room(8))
        return bool(lp.scoring[0]["walls_only_oncoming"])

    # squares seen where they stand (the paper's method) never come nearer in a rollout: the braking
    # check is all that keeps the robot off one, so it stays
    assert rule(dynamic_obstacles="predictive") and not rule(dynamic_obstacles="current")
    assert not rule(dynamic_obstacles="ignore") and rule(predictor="constant-velocity-growing")
