"""The DWA scorer (``kernels/scoring.py``): values computed by hand from SPEC §4, and the kernels
against their readable twin ``reference_step.py`` on random steps (to 1e-12, not bit for bit)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference_step as ref

from eadfa_cli.config import LocalPlannerConfig, RobotConfig
from eadfa_cli.kernels.layouts import CANDIDATE, OBSTACLE_STATE, REASONS, SCORING, one
from eadfa_cli.kernels.scoring import assess, choose, occupancy
from eadfa_cli.local_planner import LocalPlanner
from eadfa_cli.types import Grid

NO_SQUARES = np.zeros(0, OBSTACLE_STATE)
HEADING, SAFETY, VELOCITY = 0, 1, 2


def cands(*rows, **common):
    """Candidates from dicts of CANDIDATE fields; unset fields take ``common`` or harmless values."""
    base = dict(v=0.0, w=0.0, end_x=0.0, end_y=0.0, end_theta=0.0, end_gap=2.0, min_gap=2.0, static_gap=2.0,
                dynamic_gap=2.0, first_contact=-1)
    out = np.zeros(len(rows), CANDIDATE)
    for i, r in enumerate(rows):
        for k, v in {**base, **common, **r}.items():
            out[i][k] = v
    return out


def scoring(**kw):
    cfg = dict(safety_form=1, d_sat=0.6, a_v=0.2, a_w=math.radians(50), w_max=math.radians(40), dt=0.1,
               goal_speed_cap=False,
               turn_in_place=False, turn_limit=0.0, turn_speed=0.1, rho_per_candidate=False,
               least_bad_fallback=False, reach=2.4, face_radius=0.0, face_limit=0.0, face_horizon=3.0,
               walls_only_oncoming=False)
    cfg.update(kw)
    return one(SCORING, **cfg)


OPEN = np.zeros((10, 10), np.uint8)


def run_assess(c, kinds, sc=None, state=(5.0, 5.0, 0.0), goal=(8.0, 5.0), d_goal=10.0, rho_point=(5.0, 5.0),
               occ=OPEN, dyn=NO_SQUARES):
    return assess(occ, 1.0, 0.0, 0.0, sc if sc is not None else scoring(), np.array(kinds, np.int64), c,
                  *state, *goal, d_goal, *rho_point, dyn)


# ---- the terms


def test_heading_term_is_pi_minus_the_end_pose_error_toward_the_goal():
    c = cands(dict(end_x=0.0, end_y=0.0, end_theta=0.0),  # goal at 45 deg: pi - pi/4
              dict(end_x=0.0, end_y=0.0, end_theta=math.pi / 2),  # facing +y, goal at 45 deg: pi - pi/4
              dict(end_x=2.0, end_y=0.0, end_theta=math.pi),  # goal behind (bearing 3pi/4 from here)
              dict(end_x=1.0, end_y=0.0, end_theta=math.pi / 2))  # goal dead ahead: pi
    _, raw, _ = run_assess(c, [HEADING], goal=(1.0, 1.0))
    np.testing.assert_allclose(raw[0], [3 * math.pi / 4, 3 * math.pi / 4, 3 * math.pi / 4, math.pi], rtol=1e-15)
    c = cands(dict(end_x=0.0, end_y=0.0, end_theta=math.pi))  # facing exactly away from (1, 0)
    assert run_assess(c, [HEADING], goal=(1.0, 0.0))[1][0, 0] == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("form,expected", [(0, [0.3, 0.6, 0.0]), (1, [0.3, 0.6, 0.0]), (2, [0.1, 0.5, 0.0])])
def test_safety_term_is_the_gap_floored_at_zero_and_saturated(form, expected):
    c = cands(dict(end_gap=0.3, min_gap=0.1), dict(end_gap=0.9, min_gap=0.5), dict(end_gap=-0.1, min_gap=-0.2))
    _, raw, _ = run_assess(c, [SAFETY], sc=scoring(safety_form=form, d_sat=0.6))
    np.testing.assert_allclose(raw[0], expected, rtol=1e-15)


def test_progress_term_is_the_distance_gained_toward_the_goal_plus_the_reach():
    # robot at (5, 5), goal at (8, 5): ends at (6, 5) gain 1 m, at (5, 6) lose sqrt(10) - 3, at (4, 5) lose 1
    c = cands(dict(end_x=6.0, end_y=5.0), dict(end_x=5.0, end_y=6.0), dict(end_x=4.0, end_y=5.0))
    _, raw, _ = run_assess(c, [3], sc=scoring(reach=2.4), state=(5.0, 5.0, 0.0), goal=(8.0, 5.0))
    np.testing.assert_allclose(raw[0], [2.4 + 1.0, 2.4 + 3.0 - math.sqrt(10.0), 2.4 - 1.0], rtol=1e-15)


def test_velocity_term_is_the_speed():
    c = cands(dict(v=0.0), dict(v=0.25), dict(v=0.8))
    np.testing.assert_array_equal(run_assess(c, [VELOCITY])[1][0], [0.0, 0.25, 0.8])


# ---- admissibility


def test_braking_check_and_contacts():
    # braking distance v^2 / (2 a_v) = 0.4 m at v = 0.4, a_v = 0.2
    c = cands(dict(v=0.4, min_gap=0.41, end_gap=0.41), dict(v=0.4, min_gap=0.39, end_gap=0.5),
              dict(v=0.0, min_gap=-0.01, end_gap=0.5), dict(v=0.0, min_gap=0.01, end_gap=0.5))
    reason, _, _ = run_assess(c, [VELOCITY], sc=scoring(safety_form=1))
    assert [REASONS[r] for r in reason] == ["", "cannot brake before the obstacle", "contact along the rollout", ""]
    # endpoint form: the braking check uses the end gap, and a touch along the way is allowed
    reason, _, _ = run_assess(c, [VELOCITY], sc=scoring(safety_form=0))
    assert list(reason) == [0, 0, 0, 0]


def test_goal_approach_cap_and_slow_turn_toward_a_goal_behind():
    # d_goal = 0.1 m, goal straight ahead: cap sqrt(2 * 0.2 * 0.1) = 0.2 m/s
    c = cands(dict(v=0.1), dict(v=0.2), dict(v=0.25))
    reason, _, _ = run_assess(c, [VELOCITY], sc=scoring(goal_speed_cap=True), d_goal=0.1, goal=(5.1, 5.0))
    assert list(reason) == [0, 0, 3]
    # the goal 45 deg off at d = 0.5 sqrt(2): sqrt(2 * 0.2 * d) = 0.532, but to turn onto it on the
    # arc tangent to the heading (radius d / (2 sin 45)) at w_max = 0.7 rad/s: 0.7 * d / (2 sin 45) = 0.35
    c2 = cands(dict(v=0.3), dict(v=0.349), dict(v=0.36), dict(v=0.5))
    reason, _, _ = run_assess(c2, [VELOCITY], sc=scoring(goal_speed_cap=True, w_max=0.7), d_goal=0.5 * math.sqrt(2),
                              goal=(5.5, 5.5))
    assert list(reason) == [0, 0, 3, 3]
    # never below the window's slowest candidate: at d_goal = 0 the slowest stays admissible
    reason, _, _ = run_assess(c, [VELOCITY], sc=scoring(goal_speed_cap=True), d_goal=0.0)
    assert list(reason) == [0, 3, 3]
    # local goal 180 deg behind, limit 90 deg: slower than turn_speed 0.15 only
    sc = scoring(turn_in_place=True, turn_limit=math.pi / 2, turn_speed=0.15)
    reason, _, _ = run_assess(c, [VELOCITY], sc=sc, state=(5.0, 5.0, 0.0), goal=(2.0, 5.0))
    assert list(reason) == [0, 4, 4]
    reason, _, _ = run_assess(c, [VELOCITY], sc=sc, state=(5.0, 5.0, 0.0), goal=(8.0, 6.0))  # ahead
    assert list(reason) == [0, 0, 0]


# ---- occupancy and the safety weight


def test_occupancy_counts_blocked_neighbours_outside_cells_and_moving_squares():
    occ = OPEN.copy()
    occ[4, 4] = occ[6, 5] = occ[5, 6] = 1  # three of the 8 neighbours of cell (5, 5)
    assert occupancy(occ, 1.0, 0.0, 0.0, 5.5, 5.5, NO_SQUARES) == 3 / 8
    assert occupancy(occ, 1.0, 0.0, 0.0, 0.5, 0.5, NO_SQUARES) == 5 / 8  # corner cell: 5 neighbours outside
    sq = np.zeros(1, OBSTACLE_STATE)
    sq["y"], sq["half"] = 5.5, 0.4
    sq["x"] = 4.5  # overlaps the west neighbour (4, 5) only
    assert occupancy(occ, 1.0, 0.0, 0.0, 5.5, 5.5, sq) == 4 / 8
    sq["x"] = 3.5  # 0.1 m clear of it: the square overlaps no neighbour
    assert occupancy(occ, 1.0, 0.0, 0.0, 5.5, 5.5, sq) == 3 / 8


def planner(**lp):
    return LocalPlanner(LocalPlannerConfig(**lp), RobotConfig(), Grid(occ=OPEN.copy()))


@pytest.mark.parametrize("weighting,rho,beta", [
    ("adaptive-2", 3 / 8, 0.1 * (1 + 2.0 * 3 / 8)),  # 0.175
    ("adaptive-1", 0.5, 0.1 * (1 + 1.5 * 0.5)),
    ("adaptive-3", 1.0, 0.4),
    ("adaptive-2", 0.0, 0.1),  # rho_th = 0: rho must exceed it
    ("fixed", 0.75, 0.1),
])
def test_beta_follows_the_weighting_plugins(weighting, rho, beta):
    assert planner(weighting=weighting).weighting.beta(0.1, rho) == pytest.approx(beta, rel=1e-15)
    per_cand = planner(weighting=weighting).weighting.beta(0.1, np.array([rho, 0.0]))
    np.testing.assert_allclose(per_cand, [beta, 0.1 if weighting != "fixed" else 0.1], rtol=1e-15)


# ---- normalisation, weighting and the choice


def choose_of(c, raw, weights, safety_row=-1, beta=(0.1,), sc=None, v_c=0.4, w_c=0.2, reason=None):
    reason = np.zeros(len(c), np.int64) if reason is None else np.array(reason, np.int64)
    return choose(sc if sc is not None else scoring(), c, reason, np.array(raw, dtype=np.float64),
                  np.array(weights, dtype=np.float64), safety_row, np.array(beta, dtype=np.float64), v_c, w_c)


def test_each_term_is_divided_by_its_sum_over_the_admissible_candidates():
    c = cands(dict(v=0.1), dict(v=0.2), dict(v=0.3), dict(v=0.4))
    chosen, n_adm, v, w, end, norm, score = choose_of(c, [[0.1, 0.2, 0.3, 0.4]], [0.2], reason=[0, 0, 0, 2])
    np.testing.assert_allclose(norm[0], [1 / 6, 2 / 6, 3 / 6, 4 / 6], rtol=1e-15)  # 0.4 is not in the sum
    np.testing.assert_allclose(score, 0.2 * norm[0], rtol=1e-15)
    assert (chosen, n_adm, v) == (2, 3, 0.3)  # the best admissible one, not the inadmissible 0.4
    # all equal: each gets 1/n; a zero sum gives 0, not a division by zero
    _, _, _, _, _, norm, _ = choose_of(c[:2], [[0.2, 0.2], [0.0, 0.0]], [1.0, 1.0])
    np.testing.assert_allclose(norm, [[0.5, 0.5], [0.0, 0.0]])


def test_the_weighted_sum_and_the_safety_weight_per_candidate():
    c = cands(dict(v=0.1), dict(v=0.2))
    raw = [[1.0, 3.0], [0.6, 0.2]]  # rows: heading, safety
    # G = alpha * h_n + beta * s_n: candidate 0: 0.05 * 0.25 + 0.2 * 0.75, candidate 1: 0.05 * 0.75 + 0.1 * 0.25
    chosen, _, _, _, _, _, score = choose_of(c, raw, [0.05, 99.0], safety_row=1, beta=(0.2, 0.1))
    np.testing.assert_allclose(score, [0.05 * 0.25 + 0.2 * 0.75, 0.05 * 0.75 + 0.1 * 0.25], rtol=1e-15)
    assert chosen == 0


def test_ties_go_to_the_smaller_turn_rate_then_the_larger_speed_then_the_lower_index():
    raw = [[1.0, 1.0, 1.0, 1.0]]
    c = cands(dict(v=0.3, w=0.2), dict(v=0.2, w=-0.1), dict(v=0.3, w=0.1), dict(v=0.3, w=-0.1))
    assert choose_of(c, raw, [1.0])[0] == 2  # |w| 0.1 beats 0.2; among |w| 0.1 the faster; then index 2 < 3


def test_nothing_admissible_brakes_within_the_acceleration_limits():
    c = cands(dict(v=0.3, w=0.1), dict(v=0.4, w=0.0))
    sc = scoring()
    chosen, n_adm, v, w, end, _, _ = choose_of(c, [[1.0, 2.0]], [1.0], sc=sc, v_c=0.4, w_c=-0.2, reason=[2, 2])
    assert (chosen, n_adm) == (-1, 0)
    assert v == pytest.approx(0.4 - 0.2 * 0.1) and w == pytest.approx(-(0.2 - math.radians(50) * 0.1))
    assert all(math.isnan(e) for e in end)
    # a command already below one cycle's braking stops exactly
    _, _, v, w, _, _, _ = choose_of(c, [[1.0, 2.0]], [1.0], sc=sc, v_c=0.01, w_c=0.05, reason=[2, 2])
    assert (v, w) == (0.0, 0.0)


def test_least_bad_fallback_with_predictive_obstacles():
    sc = scoring(least_bad_fallback=True)
    # a moving square meets every rollout: the latest first contact wins, then the larger min gap
    c = cands(dict(v=0.2, first_contact=3, dynamic_gap=-0.1, min_gap=-0.1),
              dict(v=0.1, first_contact=9, dynamic_gap=-0.1, min_gap=-0.3),
              dict(v=0.3, first_contact=9, dynamic_gap=-0.1, min_gap=-0.2))
    assert choose_of(c, [[1.0, 1.0, 1.0]], [1.0], sc=sc, reason=[1, 1, 1])[0] == 2
    # already touching (all in contact at pose 1): the one ending farthest clear
    c = cands(dict(first_contact=1, end_gap=-0.1), dict(first_contact=1, end_gap=0.3, w=0.2),
              dict(first_contact=1, end_gap=0.3, w=-0.1))
    assert choose_of(c, [[1.0, 1.0, 1.0]], [1.0], sc=sc, reason=[1, 1, 1])[0] == 2
    # a static dead end with no moving square involved still brakes
    c = cands(dict(first_contact=4, dynamic_gap=1.0), dict(first_contact=-1, dynamic_gap=1.0))
    assert choose_of(c, [[1.0, 1.0]], [1.0], sc=sc, reason=[2, 2])[0] == -1
    assert choose_of(c, [[1.0, 1.0]], [1.0], sc=scoring(), reason=[1, 1])[0] == -1


# ---- the kernels against the readable twin, on random steps of a real map


def _twin_config(lp: LocalPlanner):
    c = lp.cfg
    return dict(safety_form=c.safety_form, d_sat=lp.d_sat, a_v=lp.robot.a_v, a_w=lp.a_w, w_max=lp.w_max, dt=c.dt,
                goal_speed_cap=c.goal_speed_cap,
                turn_limit=math.radians(c.turn_in_place_deg) if c.turn_in_place_deg is not None else None,
                turn_speed=c.turn_speed, rho_per_candidate=c.rho_mode == "per-candidate",
                least_bad=c.dynamic_obstacles == "predictive", reach=lp.robot.v_max * c.predict_time,
                face_limit=math.radians(c.face_goal_deg) if c.face_goal_deg is not None else None,
                face_radius=c.face_goal_radius, face_horizon=c.predict_time,
                walls_only_oncoming=not c.brake_for_oncoming and lp.dyn_mode in (2, 3))


@pytest.mark.parametrize("sets", [
    {}, {"dynamic_obstacles": "predictive"}, {"safety_form": "endpoint"},
    {"safety_form": "trajectory", "dynamic_obstacles": "predictive", "weighting": "adaptive-3"},
    {"rho_mode": "per-candidate", "turn_in_place_deg": 45.0, "weighting": "adaptive-1"},
    {"weights": {"heading": 0.05, "velocity": 0.2}, "saturation": False, "weighting": "fixed"},
    {"weights": {"heading": 0.05, "safety": 0.1, "velocity": 0.2, "progress": 0.1}},
    {"face_goal_deg": 45.0, "face_goal_radius": 30.0, "turn_in_place_deg": 90.0},
    {"dynamic_obstacles": "predictive", "brake_for_oncoming": False},
])
def test_kernels_match_the_readable_twin_on_random_steps(sets):
    from eadfa_cli.world import load_world

    scn, _, grid = load_world("paper-20x20-s2", [], {})
    lp = LocalPlanner(LocalPlannerConfig(**{**scn.local_planner.model_dump(), **sets}), scn.robot, grid)
    cfg = _twin_config(lp)
    occ = grid.occ.tolist()
    rng = np.random.default_rng(11)
    free = np.argwhere(grid.occ == 0)
    chosen_same = near_ties = fallbacks = 0
    for _ in range(120):
        r, c = free[rng.integers(len(free))]
        state = (c + rng.uniform(0.05, 0.95), r + rng.uniform(0.05, 0.95), rng.uniform(-math.pi, math.pi),
                 float(rng.choice([0.0, rng.uniform(0, 0.8)])), float(rng.choice([0.0, rng.uniform(-0.7, 0.7)])))
        k = int(rng.integers(0, 4))
        dyn = np.zeros(k, OBSTACLE_STATE)
        for j in range(k):  # squares near the robot, some on top of it: then nothing is admissible
            row = (state[0] + rng.uniform(-1.5, 1.5), state[1] + rng.uniform(-1.5, 1.5),
                   rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), 0.4)
            for name, value in zip(("x", "y", "vx", "vy", "half"), row):
                dyn[j][name] = value
        goal = (state[0] + rng.uniform(-4, 4), state[1] + rng.uniform(-4, 4))
        target = (float(scn.goal[0]), float(scn.goal[1]))
        rho_point = (state[0] + rng.uniform(-2, 2), state[1] + rng.uniform(-2, 2))
        dec, ex, _ = lp.explain(state, goal, target, dyn, rho_point)
        cands_, _ = lp.rollouts(state, dyn)
        rows = [dict(zip(cands_.dtype.names, row.tolist())) for row in cands_]
        weights = {n: float(w) for n, w in zip(lp.term_names, lp.weights)}
        twin = ref.step(rows, cfg, lp.term_names, weights, lambda rho: float(lp.weighting.beta(0.1, rho)), state,
                        goal, target, occ, 1.0, 0.0, 0.0, [dict(zip(dyn.dtype.names, o.tolist())) for o in dyn],
                        rho_point)
        assert ex.reason == twin["reasons"]
        for name in lp.term_names:
            np.testing.assert_allclose(ex.raw[name], twin["raw"][name], rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(ex.normalised[name], twin["norm"][name], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ex.score, twin["score"], rtol=1e-12, atol=1e-15)
        assert dec.rho == pytest.approx(twin["rho"][max(dec.index, 0)] if cfg["rho_per_candidate"] and dec.index >= 0
                                        else float(np.mean(twin["rho"])), abs=1e-15)
        if dec.index == twin["chosen"]:
            chosen_same += 1
            assert (dec.v, dec.w) == pytest.approx((twin["v"], twin["w"]), abs=1e-15)
        else:  # only where two admissible scores lie within the tolerance
            assert dec.index >= 0 and twin["chosen"] >= 0
            assert abs(ex.score[dec.index] - ex.score[twin["chosen"]]) <= 1e-12
            near_ties += 1
        fallbacks += dec.n_admissible == 0
    assert near_ties <= 2 and chosen_same >= 118
    if cfg["least_bad"] or cfg["safety_form"] != "endpoint":
        assert fallbacks > 0  # the no-admissible branches were exercised
