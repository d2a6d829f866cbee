"""Stuck and oscillation detection, the ``stuck`` event, and the recovery behaviours (``[recovery]``).

``StillWatch`` runs in every run, whatever the planner: once the robot has moved less than
``recovery.stuck_dist`` for ``recovery.stuck_time`` s while not reached it records one ``stuck``
event per still spell, saying what it stands beside (a parked obstacle, a moving one, a wall or
open space, each within the robot's ``safety_distance``). Nothing it does changes the motion.

``RecoveryController`` runs only with ``recovery.behaviours``: on a stuck spell, an oscillation
(the turn rate changed sign ``oscillation_flips`` times within ``oscillation_time`` while the
robot moved less than ``oscillation_dist``), or no progress (the distance to the local goal did
not shrink by ``progress_dist`` in ``progress_time``, not counting time with a moving square
within reach of the rollouts, v_max * predict_time: circling on the spot), or, for behaviours that answer it, an approach
(the robot has stood for 1 s and a moving square, going on at its velocity, would come within
``approach_dist`` of it in ``approach_time``), it starts the next behaviour of the list
that accepts (``Recovery.start``), and while one runs, its commands replace the DWA's. Each
command is clipped to the dynamic window and rolled out for ``check_time`` with the control
step's own rollout kernel, against the walls and the squares as the configured predictor sees
them; one that touches, or comes closer than ``margin`` (or than the robot already is) to a wall
or a square, is not sent and ends the behaviour. Every behaviour run is a ``recovery`` event:
its name, trigger, start ``t`` and end ``t_end``, and how it ended (done, refused, timeout).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: a recovery's command in the run record: ``chosen`` of the step (-1 is braking)
RECOVERY_CHOICE = -2
#: m/s: a moving obstacle slower than this stands still (parked, or waiting to start): it pauses
#: no clock, no wait waits for it, it approaches nobody, and a robot beside it is beside a parked one
STILL_SPEED = 1e-4


def is_moving(vx, vy):
    """Whether an obstacle with velocity (vx, vy) moves (``STILL_SPEED``); works on arrays too."""
    return vx * vx + vy * vy > STILL_SPEED * STILL_SPEED


def beside(gap_static: float, gap_dynamic: float, dyn_speed: float, near: float) -> str:
    """What a robot standing still is beside: ``parked obstacle`` (a square that is not moving,
    within ``near`` m), ``moving obstacle``, ``wall``, else ``open space``."""
    if math.isfinite(gap_dynamic) and gap_dynamic < near and gap_dynamic <= gap_static + near:
        return "parked obstacle" if dyn_speed <= STILL_SPEED else "moving obstacle"
    if gap_static < near:
        return "wall"
    return "open space"


class StillWatch:
    """The robot's recent poses; ``stuck`` and ``oscillating`` over the configured windows."""

    def __init__(self, rcfg, dt: float):
        self.cfg, self.dt = rcfg, dt
        self.n_still = max(1, int(round(rcfg.stuck_time / dt)))
        self.n_osc = max(1, int(round(rcfg.oscillation_time / dt)))
        self.n = max(self.n_still, self.n_osc) + 1
        self.buf = np.zeros((self.n, 3))  # x, y, w: a ring
        self.count = 0
        self.spell = False  # inside a still spell already reported
        self.reported_t = -math.inf  # when the last stuck event was recorded
        self.goal = None  # the local goal whose distance the progress test watches
        self.best, self.best_t, self.t = math.inf, 0.0, 0.0

    def reset(self) -> None:
        self.count = 0
        self.best, self.best_t = math.inf, self.t

    def progress(self, t: float, goal: tuple[float, float], d_goal: float, near_moving: bool) -> None:
        """After a step at time t: the distance to the local goal (a new goal restarts the test);
        time with a moving square within reach of the rollouts (``near_moving``) does not count:
        a robot that yields to one is not stuck."""
        if near_moving:
            self.best_t += t - self.t
        self.t = t
        if goal != self.goal:
            self.goal, self.best, self.best_t = goal, d_goal, t
        elif d_goal < self.best - self.cfg.progress_dist:
            self.best, self.best_t = d_goal, t

    def no_progress(self) -> bool:
        return self.t - self.best_t >= self.cfg.progress_time

    def standing(self, seconds: float = 1.0) -> bool:
        """The robot moved less than 1 cm over the last ``seconds``."""
        m = max(1, int(round(seconds / self.dt)))
        if self.count < m + 1 or m + 1 > self.n:
            return False
        h = self._last(m + 1)
        return bool(np.hypot(h[:, 0] - h[-1, 0], h[:, 1] - h[-1, 1]).max() < 0.01)

    def _last(self, m: int) -> np.ndarray:
        idx = (np.arange(self.count - m, self.count)) % self.n
        return self.buf[idx]

    def push(self, x: float, y: float, w: float) -> None:
        self.buf[self.count % self.n] = (x, y, w)
        self.count += 1

    def stuck(self) -> bool:
        """Every pose of the last ``stuck_time`` within ``stuck_dist`` of the present one."""
        if self.count < self.n_still + 1:
            return False
        # the window's first pose alone settles it whenever it is too far (the usual case of a
        # moving robot): the same distance as below, so the same answer, without the window
        first = self.buf[(self.count - 1 - self.n_still) % self.n]
        last = self.buf[(self.count - 1) % self.n]
        if not np.hypot(first[0] - last[0], first[1] - last[1]) < self.cfg.stuck_dist:
            return False
        h = self._last(self.n_still + 1)
        d = np.hypot(h[:, 0] - h[-1, 0], h[:, 1] - h[-1, 1])
        return bool(d.max() < self.cfg.stuck_dist)

    def oscillating(self) -> bool:
        if self.count < self.n_osc + 1:
            return False
        h = self._last(self.n_osc + 1)
        w = h[:, 2][np.abs(h[:, 2]) > 1e-3]
        flips = int(np.count_nonzero(np.sign(w[1:]) != np.sign(w[:-1]))) if len(w) > 1 else 0
        moved = float(np.hypot(h[:, 0] - h[-1, 0], h[:, 1] - h[-1, 1]).max())
        return flips >= self.cfg.oscillation_flips and moved < self.cfg.oscillation_dist

    def stuck_event(self, t, x, y, gap_static, gap_dynamic, dyn, near: float) -> dict | None:
        """The ``stuck`` event at the start of a still spell (None within one, or when moving). A
        spell that starts again within ``stuck_time`` of the last event is the same one: a robot
        edging about at the ``stuck_dist`` threshold leaves one event, not one a step."""
        if not self.stuck():
            self.spell = False
            return None
        if self.spell:
            return None
        self.spell = True
        if t - self.reported_t < self.cfg.stuck_time:
            return None
        self.reported_t = t
        speed = nearest_speed(dyn, x, y)
        return {"t": t, "kind": "stuck", "x": x, "y": y, "still_s": self.cfg.stuck_time,
                "beside": beside(gap_static, gap_dynamic, speed, near),
                "gap_static": float(gap_static), "gap_dynamic": float(gap_dynamic)}


def box_distances(dyn: np.ndarray, x: float, y: float) -> np.ndarray:
    """Distance (m) from (x, y) to each obstacle's square (a disc's bounding square)."""
    return np.hypot(np.maximum(np.abs(dyn["x"] - x) - dyn["half"], 0.0), np.maximum(np.abs(dyn["y"] - y) - dyn["half"], 0.0))


def moving_within(dyn: np.ndarray, x: float, y: float, reach: float) -> bool:
    """A moving square within ``reach`` m of (x, y) (box distance)."""
    if len(dyn) == 0:
        return False
    d = box_distances(dyn, x, y)
    return bool(np.any((d < reach) & is_moving(dyn["vx"], dyn["vy"])))


def nearest_speed(dyn: np.ndarray, x: float, y: float) -> float:
    """Speed (m/s) of the square whose box is nearest (x, y); inf when there is none."""
    if len(dyn) == 0:
        return math.inf
    d = box_distances(dyn, x, y)
    k = int(np.argmin(d))
    return float(math.hypot(dyn["vx"][k], dyn["vy"][k]))


@dataclass
class RecoveryContext:
    """What a recovery behaviour reads at one control step (m, s, rad)."""

    t: float
    state: tuple[float, float, float, float, float]  # x, y, theta, v, w (the command of the step before)
    goal: tuple[float, float]  # the local goal
    dyn: np.ndarray  # the squares as sensed (``layouts.OBSTACLE_STATE``)
    gaps: tuple[float, float]  # the robot's static and dynamic gaps now
    trigger: str  # stuck | oscillation | no_progress | approach
    robot: object  # RobotConfig
    dt: float
    controller: RecoveryController = field(repr=False)

    def free_heading(self, look: float = 3.0, n: int = 16) -> tuple[float, float]:
        """(heading, free length): of ``n`` directions round the robot, the one along which it
        can go farthest (up to ``look`` m) keeping ``margin`` from walls and squares; ties go to
        the direction nearest the local goal's bearing."""
        return self.controller.free_heading(self, look, n)

    def moving_near(self, within: float) -> bool:
        """A moving obstacle within ``within`` m of the robot (box distance)."""
        return moving_within(self.dyn, self.state[0], self.state[1], within)

    def approaching(self, horizon: float = 3.0, within: float = 1.0) -> int:
        """Index of the moving square that, moving on at its velocity, comes within ``within`` m
        of the robot standing here in the next ``horizon`` s and is closing in (-1: none)."""
        x, y = self.state[0], self.state[1]
        best, best_k = math.inf, -1
        for k, o in enumerate(self.dyn):
            if not is_moving(o["vx"], o["vy"]):
                continue
            rx, ry = x - o["x"], y - o["y"]
            if rx * o["vx"] + ry * o["vy"] <= 0:  # moving away
                continue
            for tt in np.linspace(0.0, horizon, 16):
                cx, cy = o["x"] + o["vx"] * tt, o["y"] + o["vy"] * tt
                gap = math.hypot(max(abs(x - cx) - o["half"], 0.0), max(abs(y - cy) - o["half"], 0.0))
                if gap < within and tt < best:
                    best, best_k = tt, k
                    break
        return best_k

    def rollouts(self) -> np.ndarray:
        """The dynamic window's candidates rolled out for ``check_time`` (``layouts.CANDIDATE``)."""
        return self.controller.window_rollouts(self)

    def replan(self) -> bool:
        """A global replan from here (it counts against ``max_replans``); False if none was made."""
        return self.controller.replan_fn(self.state[0], self.state[1], self.t)


class RecoveryController:
    """Runs the configured behaviours (see the module docstring)."""

    def __init__(self, rcfg, planner, robot, replan_fn):
        from ..local_planner import _plugin

        self.cfg, self.planner, self.robot, self.replan_fn = rcfg, planner, robot, replan_fn
        unknown = sorted(set(rcfg.params) - set(rcfg.behaviours))
        if unknown:
            from ..errors import ConfigError

            raise ConfigError(f"recovery.params.{unknown[0]}: not in recovery.behaviours {rcfg.behaviours}")
        self.behaviours = [(name, _plugin("recovery", name, rcfg.params.get(name), f"recovery.behaviours.{name}"))
                           for name in rcfg.behaviours]
        self.watch_approach = any("approach" in plug.triggers for _, plug in self.behaviours)
        self.next = 0
        self.active = None  # (name, plugin, event)
        self.cooldown_until = -math.inf
        w = planner.window[0]
        self._pinned = planner.window.copy()
        self._pinned[0]["predict_time"] = rcfg.check_time
        self._wide = self._pinned.copy()
        p = self._pinned[0]
        p["a_v"], p["a_w"], p["v_samples"], p["w_samples"], p["v_res"] = 1e9, 1e9, 2, 3, 1.0
        self.limits = (float(w["v_min"]), float(w["v_max"]), float(w["w_max"]), float(w["a_v"]), float(w["a_w"]))

    @property
    def running(self) -> bool:
        return self.active is not None

    def trigger(self, t: float, watch: StillWatch, make_ctx, events: list) -> None:
        """After a step: start a behaviour if the robot is stuck or oscillating."""
        if self.active is not None or not self.behaviours or t < self.cooldown_until:
            return
        reason = ("stuck" if watch.stuck() else "oscillation" if watch.oscillating()
                  else "no_progress" if watch.no_progress() else None)
        ctx = None
        if reason is None and self.watch_approach and watch.standing():
            ctx = make_ctx("approach")
            if ctx.approaching(self.cfg.approach_time, self.cfg.approach_dist) >= 0:
                reason = "approach"
        if reason is None:
            return
        ctx = make_ctx(reason) if ctx is None else ctx
        for i in range(len(self.behaviours)):
            j = (self.next + i) % len(self.behaviours)
            name, plug = self.behaviours[j]
            if reason in plug.triggers and plug.start(ctx):
                self.next = (j + 1) % len(self.behaviours)
                ev = {"t": t, "kind": "recovery", "behaviour": name, "trigger": reason,
                      "x": ctx.state[0], "y": ctx.state[1], "t_end": t, "result": "running"}
                events.append(ev)
                self.active = (name, plug, ev)
                return
        self.cooldown_until = t + self.cfg.cooldown  # nothing applies here now

    def command(self, ctx: RecoveryContext, watch: StillWatch) -> tuple[float, float] | None:
        """The running behaviour's command for this step, checked; None: the DWA decides."""
        name, plug, ev = self.active
        want = plug.command(ctx)
        if want is None:
            return self._end(ctx.t, "done", watch)
        v, w = self.clip(ctx.state, *want)
        if not self.safe(ctx, v, w):
            return self._end(ctx.t, "refused", watch)
        ev["t_end"] = ctx.t + ctx.dt
        return v, w

    def _end(self, t: float, result: str, watch: StillWatch) -> None:
        self.active[2]["result"] = result
        self.active[2]["t_end"] = t
        self.active = None
        self.cooldown_until = t + self.cfg.cooldown
        watch.reset()
        return None

    def clip(self, state, v: float, w: float) -> tuple[float, float]:
        """(v, w) within the robot's limits and one step's acceleration from the last command."""
        v_min, v_max, w_max, a_v, a_w = self.limits
        dt = self.planner.cfg.dt
        v0, w0 = state[3], state[4]
        v = min(max(v, v_min, v0 - a_v * dt), v_max, v0 + a_v * dt)
        w = min(max(w, -w_max, w0 - a_w * dt), w_max, w0 + a_w * dt)
        return float(v), float(w)

    def safe(self, ctx: RecoveryContext, v: float, w: float) -> bool:
        """(v, w) held for ``check_time`` touches nothing and keeps ``margin`` (or the gap the robot
        has now, if smaller) to the walls and to the squares as the predictor sees them."""
        p = self._pinned[0]
        p["v_min"], p["v_max"] = v, v
        p["w_max"] = p["w_res"] = max(abs(w), 1e-9)
        x, y, th = ctx.state[:3]
        cands, _ = self.planner.rollouts((x, y, th, v, w), ctx.dyn, window=self._pinned)
        c = cands[int(np.argmin(np.abs(cands["w"] - w)))]
        margin = self.cfg.margin
        gs, gd = ctx.gaps
        return bool(c["first_contact"] < 0 and c["static_gap"] >= min(margin, gs) - 1e-9
                    and c["dynamic_gap"] >= min(margin, gd) - 1e-9)

    def window_rollouts(self, ctx: RecoveryContext) -> np.ndarray:
        x, y, th, v, w = ctx.state
        return self.planner.rollouts((x, y, th, v, w), ctx.dyn, window=self._wide)[0]

    def free_heading(self, ctx: RecoveryContext, look: float, n: int) -> tuple[float, float]:
        from ..kernels.geometry import point_clearance

        x, y, th = ctx.state[:3]
        occ, res, ox, oy = self.planner.map_args
        need = self.planner.footprint.circumscribed + self.cfg.margin
        ang = th + np.arange(n) * (2.0 * math.pi / n)
        m = int(math.ceil(look / (0.5 * min(res, need))))
        step = look / m
        s = np.arange(1, m + 1) * step  # up to look, at most half a cell or half the needed clearance apart
        free = np.zeros(n)
        for k in range(n):  # march out along each direction to the first pose that would not fit
            c, si = math.cos(ang[k]), math.sin(ang[k])
            for d in s:
                px, py = x + c * d, y + si * d
                if point_clearance(occ, res, ox, oy, px, py, need + 1e-9) < need:
                    break
                if len(ctx.dyn) and float(np.min(box_distances(ctx.dyn, px, py))) < need:
                    break
                free[k] = d
        bearing = math.atan2(ctx.goal[1] - y, ctx.goal[0] - x)
        off = np.abs((ang - bearing + math.pi) % (2.0 * math.pi) - math.pi)
        k = int(np.lexsort((off, -np.round(free / step)))[0])
        return float(math.atan2(math.sin(ang[k]), math.cos(ang[k]))), float(free[k])
