"""Pydantic configs (``extra="forbid"``), file loading (TOML, YAML, JSON), ``--set`` overrides.

Resolution order: the bundled ``configs/default.toml``, then the scenario file, then each
``--set dotted.key=value`` in order. Every error names the file (or ``--set``) and the key.
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import json
import math
import sys
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .errors import ConfigError, InputFileError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_default=True, allow_inf_nan=False)


class MapConfig(_Model):
    file: str | None = Field(None, description="map file; relative paths: the scenario's folder, then bundled maps/")
    format: Literal["auto", "text", "image", "ros", "movingai"] = "auto"
    resolution: float = Field(1.0, ge=1e-6, le=1e6, description="m per cell for text/image/movingai maps (ROS: from its YAML)")
    origin: tuple[float, float] = Field((0.0, 0.0), description="world position of the lower-left corner, m")
    inflation_radius: float = Field(0.0, ge=0, description="block cells within this distance of obstacles, m")
    unknown_as_blocked: bool = True
    image_threshold: float = Field(0.5, gt=0, lt=1)
    max_cells: int = Field(50_000_000, gt=0)


class RobotConfig(_Model):
    radius: float = Field(0.4, gt=0, description="m (the paper's robot is 0.8 m across)")
    safety_distance: float = Field(0.75, gt=0, description="d_safe, m")
    v_min: float = Field(0.0, ge=0, description="m/s")
    v_max: float = Field(0.8, gt=0, description="m/s")
    w_max_deg: float = Field(40.0, gt=0, le=720, description="deg/s")
    a_v: float = Field(0.2, gt=0, description="linear acceleration limit, m/s^2")
    a_w_deg: float = Field(50.0, gt=0, description="angular acceleration limit, deg/s^2")

    @model_validator(mode="after")
    def _speeds(self):
        if self.v_min > self.v_max:
            raise ValueError(f"v_min {self.v_min} exceeds v_max {self.v_max}")
        return self


class LocalPlannerConfig(_Model):
    dt: float = Field(0.1, gt=0, le=1.0, description="control cycle, s")
    predict_time: float = Field(3.0, gt=0, le=30.0, description="rollout horizon, s")
    v_res: float = Field(0.01, gt=0, description="m/s")
    w_res_deg: float = Field(1.0, gt=0, description="deg/s")
    weights: dict[str, float] = Field(default_factory=lambda: {"heading": 0.05, "safety": 0.1, "velocity": 0.2})
    safety_form: Literal["endpoint", "guarded", "trajectory"] = "guarded"
    saturation: bool = True
    k_sat: float = Field(2.0, gt=0, description="d_sat = k_sat * d_safe")
    saturation_reference: Literal["cell-centre", "gap"] = "cell-centre"
    dynamic_obstacles: Literal["ignore", "current", "predictive"] = "current"
    predictive_footprints: Literal["both", "velocity"] = "both"
    guidance: Literal["path", "target"] = "path"
    initial_heading: Literal["path", "fixed", "target"] = "path"
    initial_heading_deg: float = 0.0
    weighting: str = "adaptive-2"
    weighting_params: dict[str, Any] = Field(default_factory=dict)
    rho_mode: Literal["trajectory-end", "per-candidate"] = "trajectory-end"
    replan: bool = False
    max_replans: int = Field(3, ge=0)
    goal_visibility: bool = False
    replan_around_obstacles: bool = False
    visibility_replan_after: float = Field(2.0, gt=0, description="s")
    goal_tolerance: float = Field(0.2, gt=0, description="m")
    switch_radius: float = Field(1.0, gt=0, description="cells")
    goal_speed_cap: bool = True
    turn_in_place_deg: float | None = Field(None, gt=0, le=180,
                                            description="deg; slow to turn_speed while the local goal is this far off the heading")
    turn_speed: float = Field(0.1, ge=0, description="m/s")
    clearance_cap: float = Field(5.0, gt=0, description="m; obstacles farther than this are not seen")

    @field_validator("weights")
    @classmethod
    def _weights(cls, v):
        for k, w in v.items():
            if not math.isfinite(w) or w < 0:
                raise ValueError(f"weight {k!r} must be a finite number >= 0, got {w}")
        return v

    @model_validator(mode="after")
    def _horizon(self):
        if self.dt >= self.predict_time:
            raise ValueError(f"dt {self.dt} s must be smaller than predict_time {self.predict_time} s")
        return self


class SimConfig(_Model):
    seed: int = Field(0, ge=0)
    max_time: float = Field(600.0, gt=0, description="simulated s before 'timeout'")
    wall_time_limit: float = Field(0.0, ge=0, description="wall-clock s per run, 0 = none")
    deadlock_time: float = Field(10.0, gt=0, description="s")
    deadlock_dist: float = Field(0.1, gt=0, description="m")
    no_progress_time: float = Field(30.0, gt=0, description="s")
    no_progress_dist: float = Field(0.5, gt=0, description="m")
    pause_radius: float = Field(1.5, ge=0, description="m: deadlock clocks pause while an obstacle is this close")
    moving_threshold: float = Field(0.05, ge=0, description="m/s: robot 'moving' at a contact")
    stop_on_collision: bool = False
    jitter: bool = False
    jitter_pos: float = Field(0.1, ge=0, description="m")
    jitter_speed: float = Field(0.05, ge=0, lt=1, description="fraction")
    record_candidates: bool = False
    fast: bool = Field(True, exclude=True,
                       description="numba fast path when every plugin in use is built in (same numbers; "
                                   "false = the Python path); not part of the config hash")


class ObstacleConfig(_Model):
    name: str = ""
    kind: Literal["linear", "pingpong", "waypoints"]
    size: float = Field(0.8, gt=0, description="side of the square, m")
    start: tuple[float, float] | None = None
    velocity: tuple[float, float] | None = None
    stop_at: tuple[float, float] | None = None
    stop_time: float | None = Field(None, ge=0)
    points: list[tuple[float, float]] | None = None
    speed: float = Field(0.0, ge=0, description="m/s (pingpong, waypoints)")
    loop: bool = True
    start_time: float = Field(0.0, ge=0, description="s: waits at its first point until then")
    group: str | None = Field(None, description="obstacles of one group share their jitter draws")

    @model_validator(mode="after")
    def _motion(self):
        if self.kind == "linear":
            if self.start is None or self.velocity is None:
                raise ValueError("a linear obstacle needs start and velocity")
        else:
            if not self.points or len(self.points) < 2:
                raise ValueError(f"a {self.kind} obstacle needs at least two points")
            if self.kind == "pingpong" and len(self.points) != 2:
                raise ValueError("a pingpong obstacle needs exactly two points")
            if self.speed <= 0:
                raise ValueError(f"a {self.kind} obstacle needs a speed > 0")
        return self


class OptimizerInstance(_Model):
    plugin: str
    params: dict[str, Any] = Field(default_factory=dict)


class GlobalPlannerConfig(_Model):
    optimizers: list[str] = Field(default_factory=lambda: ["once", "twice", "thrice"])
    instances: dict[str, OptimizerInstance] = Field(default_factory=dict)
    threshold: Literal["astar", "d_safe"] = "astar"


class PluginsConfig(_Model):
    modules: list[str] = Field(default_factory=list, description="extra modules to import for plugins")


PLANNERS = ("ea-dfa", "ea-dfa+", "dwa")
# Each planner is the base DWA plus exactly these pieces (SPEC §5); --set can still switch any one.
PRESETS: dict[str, dict[str, Any]] = {
    "dwa": {"local_planner": {"guidance": "target", "weighting": "fixed", "saturation": False,
                              "dynamic_obstacles": "ignore", "initial_heading": "fixed", "replan": False}},
    "ea-dfa": {"local_planner": {"guidance": "path", "weighting": "adaptive-2", "saturation": True,
                                 "dynamic_obstacles": "current", "initial_heading": "path", "replan": False}},
    "ea-dfa+": {"local_planner": {"guidance": "path", "weighting": "adaptive-2", "saturation": True,
                                  "dynamic_obstacles": "predictive", "initial_heading": "path", "replan": True,
                                  "goal_visibility": True, "turn_in_place_deg": 90.0,
                                  "replan_around_obstacles": True}},
}


class Scenario(_Model):
    name: str = "custom"
    description: str = ""
    planner: Literal["ea-dfa", "ea-dfa+", "dwa"] = "ea-dfa"
    map: MapConfig = Field(default_factory=MapConfig)
    start: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None
    robot: RobotConfig = Field(default_factory=RobotConfig)
    global_planner: GlobalPlannerConfig = Field(default_factory=GlobalPlannerConfig)
    local_planner: LocalPlannerConfig = Field(default_factory=LocalPlannerConfig)
    sim: SimConfig = Field(default_factory=SimConfig)
    obstacles: list[ObstacleConfig] = Field(default_factory=list)
    plugins: PluginsConfig = Field(default_factory=PluginsConfig)

    @model_validator(mode="after")
    def _window(self):
        lp, rb = self.local_planner, self.robot
        if lp.v_res > 2 * rb.a_v * lp.dt + 1e-12 and lp.v_res > rb.v_max:
            raise ValueError(f"local_planner.v_res {lp.v_res} m/s is larger than the speed window")
        if lp.w_res_deg > 2 * rb.a_w_deg * lp.dt + 1e-12:
            raise ValueError(f"local_planner.w_res_deg {lp.w_res_deg} is larger than the turn window "
                             f"2*a_w_deg*dt = {2 * rb.a_w_deg * lp.dt:g} deg/s")
        return self

    @field_validator("start", "goal")
    @classmethod
    def _finite(cls, v):
        if v is not None and not all(math.isfinite(c) for c in v):
            raise ValueError("coordinates must be finite numbers")
        return v


# ---------------------------------------------------------------------------------------------
# locating bundled data


def bundled_dir(kind: str) -> Path:
    """``configs`` or ``maps``: the source tree's folder, or the installed package's."""
    here = Path(__file__).resolve().parent.parent / kind
    if here.is_dir():
        return here
    import importlib.resources as res

    return Path(str(res.files(f"eadfa_{kind}")))


def resolve_ref(ref: str, known: dict[str, Path], what: str) -> Path:
    """A file path, or a bundled name (no suffix) looked up in ``known``, with "did you mean"."""
    path = Path(ref)
    if path.exists() or path.suffix:
        return path
    if ref not in known:
        close = difflib.get_close_matches(ref, list(known), n=3, cutoff=0.4)
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        raise ConfigError(f"no {what} file or bundled {what} named {ref!r}{hint} (bundled: {', '.join(known)})")
    return known[ref]


def bundled_scenarios() -> dict[str, Path]:
    folder = bundled_dir("configs") / "scenarios"
    return {p.stem: p for p in sorted(folder.glob("*.toml"))}


# ---------------------------------------------------------------------------------------------
# reading files


def read_config_file(path: Path) -> dict[str, Any]:
    if not path.exists():
        raise InputFileError("no such file", source=str(path))
    if path.is_dir():
        raise InputFileError("is a directory, not a config file", source=str(path))
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror or exc}", source=str(path)) from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError("not UTF-8 text", source=str(path)) from None
    ext = path.suffix.lower()
    try:
        if ext in (".yaml", ".yml"):
            import yaml

            data = yaml.safe_load(text)
        elif ext == ".json":
            data = json.loads(text)
        else:
            data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"malformed TOML: {exc}", source=str(path)) from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"malformed JSON: {exc.msg} at line {exc.lineno}", source=str(path)) from None
    except Exception as exc:  # yaml.YAMLError
        raise ConfigError(f"malformed YAML: {str(exc).splitlines()[0]}", source=str(path)) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError("top level must be a table/mapping", source=str(path))
    return data


def _flatten(d: dict, prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        out.append(key)
        if isinstance(v, dict):
            out.extend(_flatten(v, key + "."))
    return out


def deep_merge(base: dict, over: dict, sources: dict[str, str], source: str, prefix: str = "") -> dict:
    out = dict(base)
    for k, v in over.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v, sources, source, key + ".")
        else:
            out[k] = copy.deepcopy(v)
            sources[key] = source
            if isinstance(v, dict):
                for sub in _flatten(v, key + "."):
                    sources[sub] = source
    return out


def parse_override(item: str) -> tuple[list[str], Any]:
    """``a.b.c=value``; value read as a TOML value (numbers, booleans, arrays, inline tables,
    quoted strings), else as JSON (a sweep writes dict values that way), else as a bare string."""
    if "=" not in item:
        raise ConfigError(f"expected dotted.key=value, got {item!r}", source="--set")
    key, _, value = item.partition("=")
    key = key.strip()
    if not key or any(not p for p in key.split(".")):
        raise ConfigError(f"bad key {key!r}", source="--set")
    value = value.strip()
    try:
        parsed = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        try:
            parsed = json.loads(value) if value[:1] in "{[" else value
        except json.JSONDecodeError:
            parsed = value
    return key.split("."), parsed


def apply_override(data: dict, keys: list[str], value: Any) -> None:
    node = data
    for k in keys[:-1]:
        nxt = node.get(k)
        if not isinstance(nxt, dict):
            nxt = {}
            node[k] = nxt
        node = nxt
    node[keys[-1]] = value


# ---------------------------------------------------------------------------------------------
# validation with one-line, key-naming errors


def _model_at(model: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    cur: Any = model
    for part in loc:
        if not (isinstance(cur, type) and issubclass(cur, BaseModel)):
            return None
        f = cur.model_fields.get(part)
        if f is None:
            return None
        ann = f.annotation
        cur = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
    return cur


def format_validation_error(exc: ValidationError, model: type[BaseModel], sources: dict[str, str],
                            prefix: str = "") -> str:
    errs = exc.errors()
    e = errs[0]
    loc = tuple(str(p) for p in e["loc"])
    key = prefix + ".".join(loc)
    src = None
    for n in range(len(loc), 0, -1):
        src = sources.get(prefix + ".".join(loc[:n]))
        if src:
            break
    msg = e["msg"]
    if e["type"] == "extra_forbidden":
        parent = _model_at(model, e["loc"][:-1]) if model else None
        msg = "unknown key"
        if parent is not None:
            close = difflib.get_close_matches(loc[-1], list(parent.model_fields), n=1, cutoff=0.5)
            if close:
                msg += f"; did you mean {close[0]!r}?"
            else:
                msg += f" (known: {', '.join(parent.model_fields)})"
    elif "input" in e and not isinstance(e["input"], (dict, list)):
        msg += f" (got {e['input']!r})"
    more = f" (and {len(errs) - 1} more error{'s' if len(errs) > 2 else ''})" if len(errs) > 1 else ""
    return f"{src + ': ' if src else ''}{key}: {msg}{more}"


def load_scenario(ref: str | None = None, overrides: list[str] | tuple[str, ...] = (),
                  extra: dict[str, Any] | None = None) -> tuple[Scenario, dict[str, Any]]:
    """Resolve default.toml + scenario (a path or a bundled name) + ``extra`` + ``--set`` items.

    Returns the validated Scenario and the merged raw dict (with ``_base_dir``/``_source`` set)."""
    sources: dict[str, str] = {}
    default_path = bundled_dir("configs") / "default.toml"
    data = deep_merge({}, read_config_file(default_path), sources, str(default_path))
    base_dir = Path.cwd()
    source = "<defaults>"
    scenario_data: dict[str, Any] = {}
    scenario_path: Path | None = None
    if ref:
        path = resolve_ref(ref, bundled_scenarios(), "scenario")
        scenario_data = read_config_file(path)
        scenario_path = path
        base_dir = path.resolve().parent
        source = str(path)
    parsed = [(item, *parse_override(item)) for item in overrides]
    planner = next((v for _, k, v in reversed(parsed) if k == ["planner"]), None)
    planner = planner or (extra or {}).get("planner") or scenario_data.get("planner") or data.get("planner")
    if isinstance(planner, str) and planner in PRESETS:
        data = deep_merge(data, PRESETS[planner], sources, f"planner preset {planner!r}")
    if scenario_path is not None:
        data = deep_merge(data, scenario_data, sources, str(scenario_path))
    if extra:
        data = deep_merge(data, extra, sources, "command line")
    for item, keys, value in parsed:
        apply_override(data, keys, value)
        sources[".".join(keys)] = f"--set {item}"
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, Scenario, sources)) from None
    data["_base_dir"] = str(base_dir)
    data["_source"] = source
    data["_sources"] = sources
    return scenario, data


def resolve_map_path(scenario: Scenario, base_dir: str | Path) -> Path:
    if not scenario.map.file:
        raise ConfigError("map.file is not set (give a scenario, or --map FILE)")
    p = Path(scenario.map.file).expanduser()
    if p.is_absolute():
        return p
    for folder in (Path(base_dir), bundled_dir("maps")):
        cand = folder / p
        if cand.exists():
            return cand
    return Path(base_dir) / p


def config_hash(scenario: BaseModel) -> str:
    """sha256 of the resolved config as canonical JSON, first 16 hex digits."""
    blob = json.dumps(scenario.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]
