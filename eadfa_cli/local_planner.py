"""One DWA control step (SPEC §4): window -> rollouts -> admissibility -> terms -> normalise ->
weighting -> best (v, w). Normalisation and the weighted sum live here, not in the plugins."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydantic import ValidationError

from . import registry
from .config import LocalPlannerConfig, RobotConfig
from .errors import ConfigError, PluginError
from .plugin_api import Candidates, StepContext
from .types import Grid

DYN_MODES = {"ignore": 0, "current": 1, "predictive": 2}


@dataclass(frozen=True)
class Decision:
    v: float
    w: float
    index: int  # chosen candidate, -1 = none admissible (braking)
    n_candidates: int
    n_admissible: int
    beta: float
    rho: float
    end: tuple[float, float, float]  # end pose of the chosen rollout (the "current predicted trajectory")
    terms: dict[str, float]  # chosen candidate's normalised terms and G


@dataclass(frozen=True)
class Explanation:
    """Every candidate of one step: what it was and why it won or lost."""

    v: np.ndarray
    w: np.ndarray
    admissible: np.ndarray
    reason: list[str]  # "" admissible, else why not
    raw: dict[str, np.ndarray]
    normalised: dict[str, np.ndarray]
    weights: dict[str, float | np.ndarray]
    score: np.ndarray
    chosen: int


def _plugin(kind, name, params, key):
    try:
        cls = registry.get(kind, name)
    except PluginError as exc:
        raise PluginError(str(exc), source=key) from None
    try:
        return cls(cls.Params.model_validate(params or {}))
    except ValidationError as exc:
        e = exc.errors()[0]
        raise ConfigError(f"{key} params.{'.'.join(map(str, e['loc']))}: {e['msg']}") from None


def occupancy(grid: Grid, x: float, y: float, dyn_x, dyn_y, dyn_h) -> float:
    """rho: blocked cells among the 8 neighbours of the cell holding (x, y); outside the map and
    cells overlapped by a dynamic square count as blocked (SPEC §4.4)."""
    c, r = grid.world_to_cell(x, y)
    res = grid.res
    ox, oy = grid.origin
    count = 0
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if dr == 0 and dc == 0:
                continue
            cc, rr = c + dc, r + dr
            if grid.blocked(cc, rr):
                count += 1
                continue
            x0, y0 = ox + cc * res, oy + rr * res
            for k in range(len(dyn_x)):
                if (abs(dyn_x[k] - (x0 + 0.5 * res)) < dyn_h[k] + 0.5 * res
                        and abs(dyn_y[k] - (y0 + 0.5 * res)) < dyn_h[k] + 0.5 * res):
                    count += 1
                    break
    return count / 8.0


class LocalPlanner:
    def __init__(self, cfg: LocalPlannerConfig, robot: RobotConfig, grid: Grid):
        self.cfg = cfg
        self.robot = robot
        self.grid = grid
        self.evaluators = {name: _plugin("evaluator", name, None, f"local_planner.weights.{name}")
                           for name, w in cfg.weights.items() if w > 0}
        self.weighting = _plugin("weighting", cfg.weighting, cfg.weighting_params, "local_planner.weighting")
        # d_sat in gap units. The paper measures its distances (d_safe = 0.75 m, d_sat = k_sat*d_safe)
        # to obstacle cell *centres* (SPEC §3: only centre distances reproduce its -8 %), our safety
        # term is a gap to cell *squares*: at a wall face, centre distance = gap + radius + res/2.
        # Saturating the gap at k_sat*d_safe itself (1.5 m) never acted in 2-4 m lanes, so the
        # endpoint-gap spread drowned the heading term (alpha 0.05 < beta0 0.1) and ea-dfa drove
        # past sharp transition points into dead ends (20x20 S1/S2, 30x30 S1 deadlocked). The paper's
        # threshold converted to gap units (0.6 m for k_sat 2) reaches all four maps.
        # ``saturation_reference = "gap"`` keeps SPEC's literal d_sat = k_sat*d_safe on the gap.
        offset = robot.radius + 0.5 * grid.res if cfg.saturation_reference == "cell-centre" else 0.0
        self.d_sat = max(0.0, cfg.k_sat * robot.safety_distance - offset) if cfg.saturation else math.inf
        # Clearance (not gap) cap for the kernel. Saturation is a property of the *score* only
        # (SPEC §4.3; the Safety plugin applies min(dist, d_sat)): capping the kernel at d_sat also
        # capped the braking gap, so ea-dfa could never exceed sqrt(2*a_v*d_sat) = 0.775 m/s < v_max
        # while dwa could. The cap must also cover the braking distance at v_max, or the braking
        # check would reject v_max even in open space.
        cap = max(cfg.clearance_cap, robot.v_max ** 2 / (2.0 * robot.a_v) + 1e-6)
        self.cap = robot.radius + cap
        self.w_max = math.radians(robot.w_max_deg)
        self.a_w = math.radians(robot.a_w_deg)
        self.w_res = math.radians(cfg.w_res_deg)

    def fast_params(self, pause_radius: float = 0.0):
        """The ``fp``/``ip`` arrays of ``kernels.step`` (its module docstring) when its fast path
        reproduces this planner bit for bit: every evaluator in use is a built-in one (heading,
        safety, velocity) and so is the weighting (fixed, adaptive-1/2/3). Else None: a
        third-party plugin takes the Python path, ``evaluate``."""
        from eadfa_plugins.evaluators.terms import Heading, Safety, Velocity
        from eadfa_plugins.weighting.strategies import Adaptive1, Adaptive2, Adaptive3, Fixed

        from .kernels.step import FP_NAMES, IP_NAMES

        cfg, robot = self.cfg, self.robot
        codes = {Heading: 0, Safety: 1, Velocity: 2}
        evals, weights = [], []
        for name, ev in self.evaluators.items():
            if type(ev) not in codes:
                return None
            evals.append(codes[type(ev)])
            weights.append(float(cfg.weights[name]))
        k = rho_th = 0.0
        if "safety" not in cfg.weights:
            weighting = 2
        elif type(self.weighting) is Fixed:
            weighting = 0
        elif type(self.weighting) in (Adaptive1, Adaptive2, Adaptive3):
            weighting = 1
            k, rho_th = float(self.weighting.params.k), float(self.weighting.params.rho_th)
        else:
            return None
        g = self.grid
        f = {"res": g.res, "ox": g.origin[0], "oy": g.origin[1], "a_v": robot.a_v, "a_w": self.a_w, "dt": cfg.dt,
             "radius": robot.radius, "d_sat": self.d_sat, "beta0": cfg.weights.get("safety", 0.0), "k": k,
             "rho_th": rho_th,
             "turn_limit": math.radians(cfg.turn_in_place_deg) if cfg.turn_in_place_deg is not None else 0.0,
             "turn_speed": cfg.turn_speed, "pause_radius": pause_radius}
        for e in range(3):
            f[f"weight_{e}"] = weights[e] if e < len(weights) else 0.0
        i = {"safety_form": {"endpoint": 0, "guarded": 1, "trajectory": 2}[cfg.safety_form],
             "goal_speed_cap": int(cfg.goal_speed_cap), "turn_in_place": int(cfg.turn_in_place_deg is not None),
             "weighting": weighting, "predictive_fallback": int(cfg.dynamic_obstacles == "predictive"),
             "n_eval": len(evals), "heading": int(0 in evals), "rho_per_candidate": int(cfg.rho_mode == "per-candidate")}
        for e in range(3):
            i[f"eval_{e}"] = evals[e] if e < len(evals) else -1
        return (np.array([float(f[n]) for n in FP_NAMES], dtype=np.float64),
                np.array([int(i[n]) for n in IP_NAMES], dtype=np.int64))

    def two_footprints(self, dyn) -> bool:
        """Does ``rollouts`` add a second call for the squares' present footprints?"""
        c = self.cfg
        return c.dynamic_obstacles == "predictive" and c.predictive_footprints == "both" and len(dyn[0]) > 0

    def evaluate_fast(self, state, goal, target, dyn, rho_point, params=None):
        """``evaluate`` (no explanation) through the fast-path kernel ``kernels.step.score_step``:
        the same Decision bit for bit. For tests: ``sim.simulate`` fuses the scoring with the move."""
        from .kernels.rollout import dwa_rollouts
        from .kernels.step import IP_NAMES, combine_footprints, goal_offsets, score_step

        g, r, c = self.grid, self.robot, self.cfg
        fp, ip = params if params is not None else self.fast_params()
        x, y, th, v, w = (float(s) for s in state)
        dyn_a = np.ascontiguousarray(np.array(dyn, dtype=np.float64).reshape(5, -1))

        def call(m):
            return dwa_rollouts(g.occ, g.res, g.origin[0], g.origin[1], x, y, th, v, w,
                                r.v_min, r.v_max, self.w_max, r.a_v, self.a_w, c.v_res, self.w_res, c.dt,
                                c.predict_time, r.radius, self.cap, *dyn_a, m, False)

        out = call(DYN_MODES[c.dynamic_obstacles])
        both = self.two_footprints(dyn)
        if both:
            combine_footprints(out, call(1))
        v_, w_, end, end_gap, min_gap, _, d_gap, first, _ = out
        nc = len(v_)
        dx, dy = np.empty(nc), np.empty(nc)
        goal_offsets(end, float(goal[0]), float(goal[1]), dx, dy)
        phi = np.arctan2(dy, dx)
        d_goal = math.hypot(target[0] - state[0], target[1] - state[1])
        terms = np.empty(4)
        chosen, n_adm, beta, rho, cv, cw, _, _ = score_step(g.occ, fp, ip, v_, w_, end, end_gap, min_gap, d_gap, first,
                                                            phi, x, y, th, v, w, float(goal[0]), float(goal[1]),
                                                            d_goal, float(rho_point[0]), float(rho_point[1]), dyn_a,
                                                            terms)
        cend = (float(end[chosen, 0]), float(end[chosen, 1]), float(end[chosen, 2])) if chosen >= 0 else \
            (state[0], state[1], state[2])
        names = {0: "heading", 1: "safety", 2: "velocity"}
        first_eval = IP_NAMES.index("eval_0")
        codes = ip[first_eval:first_eval + ip[IP_NAMES.index("n_eval")]]
        out_terms = {names[int(e)]: float(terms[int(e)]) for e in codes}
        out_terms["G"] = float(terms[3])
        return Decision(float(cv), float(cw), int(chosen), nc, int(n_adm), float(beta), float(rho), cend, out_terms)

    def rollouts(self, state, dyn, want_traj=False):
        from .kernels.rollout import dwa_rollouts

        g, r, c = self.grid, self.robot, self.cfg
        x, y, th, v, w = state
        mode = DYN_MODES[c.dynamic_obstacles]

        def call(m, traj):
            return dwa_rollouts(g.occ, g.res, g.origin[0], g.origin[1], x, y, th, v, w,
                                r.v_min, r.v_max, self.w_max, r.a_v, self.a_w, c.v_res, self.w_res, c.dt,
                                c.predict_time, r.radius, self.cap, *dyn, m, traj)

        out = call(mode, want_traj)
        if mode != 2 or c.predictive_footprints != "both" or len(dyn[0]) == 0:
            return out
        # predictive = the constant-velocity prediction AND the square where it stands now, per pose
        # (our decision, beyond SPEC §4.2's literal constant-velocity form). Why: the paper's scenes
        # are scripted pingpong squares; a constant-velocity prediction sees a square that moves
        # away as gone, the robot slips in behind/under it, the square turns round and drives into
        # it (20x20 S2 and 30x30 S1/S2 jittered runs: 10-40 % with a contact). The square's present
        # footprint covers "it stops or comes back". Both rollouts share the static part, so the
        # union is exact: per-pose min of the two dynamic clearances = min of the two minima.
        cur = call(1, False)
        v_, w_, end, end_gap, min_gap, s_gap, d_gap, first, traj = out
        first_c = cur[7]
        both = (first >= 0) & (first_c >= 0)
        first = np.where(both, np.minimum(first, first_c), np.maximum(first, first_c))
        return (v_, w_, end, np.minimum(end_gap, cur[3]), np.minimum(min_gap, cur[4]), s_gap,
                np.minimum(d_gap, cur[6]), first, traj)

    def evaluate(self, state, goal, target, dyn, rho_point, explain=False):
        """Score every candidate; returns (Decision, Explanation | None, trajectories | None)."""
        cfg, robot = self.cfg, self.robot
        out = self.rollouts(state, dyn, want_traj=explain)
        v, w, end, end_gap, min_gap, s_gap, d_gap, first, traj = out
        cands = Candidates(v, w, end, end_gap, min_gap, s_gap, d_gap, first)
        nc = len(v)
        braking = v * v / (2.0 * robot.a_v)
        brake_gap = end_gap if cfg.safety_form == "endpoint" else min_gap
        admissible = braking < brake_gap
        reasons = None
        if explain:
            reasons = ["" if a else ("contact along the rollout" if cfg.safety_form != "endpoint" and mg <= 0
                                     else "cannot brake before the obstacle")
                       for a, mg in zip(admissible, min_gap)]
        def speed_cap(cap: float, why: str) -> None:
            """Candidates faster than ``cap`` (never below the window's slowest) are not admissible."""
            nonlocal admissible
            fast = v > max(cap, float(v.min())) + 1e-12
            if explain:
                for i in np.nonzero(fast & admissible)[0]:
                    reasons[i] = why
            admissible &= ~fast

        if cfg.goal_speed_cap:
            d_goal = math.hypot(target[0] - state[0], target[1] - state[1])
            speed_cap(math.sqrt(2.0 * robot.a_v * d_goal), "above the goal-approach speed cap")
        if cfg.turn_in_place_deg is not None:
            # ea-dfa+: a local goal behind the robot (after a replan or a detour) is met by
            # turning slowly; at full speed the weighted sum kept the robot driving away from it
            # (30x30 S2 jittered: 15 s north into the dead-end room with the goal due south)
            err = abs((math.atan2(goal[1] - state[1], goal[0] - state[0]) - state[2] + math.pi)
                      % (2 * math.pi) - math.pi)
            if err > math.radians(cfg.turn_in_place_deg):
                speed_cap(cfg.turn_speed, "local goal behind: turning slowly")
        # the safety weight of this step
        dyn_x, dyn_y, _, _, dyn_h = dyn
        if cfg.rho_mode == "per-candidate":
            rho = np.array([occupancy(self.grid, e[0], e[1], dyn_x, dyn_y, dyn_h) for e in end])
        else:
            rho = occupancy(self.grid, rho_point[0], rho_point[1], dyn_x, dyn_y, dyn_h)
        weights = dict(cfg.weights)
        beta = self.weighting.beta(weights.get("safety", 0.0), rho) if "safety" in weights else 0.0
        weights["safety"] = beta
        ctx = StepContext(goal=goal, safety_form=cfg.safety_form, d_sat=self.d_sat, radius=robot.radius)
        raw, norm = {}, {}
        score = np.zeros(nc)
        for name, ev in self.evaluators.items():
            r = np.asarray(ev.raw(cands, ctx), dtype=np.float64)
            total = float(r[admissible].sum())
            n = r / total if total != 0.0 else np.zeros(nc)
            raw[name], norm[name] = r, n
            score += weights[name] * n
        chosen = -1
        if admissible.any():
            idx = np.nonzero(admissible)[0]
            # highest G; ties: smaller |w|, then larger v (SPEC §4)
            order = np.lexsort((-v[idx], np.abs(w[idx]), -score[idx]))
            chosen = int(idx[order[0]])
        elif cfg.dynamic_obstacles == "predictive" and ((d_gap <= 0.0).any() or (first == 1).all()):
            # Nothing admissible because a moving obstacle is predicted to reach the robot (SPEC §4
            # "our decision" fallback, improved): braking straight on along the current heading
            # parked the robot in the square's path (30x30 S2 corridor: 120+ contacts while
            # standing), since a scripted square drives into a braked robot. Take instead the
            # least-bad rollout: the latest first contact, then the largest minimum gap, then the
            # slower, the straighter. Static-only dead ends still brake as before, except when the
            # robot already touches (every rollout in contact at its first pose): braking there
            # froze it against the wall for good (30x30 S1 jittered: deadlock after a contact).
            # Only with predictive obstacles: with squares frozen where they stand (ea-dfa) the
            # least-bad rollout is a guess about where they go, and on 30x30 S2 ea-dfa then fled
            # the corridor mouth and deadlocked (it reaches with braking).
            if (first == 1).all():
                # already touching (every rollout in contact at its first pose): the first poses
                # are about equally deep, so the ranking below fell through to "slower first" and
                # took v = 0 -- a robot pushed against a wall stayed there. Escape instead: the
                # rollout that ends farthest clear.
                order = np.lexsort((np.abs(w), -end_gap))
            else:
                tc = np.where(first >= 0, first, np.iinfo(np.int64).max)
                order = np.lexsort((np.abs(w), v, -min_gap, -tc))
            chosen = int(order[0])
        if chosen >= 0:
            cv, cw = float(v[chosen]), float(w[chosen])
            cend = (float(end[chosen, 0]), float(end[chosen, 1]), float(end[chosen, 2]))
        else:  # brake toward (0, 0) within the acceleration limits
            cv = max(0.0, state[3] - robot.a_v * cfg.dt)
            cw = math.copysign(max(0.0, abs(state[4]) - self.a_w * cfg.dt), state[4])
            cend = (state[0], state[1], state[2])
        beta_c = float(beta[chosen]) if np.ndim(beta) and chosen >= 0 else float(np.mean(beta))
        rho_c = float(rho[chosen]) if np.ndim(rho) and chosen >= 0 else float(np.mean(rho))
        terms = {name: float(norm[name][chosen]) if chosen >= 0 else 0.0 for name in norm}
        terms["G"] = float(score[chosen]) if chosen >= 0 else 0.0
        dec = Decision(cv, cw, chosen, nc, int(admissible.sum()), beta_c, rho_c, cend, terms)
        if not explain:
            return dec, None, None
        ex = Explanation(v=v, w=w, admissible=admissible, reason=reasons, raw=raw, normalised=norm,
                         weights=weights, score=score, chosen=chosen)
        return dec, ex, traj
