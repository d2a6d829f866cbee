"""Round moving obstacles (``shape = "disc"``): the gaps, the rollouts' clearances and the
time-to-collision against values worked out by hand, and the scenario keys."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eadfa_cli.config import ObstacleConfig
from eadfa_cli.kernels.layouts import OBSTACLE_STATE, WINDOW, one
from eadfa_cli.kernels.rollout import dwa_rollouts
from eadfa_cli.kernels.world import footprint_gaps
from eadfa_cli.maps import clearance_field
from eadfa_cli.metrics.safety import time_to_collision
from eadfa_cli.obstacles import build_obstacles
from eadfa_cli.types import Grid

OPEN = np.zeros((10, 10), np.uint8)  # 10 x 10 m at 1 m, nothing but the border
NO_VERTS = np.zeros((0, 2))
SQUARE_ROBOT = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])  # 1 m square footprint


def state(x, y, half, disc, vx=0.0, vy=0.0):
    out = np.zeros(1, OBSTACLE_STATE)
    out["x"], out["y"], out["vx"], out["vy"], out["half"], out["disc"] = x, y, vx, vy, half, disc
    return out


def dynamic_gap(x, y, theta, dyn, radius=0.4, verts=NO_VERTS, inscribed=0.4):
    return footprint_gaps(OPEN, 1.0, 0.0, 0.0, radius, verts, inscribed, x, y, theta, dyn, np.empty_like(verts))[1]


def test_disc_robot_to_disc_is_centre_distance_minus_both_radii():
    # centres (2, 2) and (5, 6): 5 m apart; radii 0.4 and 0.5
    assert dynamic_gap(2.0, 2.0, 0.0, state(5.0, 6.0, 0.5, True)) == pytest.approx(5.0 - 0.9, abs=1e-12)
    # the square of the same half side reaches 0.5 m nearer on each axis: to its corner (4.5, 5.5)
    assert dynamic_gap(2.0, 2.0, 0.0, state(5.0, 6.0, 0.5, False)) == pytest.approx(math.hypot(2.5, 3.5) - 0.4)
    # overlapping by 0.1 m: negative, as for a square
    assert dynamic_gap(2.0, 2.0, 0.0, state(2.8, 2.0, 0.5, True)) == pytest.approx(-0.1, abs=1e-12)


def test_polygon_footprint_to_disc():
    r = math.hypot(0.5, 0.5)
    # a 1 m square robot at (2, 2), heading 0; a disc of radius 0.5 at (4, 2): front edge x = 2.5 to 3.5
    assert dynamic_gap(2.0, 2.0, 0.0, state(4.0, 2.0, 0.5, True), r, SQUARE_ROBOT, 0.5) == pytest.approx(1.0)
    # a disc of radius 0.2 off the corner (2.5, 2.5), its centre at (3.5, 3.5): sqrt(2) - 0.2
    assert dynamic_gap(2.0, 2.0, 0.0, state(3.5, 3.5, 0.2, True), r, SQUARE_ROBOT, 0.5) == \
        pytest.approx(math.sqrt(2.0) - 0.2)
    # turned 45 degrees an edge faces it, 0.5 m from the robot's centre: 1.5 sqrt(2) - 0.5 - 0.2
    assert dynamic_gap(2.0, 2.0, math.pi / 4, state(3.5, 3.5, 0.2, True), r, SQUARE_ROBOT, 0.5) == \
        pytest.approx(1.5 * math.sqrt(2.0) - 0.5 - 0.2)
    # the disc's centre inside the footprint: touching, 0
    assert dynamic_gap(2.0, 2.0, 0.0, state(2.3, 2.0, 0.2, True), r, SQUARE_ROBOT, 0.5) == 0.0


def test_rollout_sees_a_disc_by_its_radius():
    # a robot at rest at (2, 5) facing +x; a disc of radius 0.5 standing at (5, 5.5): the standing
    # candidate (v = 0, w = 0) keeps hypot(3, 0.5) - 0.5 - 0.4 all along
    window = one(WINDOW, v_min=0.0, v_max=0.5, w_max=0.5, a_v=0.0, a_w=0.0, v_res=0.1, w_res=0.1, v_samples=0,
                 w_samples=0, dt=0.1, predict_time=1.0, max_turn=0.0, gap_cap=5.0, max_squares=64)
    field = clearance_field(Grid(occ=OPEN, res=1.0))
    circles = np.array([[0.0, 0.0, 0.4]])
    for disc, want in ((True, math.hypot(3.0, 0.5) - 0.9), (False, 3.0 - 0.5 - 0.4)):
        cands, _ = dwa_rollouts(OPEN, field, 1.0, 0.0, 0.0, window, circles, 2.0, 5.0, 0.0, 0.0, 0.0,
                                state(5.0, 5.5, 0.5, disc), 1, False, np.zeros((0, 1, 2)))
        assert len(cands) == 1 and cands[0]["v"] == 0.0
        assert cands[0]["dynamic_gap"] == pytest.approx(want, abs=1e-12)


def test_time_to_collision_with_a_disc_and_a_square():
    # the robot (radius 0.5) at the origin driving +x at 1 m/s; the obstacle (half size 0.5) standing
    # at (5, 0.8). Disc: the centres 1 m apart when (5 - t)^2 + 0.64 = 1, t = 4.4. Square: the
    # robot's disc meets the corner (4.5, 0.3) when (4.5 - t)^2 + 0.09 = 0.25, t = 4.1.
    rel_pos, rel_vel = np.array([[-5.0, -0.8], [-5.0, -0.8]]), np.array([[1.0, 0.0], [1.0, 0.0]])
    ttc = time_to_collision(rel_pos, rel_vel, np.array([0.5, 0.5]), 0.5, disc=np.array([True, False]))
    assert ttc == pytest.approx([4.4, 4.1])
    # moving away: never
    assert time_to_collision(rel_pos, -rel_vel, 0.5, 0.5, disc=np.array([True, False])).tolist() == [math.inf] * 2


def test_a_disc_obstacle_in_a_scenario():
    disc = ObstacleConfig(kind="pingpong", shape="disc", radius=0.25, points=[(1.0, 1.0), (3.0, 1.0)], speed=0.5)
    assert disc.size == 0.5
    obs = build_obstacles([disc], None, False, 0.0, 0.0)
    assert obs.discs == [True] and obs.states(1.0)[0]["half"] == 0.25 and obs.position(0, 1.0) == (1.5, 1.0)
    with pytest.raises(ValueError, match="needs a radius"):
        ObstacleConfig(kind="pingpong", shape="disc", points=[(1.0, 1.0), (3.0, 1.0)], speed=0.5)
    with pytest.raises(ValueError, match="radius is for shape"):
        ObstacleConfig(kind="pingpong", radius=0.3, points=[(1.0, 1.0), (3.0, 1.0)], speed=0.5)
    with pytest.raises(ValueError, match="diameter"):
        ObstacleConfig(kind="pingpong", shape="disc", radius=0.3, size=0.8, points=[(1.0, 1.0), (3.0, 1.0)], speed=0.5)


def test_a_run_counts_a_contact_with_a_disc_where_its_round_edge_is(tmp_path):
    from eadfa_cli.sim import simulate
    from eadfa_cli.world import load_world

    # dwa sees only the static map: it drives the line y = 2.5 toward a standing obstacle 0.6 m off
    # the line, at (5, 3.1). A disc of radius 0.3 is touched (centres 0.7 m apart) from x =
    # 5 - sqrt(0.7^2 - 0.6^2) = 4.639; the square of side 0.6 there from x = 4.7 - sqrt(0.4^2 -
    # 0.3^2) = 4.435 (its corner (4.7, 2.8)). Each contact is seen at the first step past that point.
    (tmp_path / "m.txt").write_text("..........\n" * 5)
    body = {"disc": 'shape = "disc"\nradius = 0.3\n', "square": "size = 0.6\n"}
    for shape, touch in (("disc", 5.0 - math.sqrt(0.7**2 - 0.6**2)), ("square", 4.7 - math.sqrt(0.4**2 - 0.3**2))):
        (tmp_path / f"{shape}.toml").write_text(
            f'name = "{shape}"\nstart = [1.5, 2.5]\ngoal = [8.5, 2.5]\nplanner = "dwa"\n[map]\nfile = "m.txt"\n'
            f'[sim]\nmax_time = 30.0\n[[obstacles]]\nkind = "linear"\n{body[shape]}start = [5.0, 3.1]\n'
            'velocity = [0.0, 0.0]\n')
        scn, _, grid = load_world(str(tmp_path / f"{shape}.toml"))
        run = simulate(scn, grid)
        contacts = [e for e in run.events if e["kind"] == "dynamic"]
        assert run.metrics.collisions.dynamic == 1 and len(contacts) == 1
        assert touch <= contacts[0]["x"] < touch + 0.081  # one step at 0.8 m/s
        assert run.metrics.min_gap == pytest.approx(0.6 - 0.3 - 0.4, abs=0.01)  # straight below it
        assert run.metrics.values["ttc_min"] == 0.0
