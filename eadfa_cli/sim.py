"""The fusion loop (SPEC §5): global path -> local goals -> DWA step -> move -> contacts ->
outcome. It records every step and never plots (rendering reads the record)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .config import Scenario
from .errors import EadfaError
from .global_planner import plan, warm_kernels
from .local_planner import DYN_MODES, LocalPlanner
from .obstacles import build_obstacles, obstacle_arrays, state_arrays
from .types import Grid

OUTCOMES = ("reached", "deadlock", "no_progress", "timeout", "collision", "wall_time")
REC_NAMES = ("t", "x", "y", "theta", "v", "w", "goal_x", "goal_y", "k", "beta", "rho", "n_cand", "n_adm", "chosen",
             "gap_static", "gap_dynamic", "rho_x", "rho_y", "heading", "safety", "velocity", "G", "step_ms")


@dataclass
class RunResult:
    metrics: dict[str, Any]
    steps: dict[str, np.ndarray]  # per-step arrays (t, x, y, theta, v, w, ...)
    obstacles: np.ndarray  # (steps+1, K, 2) centres
    obstacle_sizes: list[float]
    global_paths: list[np.ndarray]  # the optimised path, then any replans
    events: list[dict]
    config: dict
    seed: int
    extra: dict = field(default_factory=dict)


def _point_gaps(grid, radius, x, y, dyn_x, dyn_y, dyn_h):
    """Gap of the robot at (x, y) to static cells/border and to dynamic squares."""
    from .kernels.geometry import point_box_dist, point_clearance

    s = point_clearance(grid.occ, grid.res, grid.origin[0], grid.origin[1], x, y, radius + 1.0) - radius
    d = math.inf
    for k in range(len(dyn_x)):
        d = min(d, point_box_dist(x, y, dyn_x[k] - dyn_h[k], dyn_y[k] - dyn_h[k], dyn_x[k] + dyn_h[k],
                                  dyn_y[k] + dyn_h[k]) - radius)
    return s, d


def _advance_goal(path, k, x, y, switch, visible=None):
    """SPEC §5.3: advance k while within switch radius of P_k or past it along P_{k-1}->P_k.

    With ``visible`` (ea-dfa+'s goal visibility), "past it" advances only when the next point can
    be seen from the robot: after a detour round a moving obstacle the robot can be "past" a
    corridor mouth along the incoming segment while the next point lies behind the corridor wall,
    and heading for it straight drove ea-dfa+ into the dead-end room beside the 30x30 S2 corridor.
    """
    last = len(path) - 1
    while k < last:
        pk, pprev = path[k], path[k - 1]
        near = math.hypot(x - pk[0], y - pk[1]) < switch
        passed = (x - pk[0]) * (pk[0] - pprev[0]) + (y - pk[1]) * (pk[1] - pprev[1]) > 0
        if not near and passed and visible is not None and not visible(path[k + 1]):
            break
        if not (near or passed):
            break
        k += 1
    return k


def _grid_with_obstacles(grid: Grid, dyn, x: float, y: float, radius: float) -> Grid:
    """A copy of ``grid`` with the cells under the moving squares blocked (ea-dfa+'s replan round
    them); the robot's own cell and those it touches stay free so the replan can start."""
    occ = grid.occ.copy()
    res, (ox, oy) = grid.res, grid.origin
    rows, cols = occ.shape
    for cx, cy, h in zip(dyn[0], dyn[1], dyn[4]):
        c0, c1 = int(math.floor((cx - h - ox) / res)), int(math.floor((cx + h - ox) / res))
        r0, r1 = int(math.floor((cy - h - oy) / res)), int(math.floor((cy + h - oy) / res))
        occ[max(0, r0):min(rows, r1 + 1), max(0, c0):min(cols, c1 + 1)] = 1
    rc0, rc1 = int(math.floor((x - radius - ox) / res)), int(math.floor((x + radius - ox) / res))
    rr0, rr1 = int(math.floor((y - radius - oy) / res)), int(math.floor((y + radius - oy) / res))
    sub = grid.occ[max(0, rr0):min(rows, rr1 + 1), max(0, rc0):min(cols, rc1 + 1)]
    occ[max(0, rr0):min(rows, rr1 + 1), max(0, rc0):min(cols, rc1 + 1)] = sub
    return Grid(occ=occ, res=res, origin=grid.origin, source=grid.source, meta=grid.meta)


class _FastRun:
    """The fast path of the loop (``sim.fast``, default on). Per control step: ``dwa_rollouts``
    (through its dispatcher, as ``LocalPlanner.rollouts``), numpy's ``arctan2`` for the heading
    term, then one ``kernels.step.fused_step`` call that scores, records into preallocated arrays,
    moves the robot and the squares and measures the gaps. Only the loop's control logic (local
    goals, replans, contacts, clocks) stays in Python, shared with the reference path.
    ``ok`` is False when a plugin in use is not built in (the Python path then runs)."""

    def __init__(self, planner: LocalPlanner, grid: Grid, obstacles, sim_cfg, n_steps_max: int, x, y, th):
        params = planner.fast_params(sim_cfg.pause_radius)
        self.ok = params is not None
        if not self.ok:
            return
        from .kernels.step import (
            IP_NAMES,
            REC_F,
            REC_I,
            combine_footprints,
            fused_step,
            goal_offsets,
            start_obstacles,
        )

        self.kernel, self.goal_offsets, self.combine = fused_step, goal_offsets, combine_footprints
        self.fp, self.ip = params
        self.heading = bool(self.ip[IP_NAMES.index("heading")])
        self.of, self.legs = obstacle_arrays(obstacles)
        self.st = np.array([x, y, th, 0.0, 0.0, x, y], dtype=np.float64)
        self.dyn = np.zeros((5, len(obstacles)))
        self.cap = max(1, min(n_steps_max, 4096))
        self.rec_f = np.empty((len(REC_F), self.cap))
        self.rec_i = np.empty((len(REC_I), self.cap), np.int64)
        self.obs = np.empty((self.cap + 1, len(obstacles), 2))
        self.names_f, self.names_i = REC_F, REC_I
        self.i_ms = REC_F.index("step_ms")  # the one column the loop writes itself
        self.both = planner.two_footprints(self.dyn)
        start_obstacles(self.of, self.legs, self.dyn, self.obs)

    def grow(self) -> None:
        """Double the record's capacity (it starts at min(steps allowed, 4096))."""
        n = self.cap
        self.cap = 2 * n
        for name in ("rec_f", "rec_i"):
            old = getattr(self, name)
            new = np.empty((old.shape[0], self.cap), old.dtype)
            new[:, :n] = old
            setattr(self, name, new)
        obs = np.empty((self.cap + 1,) + self.obs.shape[1:])
        obs[:n + 1] = self.obs[:n + 1]
        self.obs = obs

    def steps(self, n: int) -> dict[str, np.ndarray]:
        """The record of steps 0..n-1 as the reference path's arrays (same names, order, dtypes)."""
        if n == 0:
            return {name: np.asarray([]) for name in REC_NAMES}
        cols = {name: self.rec_f[j, :n].copy() for j, name in enumerate(self.names_f)}
        cols.update({name: self.rec_i[j, :n].copy() for j, name in enumerate(self.names_i)})
        return {name: cols[name] for name in REC_NAMES}


def simulate(scn: Scenario, grid: Grid, seed: int | None = None, field_=None) -> RunResult:
    seed = scn.sim.seed if seed is None else seed
    lp_cfg, sim, robot = scn.local_planner, scn.sim, scn.robot
    warm_kernels()
    t_wall0 = time.perf_counter()
    result = plan(grid, scn.start, scn.goal, scn.global_planner, robot, field=field_)
    path = result.final.points.copy()
    global_paths = [path.copy()]
    target = (float(scn.goal[0]), float(scn.goal[1]))
    obstacles = build_obstacles(scn.obstacles, seed, sim.jitter, sim.jitter_pos, sim.jitter_speed)
    planner = LocalPlanner(lp_cfg, robot, grid)
    dt = lp_cfg.dt
    # initial heading (SPEC §5.2, improvement 1)
    x, y = float(scn.start[0]), float(scn.start[1])
    if lp_cfg.initial_heading == "path":
        th = math.atan2(path[1, 1] - y, path[1, 0] - x)
    elif lp_cfg.initial_heading == "target":
        th = math.atan2(target[1] - y, target[0] - x)
    else:
        th = math.radians(lp_cfg.initial_heading_deg)
    v = w = 0.0
    k = 1
    switch = lp_cfg.switch_radius * grid.res
    rho_point = (x, y)
    n_steps_max = int(math.ceil(sim.max_time / dt))
    fast = _FastRun(planner, grid, obstacles, sim, n_steps_max, x, y, th) if sim.fast else None
    if fast is not None and not fast.ok:
        fast = None  # a plugin in use is not built in: the Python path
    rec: dict[str, list] = {n: [] for n in REC_NAMES}
    obs_track = [np.array([o.position(0.0) for o in obstacles]).reshape(len(obstacles), 2)] if fast is None else []
    events: list[dict] = []
    contacts = {"static": 0, "dynamic": 0, "dynamic_moving": 0, "dynamic_standing": 0}
    in_contact = {"static": False, "dynamic": False}
    min_gap = math.inf
    # deadlock / no-progress clocks (paused near moving obstacles)
    active = 0.0
    hist: list[tuple[float, float, float]] = [(0.0, x, y)]
    j_hist = 0  # the deadlock window's start in hist (only moves forward; see below)
    d_target = math.hypot(target[0] - x, target[1] - y)
    best_d = d_target
    ref_best, ref_time = best_d, 0.0
    clock0 = 0.0  # active time at which the deadlock clock last (re)started
    replans = 0
    outcome = "timeout"
    t = 0.0
    step = 0
    k_rec = k
    step_time = 0.0
    dyn, dyn_t = None, None  # the obstacle state and the time it was computed for
    n_obs = len(obstacles)
    if fast is not None:
        import eadfa_cli.kernels.rollout as _ro

        dyn = fast.dyn  # (5, K), updated in place by every step
        roll = _ro.dwa_rollouts  # looked up per run, as LocalPlanner.rollouts does per call
        kernel, offsets, combine = fast.kernel, fast.goal_offsets, fast.combine
        fp, ip, of, legs, st = fast.fp, fast.ip, fast.of, fast.legs, fast.st
        rec_f, rec_i, obs = fast.rec_f, fast.rec_i, fast.obs
        occ, res, ox, oy = grid.occ, grid.res, grid.origin[0], grid.origin[1]
        rargs = (robot.v_min, robot.v_max, planner.w_max, robot.a_v, planner.a_w, lp_cfg.v_res, planner.w_res, dt,
                 lp_cfg.predict_time, robot.radius, planner.cap)
        d0, d1, d2, d3, d4 = dyn
        mode = DYN_MODES[lp_cfg.dynamic_obstacles]
        both, heading, i_ms = fast.both, fast.heading, fast.i_ms
        nc_buf = 64
        dxb, dyb, phib = np.zeros(nc_buf), np.zeros(nc_buf), np.zeros(nc_buf)
        arctan2 = np.arctan2
    visible = None
    if lp_cfg.goal_visibility and lp_cfg.guidance == "path":
        from .kernels.geometry import segment_clearance

        # the sight line may graze but not cross a blocked cell: with a margin (0.2 m) a robot
        # beside a wall end "lost" a goal it could see and replanned round the far side of the
        # block (30x30 S1 jittered: straight into the slow crosser's lane)
        sight = 1e-6

        def visible(p):
            return segment_clearance(grid.occ, grid.res, grid.origin[0], grid.origin[1], x, y,
                                     float(p[0]), float(p[1]), sight, sight) >= sight
    hidden_since = None  # simulated time from which the local goal has been out of sight

    def replan_from(px, py):
        """Global replan from the robot (ea-dfa+), round the moving squares where they stand now
        when ``replan_around_obstacles`` (falling back to the static map if that finds no path)."""
        if lp_cfg.replan_around_obstacles and dyn is not None and len(dyn[0]):
            try:
                g2 = _grid_with_obstacles(grid, dyn, px, py, robot.radius)
                return plan(g2, (px, py), target, scn.global_planner, robot).final.points
            except EadfaError:
                pass
        return plan(grid, (px, py), target, scn.global_planner, robot, field=field_).final.points
    sight_replans = 0
    while step < n_steps_max:
        if d_target < lp_cfg.goal_tolerance:
            outcome = "reached"
            break
        if sim.wall_time_limit and time.perf_counter() - t_wall0 > sim.wall_time_limit:
            outcome = "wall_time"
            break
        if lp_cfg.guidance == "path":
            k = _advance_goal(path, k, x, y, switch, visible)
            goal = (float(path[k, 0]), float(path[k, 1]))
            if visible is not None and lp_cfg.replan:
                # goal visibility: a local goal out of sight for visibility_replan_after seconds
                # (a detour round a moving obstacle took the robot behind a wall) -> replan from here
                if visible(goal):
                    hidden_since = None
                elif hidden_since is None:
                    hidden_since = t
                elif t - hidden_since >= lp_cfg.visibility_replan_after:
                    try:
                        new = replan_from(x, y)
                    except EadfaError:
                        new = None
                    hidden_since = None
                    if new is not None:
                        sight_replans += 1
                        path = new.copy()
                        global_paths.append(path.copy())
                        k = _advance_goal(path, 1, x, y, switch, visible)
                        goal = (float(path[k, 0]), float(path[k, 1]))
                        events.append({"t": t, "kind": "replan", "reason": "goal_hidden", "x": x, "y": y})
        else:
            goal = target
        k_rec = k
        if fast is not None:
            if step >= fast.cap:
                fast.grow()
                rec_f, rec_i, obs = fast.rec_f, fast.rec_i, fast.obs
            t0 = time.perf_counter()
            out = roll(occ, res, ox, oy, x, y, th, v, w, *rargs, d0, d1, d2, d3, d4, mode, False)
            if both:  # the squares' present footprints too (LocalPlanner.rollouts)
                combine(out, roll(occ, res, ox, oy, x, y, th, v, w, *rargs, d0, d1, d2, d3, d4, 1, False))
            c_v, c_w, c_end, c_end_gap, c_min_gap, _, c_d_gap, c_first, _ = out
            if heading:
                # the heading term's bearings, with numpy's arctan2 as the Heading plugin (its SIMD
                # arctan2 and libm's atan2 differ in the last bit for a few per cent of inputs)
                nc = len(c_v)
                if nc > nc_buf:
                    nc_buf = 2 * nc
                    dxb, dyb, phib = np.zeros(nc_buf), np.zeros(nc_buf), np.zeros(nc_buf)
                offsets(c_end, goal[0], goal[1], dxb, dyb)
                arctan2(dyb, dxb, out=phib)
            x, y, th, v, w, gs, gd, near_c = kernel(occ, fp, ip, of, legs, st, dyn, rec_f, rec_i, obs, c_v, c_w, c_end,
                                                    c_end_gap, c_min_gap, c_d_gap, c_first, phib, step, k, goal[0],
                                                    goal[1], d_target)
            t1 = time.perf_counter()
            step_time += t1 - t0
            rec_f[i_ms, step] = 1000 * (t1 - t0)
            near = near_c == 1 or (near_c == 2 and any(
                math.hypot(dyn[0][i] - x, dyn[1][i] - y) < sim.pause_radius + dyn[4][i] for i in range(n_obs)))
            t = (step + 1) * dt
            step += 1
        else:
            dyn = state_arrays(obstacles, t) if dyn_t != t else dyn  # computed after the last move
            t0 = time.perf_counter()
            dec, _, _ = planner.evaluate((x, y, th, v, w), goal, target, dyn, rho_point)
            step_time += time.perf_counter() - t0
            for name, val in (("t", t), ("x", x), ("y", y), ("theta", th), ("goal_x", goal[0]), ("goal_y", goal[1]),
                              ("k", k), ("beta", dec.beta), ("rho", dec.rho), ("n_cand", dec.n_candidates),
                              ("n_adm", dec.n_admissible), ("chosen", dec.index), ("rho_x", rho_point[0]),
                              ("rho_y", rho_point[1]), ("step_ms", 1000 * (time.perf_counter() - t0))):
                rec[name].append(val)
            rec["v"].append(dec.v)
            rec["w"].append(dec.w)
            for name in ("heading", "safety", "velocity", "G"):
                rec[name].append(dec.terms.get(name, 0.0))
            # move one cycle (the rollout's first step)
            v, w = dec.v, dec.w
            x += v * dt * math.cos(th)
            y += v * dt * math.sin(th)
            th += w * dt
            th = (th + math.pi) % (2 * math.pi) - math.pi
            t = (step + 1) * dt
            step += 1
            rho_point = (dec.end[0], dec.end[1]) if dec.index >= 0 else (x, y)
            dyn = state_arrays(obstacles, t)
            dyn_t = t
            obs_track.append(np.column_stack([dyn[0], dyn[1]]) if obstacles else np.zeros((0, 2)))
            gs, gd = _point_gaps(grid, robot.radius, x, y, dyn[0], dyn[1], dyn[4])
            rec["gap_static"].append(gs)
            rec["gap_dynamic"].append(gd if math.isfinite(gd) else np.nan)
            near = any(math.hypot(dyn[0][i] - x, dyn[1][i] - y) < sim.pause_radius + dyn[4][i]
                       for i in range(n_obs))
        min_gap = min(min_gap, gs, gd)
        if gs <= 0.0 or gd <= 0.0 or in_contact["static"] or in_contact["dynamic"]:
            for kind, gap in (("static", gs), ("dynamic", gd)):
                now = gap <= 0.0
                if now and not in_contact[kind]:
                    contacts[kind] += 1
                    ev = {"t": t, "kind": kind, "x": x, "y": y, "v": v, "gap": gap}
                    if kind == "dynamic":
                        moving = v >= sim.moving_threshold
                        contacts["dynamic_moving" if moving else "dynamic_standing"] += 1
                        ev["robot"] = "moving" if moving else "standing"
                    events.append(ev)
                in_contact[kind] = now
        if sim.stop_on_collision and (in_contact["static"] or in_contact["dynamic"]):
            outcome = "collision"
            break
        # clocks (paused while a moving obstacle is near)
        if not near:
            active += dt
            hist.append((active, x, y))
        d_target = math.hypot(target[0] - x, target[1] - y)  # also the next step's "reached" test
        best_d = min(best_d, d_target)
        if best_d < ref_best - sim.no_progress_dist or (lp_cfg.guidance == "path" and k_rec != k):
            ref_best, ref_time = best_d, active
        stuck = None
        # the window must lie wholly after the last (re)start: after a replan ``hist`` held only the
        # current pose, so the very next step compared the robot with itself (displacement 0) and
        # declared a new deadlock -- all max_replans replans were spent in 3 consecutive steps
        if active - clock0 >= sim.deadlock_time:
            # the last entry at or before active - deadlock_time (else entry 0): hist's times rise
            # and so does the bound, so the index only moves forward (a scan back from the end
            # walked ~100 entries every step)
            bound = active - sim.deadlock_time
            while j_hist + 1 < len(hist) and hist[j_hist + 1][0] <= bound:
                j_hist += 1
            if math.hypot(x - hist[j_hist][1], y - hist[j_hist][2]) < sim.deadlock_dist:
                stuck = "deadlock"
        if stuck is None and active - ref_time >= sim.no_progress_time:
            stuck = "no_progress"
        if stuck:
            if lp_cfg.replan and replans < lp_cfg.max_replans:
                replans += 1
                try:
                    new = replan_from(x, y)
                except EadfaError:
                    outcome = stuck
                    break
                path = new.copy()
                global_paths.append(path.copy())
                k = 1
                events.append({"t": t, "kind": "replan", "reason": stuck, "x": x, "y": y})
                hist = [(active, x, y)]
                j_hist = 0
                clock0 = active
                ref_best, ref_time = best_d, active
                continue
            outcome = stuck
            break
    compute_s = time.perf_counter() - t_wall0
    if fast is not None:
        steps = fast.steps(step)
        obs_arr = fast.obs[:step + 1].copy()
    else:
        steps = {n: np.asarray(vals) for n, vals in rec.items()}
        obs_arr = np.array(obs_track)
    xs = np.append(steps["x"], x) if step else np.array([x])
    ys = np.append(steps["y"], y) if step else np.array([y])
    length = float(np.hypot(np.diff(xs), np.diff(ys)).sum())
    ths = np.append(steps["theta"], th) if step else np.array([th])
    dth = np.mod(np.diff(ths) + np.pi, 2 * np.pi) - np.pi
    travel = step * dt
    metrics = {
        "outcome": outcome,
        "reached": outcome == "reached",
        "length": length,
        "travel_time": travel,
        "avg_speed": length / travel if travel > 0 else 0.0,
        "collisions": {"static": contacts["static"], "dynamic": contacts["dynamic"],
                       "dynamic_moving": contacts["dynamic_moving"], "dynamic_standing": contacts["dynamic_standing"]},
        "min_gap": float(min_gap) if math.isfinite(min_gap) else None,
        "heading_change_deg": float(np.degrees(np.abs(dth).sum())),
        "steps": step,
        "replans": replans + sight_replans,
        "compute_s": compute_s,
        "step_ms": 1000.0 * step_time / step if step else 0.0,
        "global_length": float(result.final.stats.length),
        "global_points": int(result.final.stats.transition_points),
        "final_pose": [x, y, th],
    }
    return RunResult(metrics=metrics, steps=steps, obstacles=obs_arr, global_paths=global_paths,
                     obstacle_sizes=[o.size for o in obstacles], events=events,
                     config=scn.model_dump(mode="json"), seed=seed, extra={"fast_path": fast is not None})
