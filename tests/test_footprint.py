"""Robot footprints (``footprint.py``): validation, radii and the circle cover; the rollouts with a
cover of several circles; the exact gaps of a polygon (``kernels/world.py footprint_gaps``)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference_world import SQUARE
from test_rollout import PAPER, assert_bitwise, assert_same, random_case, run, scalar_loop, twin

from eadfa_cli.config import RobotConfig
from eadfa_cli.footprint import circle_cover, footprint_of, polygon_problem
from eadfa_cli.kernels.layouts import OBSTACLE_STATE
from eadfa_cli.kernels.rollout import window_samples
from eadfa_cli.kernels.world import footprint_gaps, polygon_box_dist

JACKAL = [[-0.254, -0.215], [-0.254, 0.215], [0.254, 0.215], [0.254, -0.215]]


def polygon_points(poly, n=400):
    """Points on the boundary and inside of a polygon (rectangle-like test shapes)."""
    poly = np.asarray(poly, float)
    pts = []
    for k in range(len(poly)):
        a, b = poly[k], poly[(k + 1) % len(poly)]
        for t in np.linspace(0, 1, n // len(poly), endpoint=False):
            pts.append(a + t * (b - a))
    return np.array(pts)


def test_radii_and_cover_of_a_rectangle():
    fp = footprint_of(RobotConfig(footprint=JACKAL))
    assert fp.inscribed == pytest.approx(0.215) and fp.circumscribed == pytest.approx(math.hypot(0.254, 0.215))
    # 2 circles along x at +-0.127, radius hypot(0.127, 0.215): every footprint point is inside one
    np.testing.assert_allclose(fp.circles, [[-0.127, 0.0, math.hypot(0.127, 0.215)],
                                            [0.127, 0.0, math.hypot(0.127, 0.215)]], atol=1e-12)
    for px, py in polygon_points(JACKAL):
        assert min(math.hypot(px - cx, py - cy) - r for cx, cy, r in fp.circles) <= 1e-12
    disc = footprint_of(RobotConfig(radius=0.3))
    assert disc.is_disc and disc.inscribed == disc.circumscribed == 0.3
    np.testing.assert_array_equal(disc.circles, [[0.0, 0.0, 0.3]])


@pytest.mark.parametrize("count", [1, 2, 3, 4])
def test_every_cover_holds_the_polygon(count):
    waffle = np.array([[-0.205, -0.155], [-0.205, 0.155], [0.077, 0.155], [0.077, -0.155]])
    circles = circle_cover(waffle, count)
    assert len(circles) == count
    for px, py in polygon_points(waffle):
        assert min(math.hypot(px - cx, py - cy) - r for cx, cy, r in circles) <= 1e-12


@pytest.mark.parametrize("pts,why", [
    ([[0, 0], [1, 0]], "at least 3"),
    ([[-1, -1], [1, 1], [1, -1], [-1, 1]], "not a simple polygon"),
    ([[1, 1], [2, 1], [2, 2]], "origin"),
    ([[-1, 0], [0, 0], [1, 0]], "zero area"),
    ([[-1, -1], [1, -1], [1, -1], [-1, 1]], "repeats"),
])
def test_bad_footprints_are_named(pts, why):
    assert why in polygon_problem(pts)
    with pytest.raises(ValueError, match=why):
        RobotConfig(footprint=pts)


def test_sample_counts_bound_a_wide_window():
    # a_v * dt = 1 m/s: the window spans [0, 0.5] every step; 0.01 m/s would give 51 speeds
    vs = window_samples(0.25, 0.0, 0.5, 10.0, 0.1, 0.01, 11)
    assert len(vs) == 11 and vs[0] == 0.0 and vs[-1] == 0.5
    np.testing.assert_allclose(np.diff(vs), 0.05)
    ws = window_samples(0.0, -2.0, 2.0, 20.0, 0.1, math.radians(1.0), 21)
    assert len(ws) == 21 and ws[10] == 0.0 and ws[0] == -2.0 and ws[-1] == 2.0
    # a narrow window is left at its resolution (the paper robot: 5 speeds, 11 turn rates)
    assert len(window_samples(0.4, 0.0, 0.8, 0.2, 0.1, 0.01, 11)) == 5
    assert len(window_samples(0.0, -math.radians(40), math.radians(40), math.radians(50), 0.1, math.radians(1.0), 41)) == 11


def cover_case(seed):
    case = random_case(7000 + seed)
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 4))
    case["circles"] = [(float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.2, 0.2)), float(rng.uniform(0.05, 0.25)))
                       for _ in range(k)]
    case["radius"] = max(c[2] for c in case["circles"])
    return case


@pytest.mark.parametrize("seed", range(12))
def test_several_circles_match_the_twin_and_the_per_pose_loop(seed):
    case = cover_case(seed)
    got = run(**case)
    assert_same(got, twin(**case))
    assert_bitwise(got, scalar_loop(**case))


def test_a_circle_ahead_of_the_origin_touches_first():
    occ = np.zeros((20, 20), np.uint8)
    occ[:, 12] = 1  # wall x in [12, 13)
    lim = dict(PAPER, v_min=0.5, v_max=0.5, w_max=0.0)
    state = (10.0, 10.5, 0.0, 0.5, 0.0)
    disc = run(occ, 1.0, 0.0, 0.0, state, lim, 0.1, 4.0, 0.2, 1.2)
    ahead = run(occ, 1.0, 0.0, 0.0, state, lim, 0.1, 4.0, 0.2, 1.2, circles=[(0.0, 0.0, 0.2), (0.3, 0.0, 0.2)])
    # x_j = 10 + 0.05 j; the disc touches when x_j >= 11.8 (j = 36), the circle 0.3 m ahead at j = 30
    assert disc["first_contact"][0] == 36 and ahead["first_contact"][0] == 30
    assert ahead["static_gap"][0] == pytest.approx(-0.2)


def test_polygon_gaps_are_exact_distances_from_the_footprint():
    occ = np.zeros((40, 40), np.uint8)
    occ[20, 30] = 1  # square [3.0, 3.1] x [2.0, 2.1] at 0.1 m
    res = 0.1
    verts = np.array(JACKAL)
    poly = np.empty_like(verts)
    none = np.zeros(0, OBSTACLE_STATE)
    # heading 0 at (2.5, 2.05): the front edge x = 2.754 faces the square's side x = 3.0
    gs, gd = footprint_gaps(occ, res, 0.0, 0.0, math.hypot(0.254, 0.215), verts, 0.215, 2.5, 2.05, 0.0, none, poly)
    assert gs == pytest.approx(3.0 - 2.754) and gd == math.inf
    # turned 90 degrees the footprint is 0.43 m long in x: the front is at 2.715
    gs, _ = footprint_gaps(occ, res, 0.0, 0.0, math.hypot(0.254, 0.215), verts, 0.215, 2.5, 2.05, math.pi / 2,
                           none, poly)
    assert gs == pytest.approx(3.0 - 2.715)
    # overlapping: 0
    gs, _ = footprint_gaps(occ, res, 0.0, 0.0, math.hypot(0.254, 0.215), verts, 0.215, 2.9, 2.05, 0.0, none, poly)
    assert gs == 0.0
    # a moving square below-right: corner to corner
    sq = np.zeros(1, OBSTACLE_STATE)
    sq[SQUARE][0] = (1.0, 1.0, 0.0, 0.0, 0.2)  # [0.8, 1.2]^2
    _, gd = footprint_gaps(occ, res, 0.0, 0.0, math.hypot(0.254, 0.215), verts, 0.215, 1.6, 1.5, 0.0, sq, poly)
    assert gd == pytest.approx(math.hypot(1.6 - 0.254 - 1.2, 1.5 - 0.215 - 1.2))


def test_polygon_box_distance_brute_force():
    rng = np.random.default_rng(4)
    verts = np.array(JACKAL)
    pts = polygon_points(JACKAL, 2000)
    for _ in range(200):
        x0, y0 = rng.uniform(-1, 1, 2)
        x1, y1 = x0 + rng.uniform(0.05, 0.5), y0 + rng.uniform(0.05, 0.5)
        want = min(math.hypot(max(x0 - px, 0, px - x1), max(y0 - py, 0, py - y1)) for px, py in pts)
        inside = abs(0.5 * (x0 + x1)) < 0.254 and abs(0.5 * (y0 + y1)) < 0.215
        got = polygon_box_dist(verts, x0, y0, x1, y1)
        assert got == (0.0 if inside else pytest.approx(want, abs=2e-3))


@pytest.mark.parametrize("seed", range(8))
def test_rollouts_that_turn_too_far_stop_there_in_the_twin_and_the_per_pose_loop(seed):
    case = random_case(9000 + seed)
    case["limits"] = dict(case["limits"], max_turn=float(np.random.default_rng(seed).uniform(0.2, 1.0)))
    got = run(**case)
    assert_same(got, twin(**case))
    assert_bitwise(got, scalar_loop(**case))


def test_a_fast_turn_stops_after_half_a_circle():
    from eadfa_cli.kernels.rollout import turn_poses

    occ = np.zeros((40, 40), np.uint8)
    lim = dict(PAPER, v_min=0.5, v_max=0.5, w_max=2.0, a_w=0.0, max_turn=math.pi)
    out = run(occ, 1.0, 0.0, 0.0, (20.0, 20.0, 0.0, 0.5, 2.0), lim, 0.1, 3.0, 0.4, 1.5)
    # w = 2 rad/s would turn 6 rad in 30 poses: it stops at pose floor(pi / 0.2) = 15, heading 3.0 rad
    assert turn_poses(2.0, 0.1, 30, math.pi) == 15 and turn_poses(1.0, 0.1, 30, math.pi) == 30
    assert out["end"][0][2] == pytest.approx(3.0)
    np.testing.assert_array_equal(out["traj"][0, 15], out["traj"][0, 30])  # standing from pose 15 on
    r = 0.5 / 2.0  # the circle's radius: after 3 rad the end lies 2 r sin(1.5) from the start
    assert math.dist(out["end"][0][:2], (20.0, 20.0)) == pytest.approx(2 * r * math.sin(1.5), abs=0.01)
