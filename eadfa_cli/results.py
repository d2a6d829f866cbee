"""Run records on disk: one JSON object (metrics, per-step arrays, obstacle tracks, config, seed),
written atomically; ``load_run`` reads it back for ``eadfa render`` without re-running, and
``record_metrics`` recomputes the metric plugins' values on it (``eadfa metrics``)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from . import __version__
from .config import Scenario, config_hash
from .errors import InputFileError
from .io import atomic_write_text

FORMAT = "eadfa-run/1"


def run_summary(run, scn: Scenario) -> dict:
    """The one-object JSON of ``eadfa simulate --json`` (SPEC §7 metrics)."""
    return {"version": __version__, "config_hash": config_hash(scn), "scenario": scn.name,
            "planner": scn.planner, "safety_form": scn.local_planner.safety_form, "seed": run.seed,
            **run.metrics.as_dict(), "events": run.events}


def run_record(run, scn: Scenario, map_path: str) -> dict:
    return {"format": FORMAT, **run_summary(run, scn), "map_file": str(map_path),
            "steps": {name: run.steps[name].tolist() for name in run.steps.dtype.names},
            "obstacles": np.asarray(run.obstacles).tolist(), "obstacle_sizes": run.obstacle_sizes,
            "global_paths": [np.asarray(p).tolist() for p in run.global_paths], "config": run.config}


def save_run(path, run, scn: Scenario, map_path: str) -> None:
    from .io import finite_json

    atomic_write_text(path, finite_json(run_record(run, scn, map_path)), "--out")


#: a run record larger than this is refused unread (the longest bundled run's is under 1 MB)
MAX_RECORD_BYTES = 1 << 30
#: what ``eadfa render`` reads of a record's per-step columns
RENDER_STEPS = ("t", "x", "y", "theta", "v", "w")


def load_run(path) -> dict:
    """A run record checked for what redrawing it needs (``check_renderable``), with its
    per-step lists as numpy arrays (``with_arrays``)."""
    doc = read_record(path)
    check_renderable(doc, str(path))
    return with_arrays(doc)


def read_record(path) -> dict:
    """A run record as its JSON holds it (lists, not arrays); refuses what is not one."""
    from .io import read_limited

    p = Path(path)
    if not p.is_file():
        raise InputFileError("no such run record" if not p.exists() else "is not a file", source=str(p))
    raw = read_limited(p, MAX_RECORD_BYTES, "run record")
    try:
        doc = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputFileError("not a run record (binary data, not JSON text)", source=str(p)) from None
    except json.JSONDecodeError as exc:
        raise InputFileError(f"not a run record (JSON: {exc})", source=str(p)) from None
    except RecursionError:
        raise InputFileError("not a run record (JSON nested too deep)", source=str(p)) from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputFileError(f"not an eadfa run record (expected format {FORMAT!r}; write one with "
                             "eadfa simulate --out)", source=str(p))
    return doc


def check_renderable(doc: dict, source: str) -> None:
    """What ``eadfa render`` reads of a record is there and well formed: the per-step columns
    (numbers, one length, at least one step), the obstacle tracks and sizes, the global paths,
    the events, the seed, the map file and a valid config; else an ``InputFileError`` naming the
    key (a config error names the config key, as for a scenario file)."""
    from pydantic import ValidationError

    from .loading import format_validation_error
    from .metrics import RunData

    steps = doc.get("steps")
    if not isinstance(steps, dict):
        raise InputFileError("the record has no steps table", source=source)
    for name in RENDER_STEPS:
        if name not in steps:
            raise InputFileError(f"the record lacks steps.{name}", source=source)
    n = None
    for name, col in steps.items():
        # a column of a quantity that can be undefined (the gap to the moving obstacles when there
        # are none) holds null there, read as NaN; the robot's own columns must be finite numbers
        undefined_ok = name not in RENDER_STEPS
        if not isinstance(col, list) or not all(
                (v is None and undefined_ok) or (isinstance(v, (int, float)) and not isinstance(v, bool)
                                                 and (math.isfinite(v) or undefined_ok)) for v in col):
            raise InputFileError(f"steps.{name} is not a list of {'numbers' if undefined_ok else 'finite numbers'}",
                                 source=source)
        if n is not None and len(col) != n:
            raise InputFileError(f"steps.{name} has {len(col)} values where steps.t has {n}", source=source)
        n = len(col)
    if not n:
        raise InputFileError("the record has no step", source=source)
    for key in ("obstacles", "obstacle_sizes", "global_paths"):
        if key not in doc:
            raise InputFileError(f"the record lacks {key}", source=source)
    RunData.from_record(doc, source)  # the obstacle tracks and sizes, by their shapes
    paths = doc["global_paths"]
    if not isinstance(paths, list) or not paths:
        raise InputFileError("global_paths must be a non-empty list of paths", source=source)
    for i, path in enumerate(paths):
        arr = _floats(path, f"global_paths.{i}", source)
        if arr.ndim != 2 or arr.shape[1] != 2 or not len(arr) or not np.isfinite(arr).all():
            raise InputFileError(f"global_paths.{i} is not a list of [x, y] points", source=source)
    events = doc.get("events", [])
    if not isinstance(events, list) or not all(isinstance(e, dict) and isinstance(e.get("kind"), str) for e in events):
        raise InputFileError("events must be a list of objects with a kind", source=source)
    seed = doc.get("seed")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise InputFileError(f"seed must be an integer >= 0, got {seed!r}", source=source)
    if not isinstance(doc.get("map_file"), str) or not doc["map_file"]:
        raise InputFileError("map_file must be the map's path", source=source)
    if not isinstance(doc.get("config"), dict):
        raise InputFileError("the record has no config table", source=source)
    try:
        Scenario.model_validate(doc["config"])
    except ValidationError as exc:
        raise InputFileError(f"config: {format_validation_error(exc, Scenario, {})}", source=source) from None
    except RecursionError:
        raise InputFileError("config nested too deep", source=source) from None


def _floats(value, key: str, source: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputFileError(f"{key} is not a list of numbers", source=source) from None


def with_arrays(doc: dict) -> dict:
    """The record with its per-step lists as numpy arrays (what the renderers read)."""
    out = dict(doc)
    out["steps"] = {k: np.asarray(v, dtype=float) for k, v in doc["steps"].items()}
    out["obstacles"] = np.asarray(doc["obstacles"], dtype=float)
    out["global_paths"] = [np.asarray(g, dtype=float) for g in doc["global_paths"]]
    return out


def _lookup(doc: dict, dotted: str):
    v = doc
    for part in dotted.split("."):
        if not isinstance(v, dict) or part not in v:
            raise KeyError(dotted)
        v = v[part]
    return v


def record_metrics(doc: dict, overrides: list[str] | tuple[str, ...] = (), names: list[str] | None = None,
                   source: str = "run record") -> dict:
    """The metrics of a saved record: the run's own (SPEC §7) as the record holds them, and every
    metric plugin's recomputed from its trajectory, with the record's ``metrics`` parameters and
    then ``overrides`` (``metrics.PLUGIN.KEY=value`` items). ``names``: only these metrics, as a
    flat ``{name: value}`` (``collisions.static`` dotted). A record without what a metric needs:
    ``MissingRunData`` naming it."""
    from .errors import ConfigError
    from .loading import apply_override, parse_override
    from .metrics import CORE_METRICS, MissingRunData, RunData
    from .metrics.catalogue import compute_metrics

    config = doc.get("config") if isinstance(doc.get("config"), dict) else {}
    settings = json.loads(json.dumps(config.get("metrics") or {}))
    for item in overrides:
        keys, value = parse_override(item)
        if keys[0] != "metrics" or len(keys) != 3:
            raise ConfigError(f"only metrics.PLUGIN.KEY can be set for a recorded run, not {'.'.join(keys)!r}",
                              source="--set")
        apply_override(settings, keys[1:], value)
    core = [m.name for m in CORE_METRICS] if names is None else [n for n in names
                                                                  if n in {m.name for m in CORE_METRICS}]
    data = RunData.from_record(doc, source)
    values, params = compute_metrics(data, settings, names, source)
    stored = {}
    for name in core:
        try:
            # a record's "steps" holds the per-step columns, not their count
            stored[name] = _lookup(doc, name) if name != "steps" else (data.n if data.x is not None else
                                                                      _lookup(doc, "steps.x"))
        except KeyError as exc:
            raise MissingRunData(f"the record lacks {exc.args[0]}", source=source) from None
    if names is not None:
        everything = {**stored, **values}
        return {n: everything[n] for n in names}
    own = {k: doc[k] for k in ("outcome", "reached", "collisions", "final_pose") if k in doc}
    return {**own, **{k: v for k, v in stored.items() if "." not in k}, **values, "metric_params": params}
