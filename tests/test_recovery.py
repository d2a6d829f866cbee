"""Recovery behaviours on small hand-built scenes, the safety check of their commands (a property
test: never into a wall or a square), and the ``stuck`` event of a robot wedged by a parked square."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference_world import SQUARE

from eadfa_cli import registry
from eadfa_cli.config import LocalPlannerConfig, RecoveryConfig, RobotConfig, Scenario
from eadfa_cli.kernels.layouts import OBSTACLE_STATE
from eadfa_cli.kernels.world import footprint_gaps, move
from eadfa_cli.loading import load_scenario
from eadfa_cli.local_planner import LocalPlanner
from eadfa_cli.sim.recovery import (
    STILL_SPEED,
    RecoveryContext,
    RecoveryController,
    StillWatch,
    beside,
    moving_within,
)
from eadfa_cli.types import Grid

NONE = np.zeros(0, OBSTACLE_STATE)


def room(n=10):
    occ = np.zeros((n, n), np.uint8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 1
    return Grid(occ=occ, res=1.0)


def squares(*rows):
    out = np.zeros(len(rows), OBSTACLE_STATE)
    for i, r in enumerate(rows):
        out[SQUARE][i] = r
    return out


def setup(grid=None, robot=None, replan=lambda x, y, t: False, **rcfg):
    robot = robot or RobotConfig()
    planner = LocalPlanner(LocalPlannerConfig(dynamic_obstacles="predictive"), robot, grid or room())
    return RecoveryController(RecoveryConfig(**rcfg), planner, robot, replan), robot


def ctx_at(ctl, robot, state, dyn=NONE, goal=(5.0, 5.0), t=0.0):
    lp = ctl.planner
    x, y, th = state[:3]
    buf = np.empty_like(lp.footprint.vertices)
    gs, gd = footprint_gaps(*lp.map_args, lp.footprint.circumscribed, lp.footprint.vertices, lp.footprint.inscribed,
                            x, y, th, dyn, buf)
    return RecoveryContext(t, tuple(state), goal, dyn, (gs, gd), "stuck", robot, 0.1, ctl)


def behaviour(name, **params):
    cls = registry.get("recovery", name)
    return cls(cls.Params(**params))


def test_rotate_turns_toward_the_free_side_and_slows_onto_it():
    ctl, robot = setup()
    # at (8.5, 5) facing east, 0.5 m from the east wall (x = 9): 0.05 m free eastward, 3.55 m
    # north, south and 7.05 m west, each capped at look = 3 m; of those, north faces the goal
    ctx = ctx_at(ctl, robot, (8.5, 5.0, 0.0, 0.0, 0.0), goal=(8.5, 8.0))
    heading, free = ctx.free_heading(3.0, 16)
    assert heading == pytest.approx(math.pi / 2) and free == pytest.approx(3.0)
    assert ctx_at(ctl, robot, (8.5, 5.0, 0.0, 0.0, 0.0), goal=(2.0, 5.0)).free_heading(3.0, 16)[0] \
        == pytest.approx(math.pi)
    rot = behaviour("rotate")
    assert rot.start(ctx)
    v, w = rot.command(ctx)
    diff = math.atan2(math.sin(rot.heading), math.cos(rot.heading))
    assert v == 0.0 and math.copysign(1.0, w) == math.copysign(1.0, diff)
    assert abs(w) == pytest.approx(min(math.radians(30.0), math.sqrt(2 * math.radians(50.0) * abs(diff))))
    facing = ctx_at(ctl, robot, (8.5, 5.0, rot.heading, 0.0, 0.0), goal=(8.5, 8.0))
    assert rot.command(facing) is None  # done once facing it


def test_backup_needs_a_robot_that_can_reverse_and_is_refused_against_a_wall():
    ctl, robot = setup()
    assert not behaviour("backup").start(ctx_at(ctl, robot, (5.0, 5.0, 0.0, 0.0, 0.0)))  # v_min = 0
    rev = RobotConfig(v_min=-0.3)
    ctl, robot = setup(robot=rev)
    b = behaviour("backup", distance=0.2, speed=0.1)
    ctx = ctx_at(ctl, robot, (5.0, 5.0, 0.0, 0.0, 0.0))
    assert b.start(ctx) and b.command(ctx) == (-0.1, 0.0)
    assert ctl.clip(ctx.state, -0.1, 0.0) == pytest.approx((-0.02, 0.0))  # a_v * dt = 0.02 m/s per step from standing
    assert ctl.safe(ctx, -0.02, 0.0)
    # its back 0.05 m from the west wall (x = 1): reversing would close the gap
    wedged = ctx_at(ctl, robot, (1.45, 5.0, 0.0, 0.0, 0.0))
    assert wedged.gaps[0] == pytest.approx(0.05)
    assert not ctl.safe(wedged, -0.02, 0.0) and ctl.safe(wedged, 0.02, 0.0)
    assert b.command(ctx_at(ctl, robot, (4.8, 5.0, 0.0, -0.1, 0.0))) is None  # backed up its 0.2 m


def test_wait_only_beside_a_moving_square_and_for_its_duration():
    ctl, robot = setup()
    w = behaviour("wait", duration=1.0, only_near=2.0)
    assert not w.start(ctx_at(ctl, robot, (5.0, 5.0, 0.0, 0.0, 0.0)))  # nothing moving nearby
    near = squares((6.5, 6.5, 0.0, -0.2, 0.4))
    assert w.start(ctx_at(ctl, robot, (5.0, 5.0, 0.0, 0.0, 0.0), near, t=3.0))
    assert w.command(ctx_at(ctl, robot, (5.0, 5.0, 0.0, 0.0, 0.0), near, t=3.5)) == (0.0, 0.0)
    assert w.command(ctx_at(ctl, robot, (5.0, 5.0, 0.0, 0.0, 0.0), near, t=4.0)) is None


def test_one_still_speed_for_the_clocks_the_wait_the_approach_and_the_stuck_event():
    """A square creeping slower than STILL_SPEED stands still for every rule that asks: it pauses
    no clock, no wait waits for it, it approaches nobody, and a robot beside it is beside a parked
    obstacle; just above STILL_SPEED it moves for all of them."""
    ctl, robot = setup()
    for speed, moving in ((0.5 * STILL_SPEED, False), (2.0 * STILL_SPEED, True)):
        sq = squares((6.2, 5.0, -speed, 0.0, 0.4))  # 0.8 m east of the robot's centre, coming at it
        ctx = ctx_at(ctl, robot, (5.0, 5.0, 0.0, 0.0, 0.0), sq)
        assert moving_within(sq, 5.0, 5.0, 2.0) is moving
        assert behaviour("wait", duration=1.0, only_near=2.0).start(ctx) is moving
        assert (ctx.approaching(3.0, 1.0) == 0) is moving
        assert beside(0.5, 0.02, speed, 0.75) == ("moving obstacle" if moving else "parked obstacle")


def test_replan_asks_the_run_for_a_replan():
    asked = []
    ctl, robot = setup(replan=lambda x, y, t: asked.append((x, y, t)) or True)
    r = behaviour("replan")
    assert r.start(ctx_at(ctl, robot, (5.0, 5.0, 0.0, 0.0, 0.0), t=2.0)) and asked == [(5.0, 5.0, 2.0)]
    assert r.command(ctx_at(ctl, robot, (5.0, 5.0, 0.0, 0.0, 0.0))) is None


def test_retreat_moves_away_from_a_square_coming_at_a_standing_robot():
    ctl, robot = setup()
    coming = squares((7.0, 5.0, -0.4, 0.0, 0.4))  # 1.2 m east of the robot's edge, closing at 0.4 m/s
    ctx = ctx_at(ctl, robot, (5.0, 5.0, math.pi / 2, 0.0, 0.0), coming)
    assert ctx.approaching(3.0, 1.0) == 0
    r = behaviour("retreat")
    assert r.start(ctx)
    v, w = r.command(ctx)
    cands = ctx.rollouts()
    stay = cands[(cands["v"] == 0.0) & (cands["w"] == 0.0)][0]
    pick = cands[(cands["v"] == v) & (cands["w"] == w)][0]
    assert v > 0 and pick["dynamic_gap"] > stay["dynamic_gap"]
    away = squares((7.0, 5.0, 0.4, 0.0, 0.4))
    assert not r.start(ctx_at(ctl, robot, (5.0, 5.0, math.pi / 2, 0.0, 0.0), away))


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), name=st.sampled_from(["rotate", "backup", "retreat"]))
def test_a_recovery_never_drives_into_a_wall_or_a_square(seed, name):
    rng = np.random.default_rng(seed)
    occ = (rng.random((10, 10)) < 0.15).astype(np.uint8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 1
    grid = Grid(occ=occ, res=1.0)
    robot = RobotConfig(v_min=-0.4, radius=0.3)
    ctl, robot = setup(grid, robot)
    free = np.argwhere(occ == 0)
    r, c = free[rng.integers(len(free))]
    x, y, th = c + rng.uniform(0.35, 0.65), r + rng.uniform(0.35, 0.65), rng.uniform(-math.pi, math.pi)
    dyn = squares(*[(x + rng.uniform(-2, 2), y + rng.uniform(-2, 2), rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4),
                     0.3) for _ in range(2)])
    lp = ctl.planner
    b = behaviour(name)
    state = (x, y, th, 0.0, 0.0)
    if not b.start(ctx_at(ctl, robot, state, dyn)):
        return
    for step in range(30):
        t = 0.1 * step
        now = dyn.copy()
        now["x"] += now["vx"] * t
        now["y"] += now["vy"] * t
        ctx = ctx_at(ctl, robot, state, now, t=t)
        want = b.command(ctx)
        if want is None:
            return
        v, w = ctl.clip(state, *want)
        if not ctl.safe(ctx, v, w):
            return  # refused: the behaviour ends, nothing is sent
        nx, ny, nth = move(state[0], state[1], state[2], v, w, 0.1)
        after = now.copy()
        after["x"] += after["vx"] * 0.1
        after["y"] += after["vy"] * 0.1
        gs, gd = footprint_gaps(*lp.map_args, lp.footprint.circumscribed, lp.footprint.vertices,
                                lp.footprint.inscribed, nx, ny, nth, after, np.empty((0, 2)))
        margin = ctl.cfg.margin
        assert gs > 0 and gs >= min(margin, ctx.gaps[0]) - 1e-6
        assert gd > 0 and gd >= min(margin, ctx.gaps[1]) - 1e-6
        state = (nx, ny, nth, v, w)


def test_beside_names_what_a_standing_robot_is_stuck_against():
    assert beside(0.5, 0.02, 0.0, 0.75) == "parked obstacle"
    assert beside(0.5, 0.02, 0.4, 0.75) == "moving obstacle"
    assert beside(0.1, 3.0, 0.0, 0.75) == "wall"
    assert beside(2.0, math.inf, math.inf, 0.75) == "open space"


def test_still_watch_flags_stillness_and_a_turn_rate_flipping_on_the_spot():
    w = StillWatch(RecoveryConfig(stuck_time=1.0, oscillation_time=1.0, oscillation_flips=4), 0.1)
    for i in range(11):
        w.push(1.0 + 0.001 * i, 2.0, 0.5 if i % 2 else -0.5)
    assert w.stuck() and w.oscillating()
    w.push(1.5, 2.0, 0.5)
    assert not w.stuck()


def _stuck_events(xs, stuck_time=1.0):
    w = StillWatch(RecoveryConfig(stuck_time=stuck_time, stuck_dist=0.1), 0.1)
    events = []
    for k, x in enumerate(xs):
        w.push(x, 2.0, 0.0)
        ev = w.stuck_event(0.1 * k, x, 2.0, 1.0, math.inf, np.zeros(0, OBSTACLE_STATE), 0.75)
        if ev is not None:
            events.append(round(ev["t"], 6))
    return events


def test_a_still_spell_that_flickers_at_the_threshold_is_one_stuck_event():
    """stuck_time 1 s at dt 0.1 (a window of 11 poses), stuck_dist 0.1 m."""
    # standing from t = 0, then one step of 0.15 m at k = 14, then standing again: stuck from
    # k = 10 (poses 0-10) and again once the window holds only the new place (poses 14-24)
    assert _stuck_events([1.0] * 14 + [1.15] * 16) == [1.0, 2.4]
    # creeping at the threshold: 10 poses cover 0.0998 m, and every third pose is 0.4 mm ahead,
    # so stuck() flips from one step to the next; one event per stuck_time at most, not one a flip
    creep = [0.00998 * k + (0.0004 if k % 3 == 0 else 0.0) for k in range(40)]
    events = _stuck_events(creep)
    assert events and all(b - a >= 1.0 - 1e-9 for a, b in zip(events, events[1:]))
    flips = sum(1 for k in range(11, 40) if (creep[k] - creep[k - 10] < 0.1) != (creep[k - 1] - creep[k - 11] < 0.1))
    assert flips >= 10  # the spell did flicker


def test_a_robot_wedged_by_a_parked_square_records_why_it_stands():
    from eadfa_cli.sim import simulate

    occ = np.ones((6, 14), np.uint8)
    occ[2:4, 1:13] = 0  # a corridor 2 m wide, y 2-4
    grid = Grid(occ=occ, res=1.0)
    data = load_scenario()[0].model_dump()  # ea-dfa, no recovery
    data.update(start=[3.5, 3.0], goal=[12.5, 3.0],
                obstacles=[{"kind": "linear", "start": [6.0, 3.0], "velocity": [0.0, 0.0], "size": 1.8}])
    data["sim"]["max_time"] = 30.0
    scn = Scenario.model_validate(data)
    run = simulate(scn, grid)
    stuck = [e for e in run.events if e["kind"] == "stuck"]
    assert stuck and stuck[0]["beside"] == "parked obstacle"
    s = run.steps
    i = int(np.searchsorted(s["t"], stuck[0]["t"]))
    assert np.hypot(s["x"][i - 50:i] - s["x"][i - 1], s["y"][i - 50:i] - s["y"][i - 1]).max() < 0.1
    assert run.metrics.collisions.static == 0 and run.metrics.collisions.dynamic == 0
    # with a recovery: it turns round toward the free corridor behind it, and the record says so
    data["recovery"] = {"behaviours": ["rotate"]}
    data["sim"]["deadlock_time"] = 20.0  # room for the half turn (30 deg/s) before the deadlock clock ends the run
    run = simulate(Scenario.model_validate(data), grid)
    rec = [e for e in run.events if e["kind"] == "recovery"]
    assert rec and rec[0]["behaviour"] == "rotate" and rec[0]["trigger"] == "stuck" and rec[0]["result"] == "done"
    s = run.steps
    during = (s["t"] >= rec[0]["t"] - 1e-9) & (s["t"] < rec[0]["t_end"] - 1e-9)
    assert during.any() and np.all(s["chosen"][during] == -2) and np.all(s["v"][during] == 0.0)
    assert math.cos(s["theta"][during][-1] - math.pi) > math.cos(math.radians(15.0))  # facing west, within 15 deg
    assert run.metrics.collisions.static == 0 and run.metrics.collisions.dynamic == 0


def test_render_step_names_the_behaviour_that_commanded_a_step():
    from eadfa_cli.render.run import recovery_at, recovery_note

    ev = {"t": 0.1, "kind": "recovery", "behaviour": "rotate", "trigger": "stuck", "t_end": 0.3, "result": "done"}
    record = {"steps": {"t": np.array([0.0, 0.1, 0.2, 0.3]), "chosen": np.array([4, -2, -2, 7])},
              "events": [{"t": 0.05, "kind": "stuck"}, ev]}
    assert [recovery_at(record, k) for k in range(4)] == [None, ev, ev, None]
    assert recovery_note(ev, 0.0, math.radians(30.0)).startswith(
        "recovery: behaviour 'rotate' (trigger stuck, t 0.1-0.3 s, done) sent v = 0.00 m/s, w = 30 deg/s")
