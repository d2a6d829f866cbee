"""Run records on disk: one JSON object (metrics, per-step arrays, obstacle tracks, config, seed),
written atomically; ``load_run`` reads it back for ``eadfa render`` without re-running."""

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
    return with_arrays(doc)


def with_arrays(doc: dict) -> dict:
    """The record with its per-step lists as numpy arrays (what the renderers read)."""
    out = dict(doc)
    out["steps"] = {k: np.asarray(v, dtype=float) for k, v in doc["steps"].items()}
    out["obstacles"] = np.asarray(doc["obstacles"], dtype=float)
    out["global_paths"] = [np.asarray(g, dtype=float) for g in doc["global_paths"]]
    return out
