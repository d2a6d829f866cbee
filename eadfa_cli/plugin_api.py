"""The plugin kinds and their contract (optimizer, evaluator, weighting, metric).

A plugin is a small class registered with ``@register(kind, name)`` (see ``registry``). It declares
its parameters as a pydantic model ``Params`` (defaults, units in ``json_schema_extra``); the core
validates a config's ``params`` table against it and passes the instance to ``__init__``.

Kinds in this release: ``optimizer``, ``evaluator`` (a term of the DWA objective),
``weighting`` (the safety weight), ``metric`` (numbers computed from a finished run's record),
``predictor`` (how the rollouts foresee the moving obstacles) and ``recovery`` (what a stuck
robot does); their base classes below say what each must do.
"""

from __future__ import annotations

from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from .metrics.data import MetricInfo, RunData
from .types import Grid

_KERNELS: dict[str, Any] = {}
FLOAT64 = np.dtype(np.float64)  # a dtype instance: np.ascontiguousarray(x, FLOAT64) is 30 ns faster than with np.float64


def kernel(path: str) -> Any:
    """The numba kernel ``eadfa_cli.kernels.<path>`` (e.g. ``"stages.relax"``), imported on first
    use and then looked up in a dict: plugin modules stay free of numba until they compute, and a
    call costs no import statement."""
    fn = _KERNELS.get(path)
    if fn is None:
        import importlib

        module, _, name = path.rpartition(".")
        fn = _KERNELS[path] = getattr(importlib.import_module(f"eadfa_cli.kernels.{module}"), name)
    return fn


def param(default: Any, description: str, unit: str = "", from_run: str | None = None, **kw: Any) -> Any:
    """A plugin parameter with its unit (shown by ``eadfa plugins``). ``from_run`` (metric
    plugins): the ``RunData`` field that a ``None`` value stands for, e.g. ``"d_safe"``: the core
    puts the run's own value in before the plugin sees its parameters."""
    extra = {"unit": unit} if from_run is None else {"unit": unit, "from_run": from_run}
    return Field(default, description=description, json_schema_extra=extra, **kw)


class NoParams(BaseModel):
    model_config = ConfigDict(extra="forbid")


@dataclass(frozen=True)
class OptimiseContext:
    """What an optimiser may ask of the map. Distances in metres."""

    grid: Grid
    field: np.ndarray  # clearance of each cell centre (maps.clearance_field)
    d_th: float  # the clearance every output segment must keep
    #: (occ, field, res, ox, oy): the map arguments every geometry and stage kernel takes first
    map_args: tuple = dc_field(init=False, repr=False, compare=False)

    def __post_init__(self):
        g = self.grid
        object.__setattr__(self, "d_th", float(self.d_th))
        object.__setattr__(self, "map_args", (g.occ, self.field, float(g.res), float(g.origin[0]),
                                              float(g.origin[1])))

    def segment_clear(self, a, b) -> bool:
        """Every point of segment a-b keeps clearance >= d_th."""
        from .kernels.geometry import segment_clear

        return bool(segment_clear(*self.map_args, float(a[0]), float(a[1]), float(b[0]), float(b[1]), self.d_th))

    def first_clear_candidate(self, p, q, n, step: float) -> int:
        """Index k of the first point ``n + k*step`` toward ``q`` with p->point clear, or -1."""
        from .kernels.geometry import first_clear_candidate

        return int(first_clear_candidate(*self.map_args, float(p[0]), float(p[1]), float(q[0]), float(q[1]),
                                         float(n[0]), float(n[1]), float(step), self.d_th))


class Plugin:
    """Common base: ``Params`` (a pydantic model of the plugin's parameters), validated by the core
    and handed to ``__init__``; ``summary`` is the one line ``eadfa plugins`` shows."""

    plugin_kind: ClassVar[str] = ""
    plugin_name: ClassVar[str] = ""
    Params: ClassVar[type[BaseModel]] = NoParams
    summary: ClassVar[str] = ""

    def __init__(self, params: BaseModel | None = None):
        self.params = params if params is not None else self.Params()


@dataclass(frozen=True)
class Candidates:
    """One control step's rollouts, as columns (length nc; ``kernels.layouts.CANDIDATE``)."""

    v: np.ndarray  # m/s
    w: np.ndarray  # rad/s
    end: np.ndarray  # (nc, 3) end pose x, y, theta
    end_gap: np.ndarray  # m, gap at the end pose
    min_gap: np.ndarray  # m, minimum gap over the rollout
    static_gap: np.ndarray
    dynamic_gap: np.ndarray
    first_contact: np.ndarray  # pose index of the first contact, -1 = none
    #: the same rollouts as the kernels' structured array (built from the columns when absent)
    records: np.ndarray | None = dc_field(default=None, repr=False, compare=False)

    def as_records(self) -> np.ndarray:
        """The candidates as a ``layouts.CANDIDATE`` array, the input of the kernel terms."""
        if self.records is not None:
            return self.records
        from .kernels.layouts import CANDIDATE

        out = np.zeros(len(self.v), CANDIDATE)
        for name in ("v", "w", "end_gap", "min_gap", "static_gap", "dynamic_gap", "first_contact"):
            out[name] = getattr(self, name)
        out["end_x"], out["end_y"], out["end_theta"] = self.end[:, 0], self.end[:, 1], self.end[:, 2]
        return out


@dataclass(frozen=True)
class StepContext:
    """What an evaluator may read at one control step."""

    goal: tuple[float, float]  # the current local goal, m
    safety_form: str  # endpoint | guarded | trajectory
    d_sat: float  # saturation distance, m (inf when saturation is off)
    radius: float  # m


class Evaluator(Plugin):
    """Base of ``evaluator`` plugins: one term of the DWA objective.

    ``raw(cands, ctx) -> (nc,)`` returns the term's raw value per candidate, larger = better.
    The core normalises every term by its sum over the admissible candidates, multiplies by the
    configured weight (``local_planner.weights``; the ``safety`` weight comes from the weighting
    plugin) and sums; zero-weight terms are skipped.

    ``kernel_term``: the name of a built-in scorer term (``heading``, ``safety``, ``velocity``;
    ``kernels/scoring.py``) when the plugin *is* that term. The scorer then computes the column
    in its kernel and never calls ``raw``; the built-in plugins' ``raw`` calls the same kernel
    function, so the two cannot differ. A plugin of its own leaves it ``None``: its ``raw`` runs
    in Python on the step's rollouts and the result enters the scorer as one more column.
    """

    plugin_kind: ClassVar[str] = "evaluator"
    kernel_term: ClassVar[str | None] = None

    def raw(self, cands: Candidates, ctx: StepContext) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError


class Weighting(Plugin):
    """Base of ``weighting`` plugins: the safety weight for this step.

    ``beta(beta0, rho) -> beta`` where ``rho`` is the obstacle occupancy (0..1): a
    float (one value per step, ``rho_mode = "trajectory-end"``) or a per-candidate array
    (``"per-candidate"``), and beta is of the same shape.
    """

    plugin_kind: ClassVar[str] = "weighting"

    def beta(self, beta0: float, rho):  # pragma: no cover
        raise NotImplementedError


class GlobalOptimizer(Plugin):
    """Base of ``optimizer`` plugins: a global-path optimiser.

    ``optimise(points, ctx) -> points``: ``points`` is an (n, 2) float array of world coordinates
    (m), Start first, Target last; the result must keep Start and Target, never add points, never
    lengthen the path, and keep every segment at clearance >= ``ctx.d_th`` (``ctx.segment_clear``).
    One class may be configured several times under different instance names (``relax`` forward
    and reverse).
    """

    plugin_kind: ClassVar[str] = "optimizer"
    plugin_name: ClassVar[str] = ""
    Params: ClassVar[type[BaseModel]] = NoParams
    #: one line for ``eadfa plugins``
    summary: ClassVar[str] = ""
    #: the kernels ``optimise`` calls, named as for ``kernel()`` ("stages.relax"; the context's
    #: ``segment_clear`` and ``first_clear_candidate`` are "geometry.segment_clear" and
    #: "geometry.first_clear_candidate"): they are loaded or compiled before the stage is timed
    kernels: ClassVar[tuple[str, ...]] = ()

    def optimise(self, points: np.ndarray, ctx: OptimiseContext) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError


class Metric(Plugin):
    """Base of ``metric`` plugins: numbers computed from a finished run's record, never inside
    the control loop; a saved record (``eadfa metrics RUN.json``) gives the same numbers.

    ``outputs``: the ``MetricInfo`` of every value it computes (name, unit, one-line definition,
    reference). Names are lower-case identifiers (``[a-z][a-z0-9_]*``), unique over all metric
    plugins and distinct from the run's own keys; each becomes a key of ``simulate --json`` and
    of every sweep record, a column of the sweep tables (``NAME_mean``, ``NAME_std``,
    ``NAME_ci95``) and of the report.

    ``requires``: the ``RunData`` fields ``compute`` reads (``RunData.SOURCES`` says where a
    record holds each). A record without one of them is refused with a message naming it, so
    ``compute`` may assume they are there. Parameters declared with ``param(None, ...,
    from_run="FIELD")`` arrive filled with the run's value of that field.

    ``compute(run) -> {name: value}``: a value for every output, an ``int``, a ``float`` or
    ``None`` (the metric does not exist for this run, e.g. path efficiency of a failed run);
    aggregations skip ``None``, and a non-finite float is recorded as ``None``.
    """

    plugin_kind: ClassVar[str] = "metric"
    outputs: ClassVar[tuple[MetricInfo, ...]] = ()
    requires: ClassVar[tuple[str, ...]] = ()

    def compute(self, run: RunData) -> dict[str, float | int | None]:  # pragma: no cover
        raise NotImplementedError


class Predictor(Plugin):
    """Base of ``predictor`` plugins: how the control step's rollouts foresee the moving squares.

    The rollout kernel moves every square it is given, at pose j (time t_j), in one of four ways,
    ``mode``: 0 not at all (the squares are ignored), 1 where it stands now, 2 at constant
    velocity (centre + velocity * t_j), 3 along a predicted trajectory (the centres
    ``centres(dyn, times)`` returns); in modes 2 and 3 its half side is grown by its ``grow``
    field * t_j. ``present``: with mode 2 or 3, a square also blocks where it stands now (the
    union of both footprints). ``states(dyn)`` returns the squares (``layouts.OBSTACLE_STATE``, as
    sensed at this step) the kernel should extrapolate: the built-ins return them as they are or
    with ``grow`` set; a plugin may change velocities or sizes (a copy: never write into ``dyn``).
    What the squares really do is the simulation's business (``obstacles.py``, ``sim.motion_*``).

    Two hooks tell a predictor where it is: ``begin(obstacles)`` when a run starts (the run's
    ``obstacles.MovingObstacles``, what the squares will really do: only a predictor that stands
    for perfect knowledge, such as the built-in ``truth``, should read it), and
    ``observe(t, dyn)`` at each control step before its rollouts (time in s, the squares as
    sensed; it may come more than once for one step).
    """

    plugin_kind: ClassVar[str] = "predictor"
    mode: ClassVar[int] = 1
    present: bool = False

    def states(self, dyn: np.ndarray) -> np.ndarray:
        return dyn

    def begin(self, obstacles) -> None:  # noqa: B027  (a hook: most predictors need nothing)
        pass

    def observe(self, t: float, dyn: np.ndarray) -> None:  # noqa: B027
        pass

    def centres(self, dyn: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Mode 3: the predicted centre (m) of each square of ``dyn`` (as ``states`` returned
        them) at each of ``times`` (s from now; ``times[0]`` is 0): shape (len(dyn), len(times), 2)."""
        raise NotImplementedError(f"{type(self).__name__} has mode {self.mode}; only mode 3 predicts centres")


class Recovery(Plugin):
    """Base of ``recovery`` plugins: one behaviour a stuck or oscillating robot tries
    (``[recovery] behaviours``, in order; ``sim/recovery.py`` detects and runs them).

    ``start(ctx) -> bool``: begin now (set up what the behaviour needs) or decline (False: it
    does not apply here, e.g. backing up with ``robot.v_min >= 0``); the next one in the list is
    asked instead. ``command(ctx) -> (v, w) | None``: the wanted command for this control step,
    or None when the behaviour is done. The core clips it to the dynamic window and rolls it out
    for ``[recovery] check_time`` against the walls and the predicted squares with the control
    step's own rollout kernel; a command that would come closer than ``margin`` (or than the
    robot already is) to either, or touch, is not sent and ends the behaviour ("refused").
    ``ctx`` is a ``sim.recovery.RecoveryContext``: the state, the local goal, the sensed squares,
    ``free_heading()``, ``approaching()``, ``rollouts()`` and ``replan()``.
    """

    plugin_kind: ClassVar[str] = "recovery"
    #: the detections it answers: stuck, oscillation, no_progress (see ``sim/recovery.py``) and
    #: approach (a square coming at a standing robot)
    triggers: ClassVar[tuple[str, ...]] = ("stuck", "oscillation", "no_progress")

    def start(self, ctx) -> bool:  # pragma: no cover
        raise NotImplementedError

    def command(self, ctx) -> tuple[float, float] | None:  # pragma: no cover
        raise NotImplementedError
