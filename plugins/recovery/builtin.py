"""The built-in recovery behaviours. Each wants a command per step; the core clips it to the
dynamic window and refuses one that would touch or close in on a wall or a square
(``eadfa_cli/sim/recovery.py``)."""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict

from eadfa_cli.plugin_api import Recovery, param
from eadfa_cli.registry import register


def _angle(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class _Timed(Recovery):
    """A behaviour that gives up after ``max_time`` s."""

    def _begin(self, ctx) -> None:
        self.t0 = ctx.t

    def _expired(self, ctx) -> bool:
        return ctx.t - self.t0 >= self.params.max_time


class RotateParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    look: float = param(3.0, "how far free space is looked for along each direction", "m", gt=0)
    directions: int = param(16, "directions looked along, evenly round the robot", "", ge=4, le=360)
    tolerance_deg: float = param(10.0, "done once the heading is this close to the free direction", "deg", gt=0)
    speed_deg: float = param(30.0, "the turn rate wanted (the robot's limits clip it)", "deg/s", gt=0)
    max_time: float = param(8.0, "gives up after this long", "s", gt=0)


@register("recovery", "rotate")
class Rotate(_Timed):
    summary = "turn in place toward the direction with the most free space (ties: toward the local goal)"
    Params = RotateParams

    def start(self, ctx) -> bool:
        self.heading, free = ctx.free_heading(self.params.look, self.params.directions)
        self._begin(ctx)
        return free > 0 and abs(_angle(self.heading - ctx.state[2])) > math.radians(self.params.tolerance_deg)

    def command(self, ctx):
        diff = _angle(self.heading - ctx.state[2])
        if abs(diff) <= math.radians(self.params.tolerance_deg) or self._expired(ctx):
            return None
        a_w = math.radians(ctx.robot.a_w_deg)
        w = min(math.radians(self.params.speed_deg), math.sqrt(2.0 * a_w * abs(diff)))  # slows to stop on it
        return 0.0, math.copysign(w, diff)


class BackupParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    distance: float = param(0.3, "how far to back up", "m", gt=0)
    speed: float = param(0.1, "the reverse speed wanted (at most -robot.v_min)", "m/s", gt=0)
    max_time: float = param(6.0, "gives up after this long", "s", gt=0)


@register("recovery", "backup")
class Backup(_Timed):
    summary = "drive straight back (only a robot with v_min < 0)"
    Params = BackupParams

    def start(self, ctx) -> bool:
        if ctx.robot.v_min >= 0:
            return False
        self.x0, self.y0 = ctx.state[0], ctx.state[1]
        self._begin(ctx)
        return True

    def command(self, ctx):
        if math.hypot(ctx.state[0] - self.x0, ctx.state[1] - self.y0) >= self.params.distance or self._expired(ctx):
            return None
        return max(ctx.robot.v_min, -self.params.speed), 0.0


class WaitParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    duration: float = param(3.0, "how long to stand still", "s", gt=0)
    only_near: float = param(2.0, "waits only with a moving square this close (0: always)", "m", ge=0)


@register("recovery", "wait")
class Wait(Recovery):
    summary = "stand still for a while (for a moving square nearby to pass)"
    Params = WaitParams

    def start(self, ctx) -> bool:
        near = self.params.only_near
        if near > 0 and not ctx.moving_near(near):
            return False
        self.t0 = ctx.t
        return True

    def command(self, ctx):
        return None if ctx.t - self.t0 >= self.params.duration else (0.0, 0.0)


@register("recovery", "replan")
class Replan(Recovery):
    summary = "a global replan from where the robot stands (counts against local_planner.max_replans)"

    def start(self, ctx) -> bool:
        return ctx.replan()

    def command(self, ctx):
        return None


class RetreatParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    horizon: float = param(3.0, "a square counts as approaching if it gets within `within` in this long", "s", gt=0)
    within: float = param(1.0, "see horizon", "m", gt=0)
    max_time: float = param(5.0, "gives up after this long", "s", gt=0)


@register("recovery", "retreat")
class Retreat(_Timed):
    summary = "move out of the way of a square coming at the robot: the window's rollout that keeps farthest from it"
    Params = RetreatParams
    triggers = ("approach", "stuck", "oscillation", "no_progress")

    def start(self, ctx) -> bool:
        self._begin(ctx)
        return ctx.approaching(self.params.horizon, self.params.within) >= 0

    def command(self, ctx):
        if self._expired(ctx) or ctx.approaching(self.params.horizon, self.params.within) < 0:
            return None
        cands = ctx.rollouts()
        gs = ctx.gaps[0]
        ok = (cands["first_contact"] < 0) & (cands["static_gap"] >= min(ctx.controller.cfg.margin, gs) - 1e-9)
        if not ok.any():
            return None
        i = int(max((i for i in range(len(cands)) if ok[i]), key=lambda i: (cands["dynamic_gap"][i], -abs(cands["v"][i]))))
        return float(cands["v"][i]), float(cands["w"][i])
