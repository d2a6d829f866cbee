"""Run records on disk: one JSON object (metrics, per-step arrays, obstacle tracks, config, seed),
written atomically; ``load_run`` reads it back for ``eadfa render`` without re-running, and
``record_metrics`` recomputes the metric plugins' values on it (``eadfa metrics``)."""

from __future__ import annotations

import json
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
    atomic_write_text(path, json.dumps(run_record(run, scn, map_path)), "--out")


def load_run(path) -> dict:
    """A run record with its per-step lists as numpy arrays (``with_arrays``)."""
    return with_arrays(read_record(path))


def read_record(path) -> dict:
    """A run record as its JSON holds it (lists, not arrays); refuses what is not one."""
    p = Path(path)
    if not p.is_file():
        raise InputFileError("no such run record" if not p.exists() else "is not a file", source=str(p))
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputFileError(f"not a run record (JSON: {exc})", source=str(p)) from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputFileError(f"not an eadfa run record (expected format {FORMAT!r}; write one with "
                             "eadfa simulate --out)", source=str(p))
    return doc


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
