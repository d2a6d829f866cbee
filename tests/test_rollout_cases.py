"""The DWA rollout kernel's behaviour on hand-built cases: the window, the poses, walls, the map
border, saturation, moving squares (SPEC §4, §6)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_rollout import DEG, FIELDS, PAPER, run

from eadfa_cli.kernels import rollout as ro

# --- the window -------------------------------------------------------------------------------


def test_window_at_v_max_stays_below_it_and_includes_both_ends():
    vs = ro.window_samples(0.8, 0.0, 0.8, 0.2, 0.1, 0.01)
    assert vs.max() == 0.8 and vs.min() == pytest.approx(0.78)
    np.testing.assert_allclose(vs, [0.78, 0.79, 0.8], atol=1e-12)
    assert np.all(vs <= 0.8)


def test_window_clipped_at_v_min_starts_exactly_there():
    vs = ro.window_samples(0.01, 0.0, 0.8, 0.2, 0.1, 0.01)  # v_c - a_v*dt = -0.01 < v_min
    assert vs[0] == 0.0 and vs[-1] == pytest.approx(0.03)
    np.testing.assert_allclose(vs, [0.0, 0.01, 0.02, 0.03], atol=1e-12)


def test_window_appends_the_upper_end_when_the_step_does_not_divide_it():
    vs = ro.window_samples(0.0125, 0.0, 0.8, 0.125, 0.1, 0.01)  # [0, 0.025]
    np.testing.assert_allclose(vs, [0.0, 0.01, 0.02, 0.025], atol=1e-12)
    assert vs[-1] == 0.025


def test_turn_window_is_symmetric_at_the_paper_sampling():
    ws = ro.window_samples(0.0, -PAPER["w_max"], PAPER["w_max"], PAPER["a_w"], 0.1, PAPER["w_res"])
    assert ws.size == 11  # +-5 deg/s at 1 deg/s
    assert ws[5] == 0.0  # an exactly straight candidate, not -5 deg + 5 * 1 deg
    np.testing.assert_allclose(ws, -ws[::-1], atol=1e-12)
    assert ws[0] == pytest.approx(-5 * DEG) and ws[-1] == pytest.approx(5 * DEG)
    assert np.all(np.diff(ws) > 0)


def test_turn_window_clipped_at_w_max():
    w_max = PAPER["w_max"]
    ws = ro.window_samples(w_max, -w_max, w_max, PAPER["a_w"], 0.1, PAPER["w_res"])
    assert ws[-1] == w_max and np.all(ws <= w_max) and ws[0] == pytest.approx(w_max - 5 * DEG)


def test_state_outside_the_limits_gives_the_nearest_reachable_value():
    np.testing.assert_allclose(ro.window_samples(1.0, 0.0, 0.8, 0.2, 0.1, 0.01), [0.98])
    np.testing.assert_allclose(ro.window_samples(-0.5, 0.0, 0.8, 0.2, 0.1, 0.01), [-0.48])


def test_candidates_are_the_window_product_v_outer_w_inner():
    occ = np.zeros((10, 10), np.uint8)
    out = run(occ, 1.0, 0.0, 0.0, (5.0, 5.0, 0.0, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 1.5)
    vs = ro.window_samples(0.4, 0.0, 0.8, 0.2, 0.1, 0.01)
    ws = ro.window_samples(0.0, -PAPER["w_max"], PAPER["w_max"], PAPER["a_w"], 0.1, PAPER["w_res"])
    assert out["v"].size == vs.size * ws.size == 5 * 11
    np.testing.assert_array_equal(out["v"], np.repeat(vs, ws.size))
    np.testing.assert_array_equal(out["w"], np.tile(ws, vs.size))


# --- rollouts ---------------------------------------------------------------------------------


def test_pose_count_and_trajectory_layout():
    occ = np.zeros((10, 10), np.uint8)
    out = run(occ, 1.0, 0.0, 0.0, (5.0, 5.0, 0.3, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 1.5)
    assert ro.n_poses(3.0, 0.1) == 30
    assert out["traj"].shape == (55, 31, 3)
    np.testing.assert_array_equal(out["traj"][:, 0], np.tile([5.0, 5.0, 0.3], (55, 1)))
    np.testing.assert_array_equal(out["traj"][:, -1], out["end"])
    lean = run(occ, 1.0, 0.0, 0.0, (5.0, 5.0, 0.3, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 1.5, want_traj=False)
    assert lean["traj"].shape == (0, 31, 3)
    np.testing.assert_array_equal(lean["end"], out["end"])


def test_straight_rollout_end_point():
    occ = np.zeros((20, 20), np.uint8)
    th = 0.7
    out = run(occ, 1.0, 0.0, 0.0, (5.0, 6.0, th, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 1.5)
    i = int(np.flatnonzero((out["w"] == 0.0) & np.isclose(out["v"], 0.4))[0])
    np.testing.assert_allclose(out["end"][i], [5.0 + 1.2 * math.cos(th), 6.0 + 1.2 * math.sin(th), th],
                               atol=1e-12)


def test_update_moves_along_the_old_heading_then_turns():
    occ = np.zeros((20, 20), np.uint8)
    lim = dict(PAPER, v_min=0.5, v_max=0.5, w_max=1.0, a_w=0.0)
    out = run(occ, 1.0, 0.0, 0.0, (5.0, 5.0, 0.0, 0.5, 1.0), lim, 0.1, 0.1, 0.4, 1.5)
    np.testing.assert_allclose(out["end"][0], [5.05, 5.0, 0.1], atol=1e-15)  # x, y, then theta


def wall_case(v=0.5):
    occ = np.zeros((20, 20), np.uint8)
    occ[:, 12] = 1  # wall square x in [12, 13)
    lim = dict(PAPER, v_min=v, v_max=v, w_max=0.0)
    return occ, lim


def test_pose_inside_a_wall_gives_contact_at_the_right_pose():
    occ, lim = wall_case()
    out = run(occ, 1.0, 0.0, 0.0, (10.02, 10.5, 0.0, 0.5, 0.0), lim, 0.1, 4.0, 0.4, 1.5)
    assert out["v"].size == 1
    # x_j = 10.02 + 0.05 j: gap = 12 - x_j - 0.4 <= 0 first at j = 32; inside the wall from j = 40
    assert out["first_contact"][0] == 32
    assert out["traj"][0, 32, 0] - 10.02 == pytest.approx(1.6)
    assert out["end_gap"][0] == pytest.approx(-0.4) and out["min_gap"][0] == pytest.approx(-0.4)
    assert out["static_gap"][0] == pytest.approx(-0.4)
    assert out["dynamic_gap"][0] == pytest.approx(1.5 - 0.4)  # mode 0: nothing dynamic
    short = run(occ, 1.0, 0.0, 0.0, (10.02, 10.5, 0.0, 0.5, 0.0), lim, 0.1, 3.0, 0.4, 1.5)
    assert short["first_contact"][0] == -1  # ends at x = 11.52, 0.08 m clear
    assert short["min_gap"][0] == pytest.approx(12 - 11.52 - 0.4)


def test_current_pose_is_not_part_of_the_minimum():
    occ, lim = wall_case(v=-0.5)
    lim = dict(lim, v_min=-0.5)
    # start touching the wall, back away from it
    out = run(occ, 1.0, 0.0, 0.0, (11.7, 10.5, 0.0, -0.5, 0.0), lim, 0.1, 1.0, 0.4, 1.5)
    assert out["first_contact"][0] == 1  # 12 - 11.65 = 0.35 <= 0.4
    out = run(occ, 1.0, 0.0, 0.0, (11.55, 10.5, 0.0, -0.5, 0.0), lim, 0.1, 1.0, 0.4, 1.5)
    assert out["first_contact"][0] == -1  # pose 0 at 0.45 - 0.4 would count; pose 1 is at 0.5
    assert out["min_gap"][0] == pytest.approx(12 - 11.5 - 0.4)


def test_leaving_the_map_is_a_contact():
    occ = np.zeros((10, 10), np.uint8)
    lim = dict(PAPER, v_min=0.8, v_max=0.8, w_max=0.0)
    out = run(occ, 1.0, 0.0, 0.0, (8.5, 5.0, 0.0, 0.8, 0.0), lim, 0.1, 3.0, 0.4, 1.5)
    assert out["end_gap"][0] == pytest.approx(-0.4)
    assert out["first_contact"][0] == 14  # the border x = 10 is a wall: 8.5 + 0.08 j >= 9.6
    assert out["static_gap"][0] == pytest.approx(-0.4)


def test_saturation_at_the_cap_in_the_open():
    occ = np.zeros((30, 30), np.uint8)
    out = run(occ, 1.0, 0.0, 0.0, (15.0, 15.0, 0.0, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 2.0)
    np.testing.assert_array_equal(out["end_gap"], np.full(55, 2.0 - 0.4))
    np.testing.assert_array_equal(out["min_gap"], np.full(55, 2.0 - 0.4))
    assert np.all(out["first_contact"] == -1)


# --- dynamic obstacles ------------------------------------------------------------------------


def crossing(vy):
    """A robot driving +x along y = 10 and a square ahead of it, moving at (0, vy)."""
    occ = np.zeros((20, 20), np.uint8)
    lim = dict(PAPER, v_min=0.5, v_max=0.5, w_max=0.0)
    obstacle = [(11.0, 12.0, 0.0, vy, 0.4)]  # x in [10.6, 11.4]; the robot passes x = 11 at 2 s
    return lambda mode: run(occ, 1.0, 0.0, 0.0, (10.0, 10.0, 0.0, 0.5, 0.0), lim, 0.1, 3.0, 0.4,
                            2.0, obstacle, mode)


def test_predictive_and_current_differ_for_a_moving_obstacle():
    cross = crossing(-1.0)
    now, pred, off = cross(1), cross(2), cross(0)
    # current: the square stays at y in [11.6, 12.4]; predictive: it drives through y = 10
    assert now["dynamic_gap"][0] == pytest.approx(1.6 - 0.4)
    assert pred["dynamic_gap"][0] == pytest.approx(-0.4)
    assert pred["first_contact"][0] > 0 and now["first_contact"][0] == -1
    assert pred["static_gap"][0] == now["static_gap"][0] > 0  # the contact is dynamic only
    assert off["dynamic_gap"][0] == pytest.approx(2.0 - 0.4)  # mode 0 ignores it
    np.testing.assert_array_equal(off["min_gap"], off["static_gap"])


def test_predictive_and_current_agree_for_a_standing_obstacle():
    cross = crossing(0.0)
    now, pred = cross(1), cross(2)
    for k in FIELDS:
        np.testing.assert_array_equal(now[k], pred[k])
    assert now["dynamic_gap"][0] == pytest.approx(1.6 - 0.4)


def test_dynamic_first_contact_pose():
    occ = np.zeros((20, 20), np.uint8)
    lim = dict(PAPER, v_min=0.0, v_max=0.0, w_max=0.0)
    # a standing robot, a square approaching at 1 m/s; its edge is 1.65 - t from the robot
    ob = [(12.05, 10.0, -1.0, 0.0, 0.4)]
    out = run(occ, 1.0, 0.0, 0.0, (10.0, 10.0, 0.0, 0.0, 0.0), lim, 0.1, 3.0, 0.4, 2.0, ob, 2)
    assert out["first_contact"][0] == 13  # 1.65 - t <= 0.4 from t = 1.25 s: pose 13
    assert out["dynamic_gap"][0] == pytest.approx(-0.4)
    assert out["end_gap"][0] == pytest.approx(10.0 - (12.05 - 3.0 + 0.4) - 0.4)  # it has passed
