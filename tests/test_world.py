"""The world between control steps (``kernels/world.py``, ``obstacles.py``) and the loop's
bookkeeping (``sim/clocks.py``, ``sim/contacts.py``): values computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference_world as ref

from eadfa_cli.config import ObstacleConfig, SimConfig
from eadfa_cli.kernels.layouts import OBSTACLE_STATE
from eadfa_cli.kernels.world import footprint_gaps, move, wrap_angle
from eadfa_cli.obstacles import build_obstacles
from eadfa_cli.sim.clocks import ProgressClocks
from eadfa_cli.sim.contacts import ContactCounter


def obstacles(*cfgs, seed=None):
    return build_obstacles([ObstacleConfig(**c) for c in cfgs], seed, seed is not None, 0.1, 0.05)


@pytest.mark.parametrize("cfg,t,expected", [
    # linear from (1, 2) at (0.3, -0.4) m/s (0.5 m/s): at t = 2 s, (1.6, 1.2)
    (dict(kind="linear", start=(1.0, 2.0), velocity=(0.3, -0.4)), 2.0, (1.6, 1.2)),
    # ... stopping at (1.3, 1.6), reached at t = 1 s: still there at t = 7
    (dict(kind="linear", start=(1.0, 2.0), velocity=(0.3, -0.4), stop_at=(1.3, 1.6)), 7.0, (1.3, 1.6)),
    # ... stopping at t = 0.5 s
    (dict(kind="linear", start=(1.0, 2.0), velocity=(0.3, -0.4), stop_time=0.5), 3.0, (1.15, 1.8)),
    # waits until its start time
    (dict(kind="linear", start=(1.0, 2.0), velocity=(0.3, -0.4), start_time=4.0), 3.0, (1.0, 2.0)),
    (dict(kind="linear", start=(1.0, 2.0), velocity=(0.3, -0.4), start_time=4.0), 6.0, (1.6, 1.2)),
    # pingpong (3, 6) <-> (13, 6) at 0.2 m/s: 10 m out, 10 m back, 100 s a round
    (dict(kind="pingpong", points=[(3.0, 6.0), (13.0, 6.0)], speed=0.2), 25.0, (8.0, 6.0)),
    (dict(kind="pingpong", points=[(3.0, 6.0), (13.0, 6.0)], speed=0.2), 75.0, (8.0, 6.0)),
    (dict(kind="pingpong", points=[(3.0, 6.0), (13.0, 6.0)], speed=0.2), 60.0, (11.0, 6.0)),
    (dict(kind="pingpong", points=[(3.0, 6.0), (13.0, 6.0)], speed=0.2), 125.0, (8.0, 6.0)),
    # waypoints square of side 2 at 0.5 m/s, looping: 16 s a round
    (dict(kind="waypoints", points=[(0, 0), (2, 0), (2, 2), (0, 2)], speed=0.5), 5.0, (2.0, 0.5)),
    (dict(kind="waypoints", points=[(0, 0), (2, 0), (2, 2), (0, 2)], speed=0.5), 14.0, (0.0, 1.0)),
    (dict(kind="waypoints", points=[(0, 0), (2, 0), (2, 2), (0, 2)], speed=0.5), 17.0, (0.5, 0.0)),
    # ... not looping: stops at the last point after 12 s
    (dict(kind="waypoints", points=[(0, 0), (2, 0), (2, 2), (0, 2)], speed=0.5, loop=False), 30.0, (0.0, 2.0)),
])
def test_obstacle_positions_at_given_times(cfg, t, expected):
    o = obstacles(cfg)
    assert o.position(0, t) == pytest.approx(expected, abs=1e-12)
    assert o.states(t)[0]["x"] == pytest.approx(expected[0], abs=1e-12)


def test_obstacle_velocity_and_state_layout():
    o = obstacles(dict(kind="pingpong", points=[(3.0, 6.0), (13.0, 6.0)], speed=0.2, size=0.6),
                  dict(kind="linear", start=(1.0, 2.0), velocity=(0.3, -0.4)))
    s = o.states(60.0)  # the pingpong square is on its way back at 0.2 m/s
    assert s[0]["vx"] == pytest.approx(-0.2, abs=1e-9) and s[0]["vy"] == pytest.approx(0.0, abs=1e-12)
    assert s[0]["half"] == 0.3 and o.sizes == [0.6, 0.8]
    assert (s[1]["vx"], s[1]["vy"]) == pytest.approx((0.3, -0.4), abs=1e-9)


def test_kernel_positions_match_the_readable_twin():
    cfgs = [dict(kind="linear", start=(5.0, 5.0), velocity=(-0.2, 0.25), stop_time=7.5, start_time=2.0),
            dict(kind="pingpong", points=[(3.5, 6.0), (13.5, 6.0)], speed=0.2),
            dict(kind="pingpong", points=[(3.0, 3.0), (3.0, 3.0)], speed=0.2),
            dict(kind="waypoints", points=[(1, 1), (4, 1), (4, 4), (4, 4), (1.5, 2.5)], speed=0.37),
            dict(kind="waypoints", points=[(1, 1), (4, 1), (4, 5)], speed=0.5, loop=False, start_time=3.0)]
    o = obstacles(*cfgs)
    for i, c in enumerate(cfgs):
        vel = c.get("velocity", (0.0, 0.0))
        speed = math.hypot(*vel) if c["kind"] == "linear" else c["speed"]
        direction = (vel[0] / speed, vel[1] / speed) if c["kind"] == "linear" else (0.0, 0.0)
        for t in np.arange(0.0, 90.0, 0.7):
            want = ref.position(c["kind"], c.get("points") or [c["start"]], speed, float(t), direction,
                                c.get("stop_time") or math.inf, c.get("start_time", 0.0), c.get("loop", True))
            assert o.position(i, float(t)) == pytest.approx(want, abs=1e-9), (i, t)


def test_grouped_jitter_moves_a_group_as_one():
    cfgs = [dict(kind="pingpong", points=[(1.0, 1.0), (1.0, 3.0)], speed=0.4, group="g"),
            dict(kind="pingpong", points=[(2.0, 1.0), (2.0, 3.0)], speed=0.4, group="g"),
            dict(kind="pingpong", points=[(3.0, 1.0), (3.0, 3.0)], speed=0.4)]
    o = obstacles(*cfgs, seed=7)
    m = o.motions
    assert m[0]["speed"] == m[1]["speed"] != m[2]["speed"]
    for t in (0.0, 13.7, 61.2):
        a, b = o.position(0, t), o.position(1, t)
        assert b[0] - a[0] == pytest.approx(1.0) and b[1] == pytest.approx(a[1])
    plain = obstacles(*cfgs)
    assert plain.position(0, 0.0) == (1.0, 1.0)  # no seed, no jitter


def test_unicycle_move_and_angle_wrap():
    x, y, th = move(1.0, 2.0, math.pi / 2, 0.5, 0.3, 0.1)  # moves along the old heading, then turns
    assert (x, y, th) == pytest.approx((1.0, 2.05, math.pi / 2 + 0.03), abs=1e-15)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(-math.pi) == pytest.approx(-math.pi) and wrap_angle(math.pi) == pytest.approx(-math.pi)
    assert move(0.0, 0.0, 3.1, 0.0, 1.0, 0.1)[2] == pytest.approx(3.2 - 2 * math.pi)


def test_disc_gaps_to_walls_border_and_squares():
    occ = np.zeros((10, 10), np.uint8)
    occ[5, 7] = 1  # square [7, 8] x [5, 6]
    sq = np.zeros(1, OBSTACLE_STATE)
    sq["x"], sq["y"], sq["half"] = 2.0, 2.0, 0.4
    disc = (0.4, np.zeros((0, 2)), 0.4)
    buf = np.zeros((0, 2))
    gs, gd = footprint_gaps(occ, 1.0, 0.0, 0.0, *disc, 6.0, 5.5, 0.0, sq, buf)
    assert gs == pytest.approx(1.0 - 0.4) and gd == pytest.approx(math.hypot(6.0 - 2.4, 5.5 - 2.4) - 0.4)
    gs, gd = footprint_gaps(occ, 1.0, 0.0, 0.0, *disc, 0.3, 8.0, 1.0, np.zeros(0, OBSTACLE_STATE), buf)
    assert gs == pytest.approx(0.3 - 0.4) and gd == math.inf  # the border is a wall


# ---- the clocks and the contact counter


def clocks(**kw):
    return ProgressClocks(SimConfig(**kw), 0.1, 0.0, 0.0, 10.0)


def test_deadlock_after_standing_still_for_the_deadlock_time():
    c = clocks(deadlock_time=1.0, deadlock_dist=0.1, no_progress_time=100.0)
    results = [c.update(0.05, 0.0, False, 10.0, False) for _ in range(12)]
    # active time is a sum of 0.1 s steps: the tenth sum is a rounding below 1.0, so the window
    # closes at the tenth or the eleventh step, never before
    first = results.index("deadlock")
    assert results[:first] == [None] * first and first in (9, 10)


def test_a_moving_obstacle_nearby_pauses_both_clocks():
    c = clocks(deadlock_time=1.0, no_progress_time=1.5)
    assert all(c.update(0.0, 0.0, True, 10.0, False) is None for _ in range(100))  # 10 s, all paused
    assert c.active == 0.0
    out = [c.update(0.0, 0.0, False, 10.0, False) for _ in range(11)]
    assert "deadlock" in out[9:] and None not in out[out.index("deadlock"):] and c.active == pytest.approx(1.1)


def test_no_progress_unless_closer_to_the_target_or_a_new_point():
    c = clocks(deadlock_time=100.0, no_progress_time=1.0, no_progress_dist=0.5)
    # moving (no deadlock) but no closer than 0.5 m to the Target: no_progress after 1 s
    out = [c.update(0.2 * i, 0.0, False, 9.9, False) for i in range(1, 13)]
    first = out.index("no_progress")
    assert out[:first] == [None] * first and first in (9, 10)  # after 1.0 s of active time
    c = clocks(deadlock_time=100.0, no_progress_time=1.0, no_progress_dist=0.5)
    out = [c.update(0.2 * i, 0.0, False, 9.9, i % 5 == 0) for i in range(1, 21)]  # a new point each 0.5 s
    assert out == [None] * 20
    c = clocks(deadlock_time=100.0, no_progress_time=1.0, no_progress_dist=0.5)
    out = [c.update(0.2 * i, 0.0, False, 10.0 - 0.06 * i, False) for i in range(1, 21)]  # 0.6 m per second
    assert out == [None] * 20


def test_closing_on_the_local_goal_is_progress_on_a_detour():
    # a path leading away from the Target: 0.6 m/s closer to the local goal, no closer to the Target
    c = clocks(deadlock_time=100.0, no_progress_time=1.0, no_progress_dist=0.5)
    out = [c.update(0.2 * i, 0.0, False, 9.9, False, 20.0 - 0.06 * i) for i in range(1, 31)]
    assert out == [None] * 30
    # circling at a constant distance from the local goal is not
    c = clocks(deadlock_time=100.0, no_progress_time=1.0, no_progress_dist=0.5)
    out = [c.update(math.cos(i), math.sin(i), False, 9.9, False, 3.0 + 0.1 * math.sin(i)) for i in range(1, 16)]
    assert "no_progress" in out and out.index("no_progress") in (9, 10)
    # a new local goal starts its own reference: farther away than the last one is not a setback
    c = clocks(deadlock_time=100.0, no_progress_time=1.0, no_progress_dist=0.5)
    out = [c.update(0.2 * i, 0.0, False, 9.9, False, 1.0) for i in range(1, 5)]
    out += [c.update(0.2 * i, 0.0, False, 9.9, i == 5, 8.0 - 0.06 * (i - 5)) for i in range(5, 31)]
    assert out == [None] * 30


def test_restart_gives_a_replanned_robot_a_fresh_window():
    c = clocks(deadlock_time=1.0)
    for _ in range(9):
        assert c.update(0.0, 0.0, False, 10.0, False) is None
    c.restart(0.0, 0.0)
    out = [c.update(0.0, 0.0, False, 10.0, False) for _ in range(11)]
    assert out[:9] == [None] * 9 and "deadlock" in out[9:]


def test_contacts_are_counted_on_entering_and_tagged_moving_or_standing():
    cc = ContactCounter(moving_threshold=0.05)
    gaps = [(0.2, 1.0), (-0.01, 1.0), (-0.02, 1.0), (0.1, 1.0), (0.0, 1.0),  # static: 2 events
            (0.3, -0.1), (0.3, -0.1), (0.3, 0.2), (0.3, -0.3)]  # dynamic: 2 events
    speeds = [0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.01]
    events = []
    for i, ((gs, gd), v) in enumerate(zip(gaps, speeds)):
        events += cc.update(0.1 * (i + 1), 0.0, 0.0, v, gs, gd)
    c = cc.counts
    assert (c.static, c.dynamic, c.dynamic_moving, c.dynamic_standing) == (2, 2, 1, 1)
    assert [e["kind"] for e in events] == ["static", "static", "dynamic", "dynamic"]
    assert [e.get("robot") for e in events[2:]] == ["moving", "standing"]
    assert events[0]["t"] == pytest.approx(0.2)


def test_a_contact_with_a_moving_obstacle_names_it():
    from eadfa_cli.config import Scenario
    from eadfa_cli.loading import load_scenario
    from eadfa_cli.sim import simulate
    from eadfa_cli.types import Grid

    occ = np.ones((5, 16), np.uint8)
    occ[1:4, 1:15] = 0  # a corridor 3 m wide, y 1-4
    data = load_scenario(None, ["planner=dwa"])[0].model_dump()
    # the robot, too slow to get out of the way (2 cm/s), heads for the corridor's far end;
    # "runner" drives along the corridor's centre line into it; "parked" stands in the far corner
    data["robot"]["v_max"] = 0.02
    data.update(start=[12.5, 2.5], goal=[1.5, 2.5], obstacles=[
        {"name": "parked", "kind": "linear", "start": [1.6, 1.6], "velocity": [0.0, 0.0]},
        {"name": "runner", "kind": "linear", "start": [3.0, 2.5], "velocity": [0.5, 0.0], "stop_at": [15.0, 2.5]}])
    data["sim"]["max_time"] = 40.0
    data["sim"]["stop_on_collision"] = True
    res = simulate(Scenario.model_validate(data), Grid(occ=occ, res=1.0))
    hits = [e for e in res.events if e["kind"] == "dynamic"]
    assert res.metrics.collisions.dynamic == 1 and hits[0]["obstacle"] == "runner"
    # no moving obstacle, no name: a static contact carries none
    cc = ContactCounter(moving_threshold=0.05)
    events = cc.update(0.1, 0.0, 0.0, 0.3, -0.1, -0.1, lambda: "a")
    assert [e.get("obstacle") for e in events] == [None, "a"]


def test_only_an_obstacle_that_is_moving_pauses_the_clocks():
    from eadfa_cli.kernels.world import obstacle_near

    dyn = np.zeros(2, OBSTACLE_STATE)
    dyn["x"], dyn["y"], dyn["half"] = [1.0, 5.0], [0.0, 0.0], 0.4
    assert not obstacle_near(dyn, 0.0, 0.0, 1.5)  # parked 1 m away: waiting for it means nothing
    dyn["vx"][0] = 0.3
    assert obstacle_near(dyn, 0.0, 0.0, 1.5)      # the same square moving
    assert not obstacle_near(dyn, 0.0, 0.0, 0.5)  # ... but beyond the radius plus its half side


def test_every_kind_of_replan_counts_against_one_cap():
    from types import SimpleNamespace

    from eadfa_cli.sim.goals import LocalGoalTracker
    from eadfa_cli.types import Grid

    occ = np.zeros((10, 10), np.uint8)
    occ[3:7, 5] = 1  # a wall between the robot and its local goal: the goal is out of sight
    grid = Grid(occ=occ, res=1.0, origin=(0.0, 0.0))
    cfg = SimpleNamespace(replan=True, max_replans=3, switch_radius=1.0, goal_visibility=True, guidance="path",
                          visibility_replan_after=1.0, goal_visibility_near=False)
    path = np.array([[1.5, 5.5], [8.5, 5.5], [8.5, 8.5]])
    planned = []

    def replanner(x, y, dyn):
        planned.append((x, y))
        return path.copy()

    tr = LocalGoalTracker(path, grid, cfg, replanner)
    events: list = []
    for step in range(200):  # 20 s behind the wall: a sight replan every second, until the cap
        tr.goal(1.5, 5.5, 0.1 * step, np.zeros(0, OBSTACLE_STATE), events)
    assert tr.replans == 3 and len(planned) == 3 and not tr.can_replan()
    assert [e["reason"] for e in events] == ["goal_hidden"] * 3
