"""One DWA control step (SPEC §4): window -> rollouts -> admissibility -> terms -> normalise ->
weighting -> best (v, w).

The rules are kernels (``kernels/rollout.py``, ``kernels/scoring.py``); this class configures them
from the config and the plugins, and is the one caller of both. Normalisation and the weighted
sum belong to the core, not to the plugins: an evaluator plugin only says how to compute its
raw column (a built-in kernel term, or ``raw`` in Python), a weighting plugin only maps the
occupancy to the safety weight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from pydantic import ValidationError

from . import registry
from .config import LocalPlannerConfig, RobotConfig
from .errors import ConfigError, PluginError
from .kernels.layouts import REASONS, SAFETY_FORMS, SCORING, TERM_KINDS, WINDOW, one
from .plugin_api import Candidates, StepContext
from .types import Grid

#: ``local_planner.dynamic_obstacles`` -> the predictor plugin it stands for (when ``predictor`` is unset)
DYN_PREDICTORS = {"ignore": "none", "current": "current", "predictive": "constant-velocity"}
#: Row runs of blocked cells near the robot past which the rollouts read the clearance field (a
#: lower bound, up to sqrt(2) cells loose) instead of the exact list: only very dense, fine maps
MAX_SQUARES = 4096


class Decision(NamedTuple):
    """The outcome of one control step (a named tuple: one is built per step)."""

    v: float  # m/s, the command
    w: float  # rad/s
    index: int  # chosen candidate; -1 = none admissible (braking)
    n_candidates: int
    n_admissible: int
    beta: float  # the safety weight in force (the chosen candidate's, per-candidate rho)
    rho: float  # the occupancy it came from
    end: tuple[float, float, float]  # end pose of the chosen rollout (the "current predicted trajectory")
    terms: dict[str, float]  # the chosen candidate's normalised terms, and G


@dataclass(frozen=True)
class Explanation:
    """Every candidate of one step, from the arrays the scorer chose with."""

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


def predictor_of(cfg: LocalPlannerConfig):
    """The configured predictor plugin: ``local_planner.predictor``, else the one
    ``dynamic_obstacles`` names (predictive: ``present`` from ``predictive_footprints``)."""
    if cfg.predictor is not None:
        return _plugin("predictor", cfg.predictor, cfg.predictor_params, "local_planner.predictor")
    params = {"present": cfg.predictive_footprints == "both"} if cfg.dynamic_obstacles == "predictive" else None
    return _plugin("predictor", DYN_PREDICTORS[cfg.dynamic_obstacles], params, "local_planner.dynamic_obstacles")


def candidates_view(cands: np.ndarray) -> Candidates:
    """The rollouts as the ``Candidates`` a Python evaluator plugin reads (column views)."""
    end = np.column_stack([cands["end_x"], cands["end_y"], cands["end_theta"]])
    return Candidates(v=cands["v"], w=cands["w"], end=end, end_gap=cands["end_gap"], min_gap=cands["min_gap"],
                      static_gap=cands["static_gap"], dynamic_gap=cands["dynamic_gap"],
                      first_contact=cands["first_contact"])


class LocalPlanner:
    """The configured DWA: ``decide`` for the control loop, ``explain`` for ``render --step``."""

    def __init__(self, cfg: LocalPlannerConfig, robot: RobotConfig, grid: Grid, field: np.ndarray | None = None):
        from .footprint import footprint_of
        from .kernels.rollout import combine_footprints, dwa_rollouts
        from .kernels.scoring import assess, choose
        from .maps import clearance_field

        self._rollout, self._combine, self._assess, self._choose = dwa_rollouts, combine_footprints, assess, choose
        self.cfg, self.robot, self.grid = cfg, robot, grid
        self.footprint = footprint_of(robot)
        self.field = clearance_field(grid) if field is None else field
        self.evaluators = {name: _plugin("evaluator", name, None, f"local_planner.weights.{name}")
                           for name, w in cfg.weights.items() if w > 0}
        self.weighting = _plugin("weighting", cfg.weighting, cfg.weighting_params, "local_planner.weighting")
        self.term_names = list(self.evaluators)
        for name, ev in self.evaluators.items():
            if ev.kernel_term is not None and ev.kernel_term not in TERM_KINDS[:-1]:
                raise PluginError(f"evaluator {name!r} names an unknown kernel term {ev.kernel_term!r} "
                                  f"(built-in terms: {', '.join(TERM_KINDS[:-1])})")
        self.kinds = np.array([TERM_KINDS.index(ev.kernel_term or "python") for ev in self.evaluators.values()],
                              dtype=np.int64)
        self.python_terms = [(row, ev) for row, ev in enumerate(self.evaluators.values()) if ev.kernel_term is None]
        self.weights = np.array([float(cfg.weights[n]) for n in self.term_names], dtype=np.float64)
        self.safety_row = self.term_names.index("safety") if "safety" in self.term_names else -1
        self.beta0 = float(cfg.weights["safety"]) if "safety" in cfg.weights else None
        self.rho_per_candidate = cfg.rho_mode == "per-candidate"
        self.d_sat = self._saturation_distance()
        # The rollouts' gap cap: gaps are exact below it, and the rollouts look no further. The
        # braking check needs gaps up to the braking distance at v_max; the safety term, up to
        # d_sat when it saturates (beyond, every gap scores alike), else up to clearance_cap.
        braking = robot.v_max ** 2 / (2.0 * robot.a_v) + 1e-6
        gap_cap = max(braking, self.d_sat + 1e-6 if cfg.saturation else cfg.clearance_cap)
        self.w_max = math.radians(robot.w_max_deg)
        self.a_w = math.radians(robot.a_w_deg)
        self.window = one(WINDOW, v_min=robot.v_min, v_max=robot.v_max, w_max=self.w_max, a_v=robot.a_v,
                          a_w=self.a_w, v_res=cfg.v_res, w_res=math.radians(cfg.w_res_deg), v_samples=cfg.v_samples,
                          w_samples=cfg.w_samples, dt=cfg.dt, predict_time=cfg.predict_time,
                          max_turn=math.radians(cfg.max_rollout_turn_deg), gap_cap=gap_cap,
                          max_squares=MAX_SQUARES)
        self.circles = np.ascontiguousarray(self.footprint.circles, dtype=np.float64)
        turn = cfg.turn_in_place_deg
        self.scoring = one(SCORING, safety_form=SAFETY_FORMS.index(cfg.safety_form), d_sat=self.d_sat,
                           a_v=robot.a_v, a_w=self.a_w, dt=cfg.dt, w_max=self.w_max, goal_speed_cap=cfg.goal_speed_cap,
                           turn_in_place=turn is not None, turn_limit=math.radians(turn) if turn is not None else 0.0,
                           turn_speed=cfg.turn_speed, rho_per_candidate=cfg.rho_mode == "per-candidate",
                           least_bad_fallback=cfg.dynamic_obstacles == "predictive",
                           reach=robot.v_max * cfg.predict_time,
                           face_radius=cfg.face_goal_radius if cfg.face_goal_deg is not None else 0.0,
                           face_limit=math.radians(cfg.face_goal_deg or 0.0), face_horizon=cfg.predict_time,
                           walls_only_oncoming=False)
        self.predictor = predictor_of(cfg)
        self.dyn_mode = int(self.predictor.mode)
        moving = self.dyn_mode in (2, 3)  # a prediction that moves the squares
        # braking for the walls alone needs rollouts that see the squares move (a prediction)
        self.scoring[0]["walls_only_oncoming"] = not cfg.brake_for_oncoming and moving
        # a prediction AND the square where it stands now (``present``; predictive_footprints =
        # "both", ours): a prediction sees a square that moves away as gone, though a scripted
        # square may turn round or stop (docs/design/local-planner.md)
        self.both_footprints = moving and bool(self.predictor.present)
        self._no_table = np.zeros((0, 1, 2))  # the kernel's ``future`` outside mode 3
        self.map_args = (grid.occ, float(grid.res), float(grid.origin[0]), float(grid.origin[1]))
        self._ctx_base = (cfg.safety_form, self.d_sat, self.footprint.inscribed)

    def _saturation_distance(self) -> float:
        """d_sat in gap units (SPEC §4.3). The paper measures d_safe and d_sat = k_sat * d_safe to
        obstacle cell centres; at a wall face that is gap + radius + res/2, so ``cell-centre``
        converts the threshold to the gap the safety term measures; ``gap`` applies
        k_sat * d_safe to the gap itself (docs/design/local-planner.md has the evidence)."""
        cfg, robot = self.cfg, self.robot
        if not cfg.saturation:
            return math.inf
        offset = self.footprint.inscribed + 0.5 * self.grid.res if cfg.saturation_reference == "cell-centre" else 0.0
        return max(0.0, cfg.k_sat * robot.safety_distance - offset)

    def rollouts(self, state, dyn, want_traj: bool = False, window: np.ndarray | None = None):
        """``(cands, traj)`` of the window at ``state`` = (x, y, theta, v, w) among the squares
        ``dyn`` (``layouts.OBSTACLE_STATE``), seen as the predictor plugin foresees them;
        ``window`` (``layouts.WINDOW``): another window than the planner's (a recovery's check)."""
        x, y, th, v, w = state
        occ, res, ox, oy = self.map_args
        dyn = self.predictor.states(dyn)
        window = self.window if window is None else window
        args = (occ, self.field, res, ox, oy, window, self.circles, x, y, th, v, w, dyn)
        table = self._no_table
        if self.dyn_mode == 3:
            from .kernels.rollout import n_poses

            dt = float(window[0]["dt"])
            times = np.arange(n_poses(float(window[0]["predict_time"]), dt) + 1) * dt  # pose j at j * dt, as there
            table = self.predictor.centres(dyn, times) if len(dyn) else np.zeros((0, len(times), 2))
            table = np.ascontiguousarray(table, dtype=np.float64)
            if table.shape != (len(dyn), len(times), 2):
                raise PluginError(f"predictor {self.cfg.predictor!r}: centres() returned shape {table.shape}, "
                                  f"not {(len(dyn), len(times), 2)}")
        cands, traj = self._rollout(*args, self.dyn_mode, want_traj, table)
        if self.both_footprints and len(dyn):
            present, _ = self._rollout(*args, 1, False, self._no_table)
            self._combine(cands, present)
        return cands, traj

    def begin(self, obstacles) -> None:
        """A run starts among ``obstacles`` (``obstacles.MovingObstacles``): the predictor's hook."""
        self.predictor.begin(obstacles)

    def observe(self, t: float, dyn: np.ndarray) -> None:
        """A control step at time ``t`` (s) with the squares as sensed (``dyn``), before its
        rollouts: the predictor's hook (it may be called more than once for one step)."""
        self.predictor.observe(t, dyn)

    def _score(self, cands, state, goal, target, dyn, rho_point):
        """The scorer's two kernels around the Python parts (third-party terms, the weighting):
        (reason, raw, rho, beta, Decision, norm, score)."""
        x, y, th, v, w = state
        gx, gy = float(goal[0]), float(goal[1])
        d_goal = math.hypot(target[0] - x, target[1] - y)
        reason, raw, rho = self._assess(*self.map_args, self.scoring, self.kinds, cands, x, y, th, gx, gy, d_goal,
                                        float(rho_point[0]), float(rho_point[1]), dyn)
        if self.python_terms:
            view = candidates_view(cands)
            ctx = StepContext((gx, gy), *self._ctx_base)
            for row, ev in self.python_terms:
                raw[row] = np.asarray(ev.raw(view, ctx), dtype=np.float64)
        if self.beta0 is None:  # no safety term configured: no safety weight
            beta_arr = np.zeros(1)
        elif self.rho_per_candidate:
            beta_arr = np.asarray(self.weighting.beta(self.beta0, rho), dtype=np.float64).reshape(len(rho))
        else:
            beta_arr = np.array([self.weighting.beta(self.beta0, float(rho[0]))], dtype=np.float64)
        chosen, n_adm, cv, cw, end, norm, score = self._choose(self.scoring, cands, reason, raw, self.weights,
                                                               self.safety_row, beta_arr, v, w)
        if chosen < 0:
            end = (x, y, th)
        return reason, raw, rho, beta_arr, Decision(cv, cw, chosen, len(cands), n_adm, _at_choice(beta_arr, chosen),
                                                    _at_choice(rho, chosen), end, self._terms(norm, score, chosen)), \
            norm, score

    def _terms(self, norm, score, chosen) -> dict[str, float]:
        if chosen < 0:
            return dict.fromkeys((*self.term_names, "G"), 0.0)
        terms = dict(zip(self.term_names, norm[:, chosen].tolist()))
        terms["G"] = float(score[chosen])
        return terms

    def decide(self, state, goal, target, dyn, rho_point) -> Decision:
        """Choose (v, w) at ``state`` = (x, y, theta, v, w) toward the local ``goal``; ``target``
        is the run's Target (goal-approach cap), ``rho_point`` the occupancy point."""
        cands, _ = self.rollouts(state, dyn)
        return self._score(cands, state, goal, target, dyn, rho_point)[4]

    def explain(self, state, goal, target, dyn, rho_point):
        """``decide`` with every candidate shown: (Decision, Explanation, trajectories)."""
        cands, traj = self.rollouts(state, dyn, want_traj=True)
        reason, raw, rho, beta, dec, norm, score = self._score(cands, state, goal, target, dyn, rho_point)
        weights: dict[str, float | np.ndarray] = {n: float(self.weights[e]) for e, n in enumerate(self.term_names)}
        if self.beta0 is not None:
            weights["safety"] = beta if len(beta) > 1 else float(beta[0])
        ex = Explanation(v=cands["v"].copy(), w=cands["w"].copy(), admissible=reason == 0,
                         reason=[REASONS[r] for r in reason],
                         raw={n: raw[e] for e, n in enumerate(self.term_names)},
                         normalised={n: norm[e] for e, n in enumerate(self.term_names)},
                         weights=weights, score=score, chosen=dec.index)
        return dec, ex, traj


def _at_choice(values: np.ndarray, chosen: int) -> float:
    """A per-step value, or a per-candidate one at the chosen candidate (their mean when braking)."""
    if len(values) == 1:
        return float(values[0])
    return float(values[chosen]) if chosen >= 0 else float(np.mean(values))
