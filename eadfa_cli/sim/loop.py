"""The fusion loop (SPEC §5): global path -> local goals -> DWA step -> move -> contacts ->
outcome."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..config import Scenario
from ..errors import EadfaError, StartInvalid
from ..global_planner import plan
from ..local_planner import LocalPlanner
from ..maps import clearance_field
from ..metrics import RunMetrics, run_metrics
from ..types import Grid
from ..warmup import ensure, units_for
from .clocks import ProgressClocks
from .contacts import ContactCounter
from .goals import LocalGoalTracker, grid_with_obstacles
from .perturb import obstacle_sensor, start_pose, true_obstacles
from .recovery import RecoveryContext, RecoveryController, StillWatch, moving_within
from .stepper import Stepper


@dataclass(frozen=True)
class RunResult:
    metrics: RunMetrics
    steps: np.ndarray  # one ``kernels.layouts.STEP`` row per control step
    obstacles: np.ndarray  # (steps + 1, K, 2) the moving obstacles' centres at each step's start and the end
    obstacle_sizes: list[float]
    global_paths: list[np.ndarray]  # the optimised path, then any replans
    events: list[dict]  # contacts and replans, in time order
    config: dict  # the resolved scenario
    seed: int


def initial_heading(lp_cfg, start, path: np.ndarray, target) -> float:
    """SPEC §5.2: the bearing to the first transition point (improvement 1), to the Target, or a
    fixed heading (the traditional DWA's 0)."""
    x, y = start
    if lp_cfg.initial_heading == "path":
        return math.atan2(path[1, 1] - y, path[1, 0] - x)
    if lp_cfg.initial_heading == "target":
        return math.atan2(target[1] - y, target[0] - x)
    return math.radians(lp_cfg.initial_heading_deg)


def simulate(scn: Scenario, grid: Grid, seed: int | None = None, field_=None) -> RunResult:
    """One run of the scenario on ``grid`` (the map as planned on); ``seed`` overrides
    ``sim.seed`` (it drives the obstacles' jitter, and the start and sensing perturbations of
    ``sim/perturb.py`` when they are on)."""
    seed = scn.sim.seed if seed is None else seed
    lp_cfg, sim, robot = scn.local_planner, scn.sim, scn.robot
    ensure(units_for(scn, loop=True))  # compile or load every kernel of the run before the clock starts
    t_wall0 = time.perf_counter()
    if field_ is None:
        field_ = clearance_field(grid)
    x, y, heading_jitter = start_pose(sim, scn.start, seed)  # the start itself unless sim.jitter_start_* > 0
    result = plan(grid, (x, y), scn.goal, scn.global_planner, robot, field=field_, map_cfg=scn.map)
    target = (float(scn.goal[0]), float(scn.goal[1]))
    obstacles = true_obstacles(scn, seed)  # jittered by the seed; perturbed clocks with sim.motion_*
    planner = LocalPlanner(lp_cfg, robot, grid, field_)

    def replanner(px, py, dyn):
        """A global plan from the robot (ea-dfa+): round the moving squares where they stand now
        when ``replan_around_obstacles``, else (or when that finds no path) on the static map."""
        if lp_cfg.replan_around_obstacles and len(dyn):
            around = grid_with_obstacles(grid, dyn, px, py, planner.footprint.circumscribed)
            try:
                return plan(around, (px, py), target, scn.global_planner, robot, map_cfg=scn.map).final.points
            except StartInvalid:  # pressed against a square: from its cell's centre, when the robot fits there
                try:
                    pts = plan(around, grid.cell_centre(*grid.world_to_cell(px, py)), target, scn.global_planner, robot,
                               map_cfg=scn.map).final.points
                    return np.vstack([[px, py], pts])
                except EadfaError:
                    pass
            except EadfaError:
                pass
        return plan(grid, (px, py), target, scn.global_planner, robot, field=field_, map_cfg=scn.map).final.points

    tracker = LocalGoalTracker(result.final.points, grid, lp_cfg, replanner)
    n_steps_max = int(math.ceil(sim.max_time / lp_cfg.dt))
    stepper = Stepper(planner, grid, obstacles, x, y,
                      initial_heading(lp_cfg, (x, y), tracker.path, target) + heading_jitter,
                      min(n_steps_max, 4096), sim.pause_radius)
    stepper.sense = obstacle_sensor(sim, seed)  # what decide() reads of the squares (sim.sensing_noise)
    d_target = math.hypot(target[0] - x, target[1] - y)
    clocks = ProgressClocks(sim, lp_cfg.dt, x, y, d_target)
    contacts = ContactCounter(sim.moving_threshold)
    events: list[dict] = []
    outcome = "timeout"
    k_before = tracker.k
    watch = StillWatch(scn.recovery, lp_cfg.dt)  # the "stuck" events, in every run
    reach = robot.v_max * lp_cfg.predict_time  # how far the rollouts look: a moving square within it pauses no-progress

    def recovery_replan(px, py, t):
        if not tracker.can_replan() or not tracker.replan(px, py, t, stepper.dyn, "recovery", events):
            return False
        clocks.restart(px, py)
        return True

    recovery = RecoveryController(scn.recovery, planner, robot, recovery_replan) if scn.recovery.behaviours else None

    def context(trigger, seen, goal):
        return RecoveryContext(stepper.t, (stepper.x, stepper.y, stepper.theta, stepper.v, stepper.w), goal, seen,
                               stepper.gaps, trigger, robot, lp_cfg.dt, recovery)
    while stepper.steps < n_steps_max:
        if d_target < lp_cfg.goal_tolerance:
            outcome = "reached"
            break
        if sim.wall_time_limit and time.perf_counter() - t_wall0 > sim.wall_time_limit:
            outcome = "wall_time"
            break
        t = stepper.t
        if lp_cfg.guidance == "path":
            goal = tracker.goal(stepper.x, stepper.y, t, stepper.dyn, events)
        else:
            goal = target
        k = tracker.k
        command = seen = None
        if recovery is not None:  # a behaviour starts (stuck, oscillating) or goes on; its command replaces the DWA's
            seen = stepper.sensed()
            planner.observe(t, seen)  # before a recovery's own rollouts
            recovery.trigger(t, watch, partial(context, seen=seen, goal=goal), events)
            if recovery.running:
                command = recovery.command(context(recovery.active[2]["trigger"], seen, goal), watch)
        gap_static, gap_dynamic = stepper.step(goal, k, target, command, seen)
        x, y, t = stepper.x, stepper.y, stepper.t
        watch.push(x, y, stepper.w)
        if recovery is not None:  # the no-progress trigger's clock: only a recovery reads it
            watch.progress(t, goal, math.hypot(goal[0] - x, goal[1] - y), moving_within(stepper.dyn, x, y, reach))
        if d_target >= lp_cfg.goal_tolerance:
            ev = watch.stuck_event(t, x, y, gap_static, gap_dynamic, stepper.dyn, robot.safety_distance)
            if ev is not None:
                events.append(ev)
        events += contacts.update(t, x, y, stepper.v, gap_static, gap_dynamic, stepper.touched)
        if sim.stop_on_collision and contacts.in_contact:
            outcome = "collision"
            break
        d_target = math.hypot(target[0] - x, target[1] - y)  # also the next step's "reached" test
        new_point = lp_cfg.guidance == "path" and k != k_before
        k_before = k
        d_goal = math.hypot(goal[0] - x, goal[1] - y) if lp_cfg.guidance == "path" else None
        stuck = clocks.update(x, y, stepper.near, d_target, new_point, d_goal)
        if stuck:
            if tracker.can_replan():
                if tracker.replan(x, y, t, stepper.dyn, stuck, events):
                    clocks.restart(x, y)
                    k_before = tracker.k
                    continue
            outcome = stuck
            break
    if recovery is not None and recovery.running:  # the run ended (reached, a clock, the time limit) during one
        recovery.active[2].update(result="interrupted", t_end=stepper.t)
    compute_s = time.perf_counter() - t_wall0
    record = stepper.filled()
    final = (stepper.x, stepper.y, stepper.theta)
    track = obstacles.track(np.arange(stepper.steps + 1) * lp_cfg.dt)
    config = scn.model_dump(mode="json")
    metrics = run_metrics(record, final, lp_cfg.dt, outcome, contacts.counts, tracker.replans, compute_s,
                          stepper.busy_s, float(result.final.stats.length),
                          int(result.final.stats.transition_points), obstacles=track,
                          obstacle_sizes=obstacles.sizes, config=config)
    return RunResult(metrics=metrics, steps=record, obstacles=track, obstacle_sizes=obstacles.sizes,
                     global_paths=tracker.paths, events=events, config=config, seed=seed)
