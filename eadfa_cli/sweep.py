"""Parameter sweeps: cells (scenario x planner x grid of dotted keys x zipped lists) x seeded runs.

Runs stream to ``DIR/runs.jsonl`` as they finish, one flushed line each, so a sweep killed at any
moment loses no finished run; ``resume`` runs only what is missing. Executors: local processes
(``jobs``) or an existing Dask distributed scheduler (``dask``, optional extra ``[dask]``).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, field_validator

from .bundled import bundled_configs, resolve_ref
from .errors import ConfigError
from .io import atomic_write_text, finite_json
from .loading import format_validation_error, read_config_file
from .runlog import METRICS, count_bad_lines, parse_runs, read_done  # noqa: F401 (the sweep's API)
from .runlog import get_dotted as _get
from .stats import summarise


def aggregated_metrics() -> tuple[str, ...]:
    """What ``aggregate`` summarises per cell: the run's own ``METRICS``, then every metric
    plugin's outputs (docs/metrics.md; a plugin installed later adds its own)."""
    from .metrics.catalogue import catalogue

    return METRICS + tuple(name for name, info in catalogue().items() if info.plugin)


def aggregate_key(metric: str) -> str:
    """The prefix of a metric's columns in an aggregate row (``collisions.static`` ->
    ``contacts_static``; then ``_mean``, ``_std``, ``_ci95``)."""
    return metric.replace("collisions.", "contacts_")


class SweepConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    name: str = Field("sweep", description="the sweep's name: the default output folder out/sweeps/NAME")
    description: str = Field("", description="free text, shown at the top of the report")
    scenarios: list[str] = Field(min_length=1, description="bundled scenario names or scenario files")
    planners: list[str] = Field(default_factory=lambda: ["ea-dfa"], min_length=1,
                                description="planner presets, each run on every scenario")
    runs: int = Field(1, ge=1, description="seeded runs per cell (--runs overrides it)")
    seed: int = Field(0, ge=0, description="first seed; run i of a cell uses seed + i")
    base: dict[str, Any] = Field(default_factory=dict, description="dotted key -> value, every run")
    grid: dict[str, list[Any]] = Field(default_factory=dict, description="dotted key -> values (product)")
    zip: dict[str, list[Any]] = Field(default_factory=dict, description="dotted key -> values (zipped)")
    _base_dir: Path | None = PrivateAttr(None)  # the sweep file's folder: scenario paths are relative to it
    _source: str = PrivateAttr("")  # the sweep file, for messages

    @property
    def source(self) -> str:
        """The file the sweep was read from ('' when built in code)."""
        return self._source

    def scenario_ref(self, entry: str) -> str:
        """Where a ``scenarios`` entry is read from: a bundled name as it is; a file path relative to
        the sweep file's folder when it exists there, else as written (relative to the working folder)."""
        path = Path(entry)
        if self._base_dir is None or path.is_absolute() or not path.suffix:
            return entry
        beside = self._base_dir / path
        return str(beside) if beside.exists() else entry

    @field_validator("grid", "zip")
    @classmethod
    def _non_empty(cls, v):
        for k, vals in v.items():
            if not isinstance(vals, list) or not vals:
                raise ValueError(f"{k!r} needs a non-empty list of values")
        return v

    @field_validator("zip")
    @classmethod
    def _same_length(cls, v):
        lengths = {len(vals) for vals in v.values()}
        if len(lengths) > 1:
            raise ValueError(f"zipped lists must have one length, got {sorted(lengths)}")
        return v


def bundled_sweeps() -> dict[str, Path]:
    return bundled_configs("sweeps")


def load_sweep(ref: str) -> SweepConfig:
    path = resolve_ref(ref, bundled_sweeps(), "sweep")
    data = read_config_file(path)
    try:
        sw = SweepConfig.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, SweepConfig, {}), source=str(path)) from None
    sw._base_dir = path.parent
    sw._source = str(path)
    return sw


def _toml_value(v: Any) -> str:
    return json.dumps(v) if not isinstance(v, bool) else ("true" if v else "false")


@dataclass(frozen=True)
class Cell:
    scenario: str
    planner: str
    params: tuple[tuple[str, Any], ...]  # the swept keys of this cell, in order

    @property
    def key(self) -> dict[str, Any]:
        return {"scenario": self.scenario, "planner": self.planner, **dict(self.params)}

    @property
    def cell_id(self) -> str:
        blob = json.dumps(self.key, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()[:12]


#: a sweep of more runs than this is refused before any is listed (cells x runs)
MAX_SWEEP_RUNS = 100_000


def count_cells(sw: SweepConfig) -> int:
    """How many cells ``cells(sw)`` lists, from the lengths of its lists alone."""
    n = len(sw.scenarios) * len(sw.planners)
    for vals in sw.grid.values():
        n *= len(vals)
    return n * (len(next(iter(sw.zip.values()))) if sw.zip else 1)


def check_sweep_size(sw: SweepConfig) -> int:
    """The number of runs of ``sw``; a ``ConfigError`` when it is over ``MAX_SWEEP_RUNS`` (counted,
    never listed: a grid of 10^7 cells is refused at once)."""
    n_cells = count_cells(sw)
    total = n_cells * sw.runs
    if total > MAX_SWEEP_RUNS:
        raise ConfigError(f"{total} runs ({n_cells} cells x {sw.runs} runs each) is more than the limit of "
                          f"{MAX_SWEEP_RUNS}: split the sweep", source=sw.source or None)
    return total


def cells(sw: SweepConfig) -> list[Cell]:
    check_sweep_size(sw)
    grid_keys = list(sw.grid)
    grid_vals = [sw.grid[k] for k in grid_keys]
    zip_keys = list(sw.zip)
    zipped = list(zip(*[sw.zip[k] for k in zip_keys])) if zip_keys else [()]
    out = []
    for scen in sw.scenarios:
        for planner in sw.planners:
            for combo in itertools.product(*grid_vals):
                for z in zipped:
                    params = tuple(zip(grid_keys, combo)) + tuple(zip(zip_keys, z))
                    out.append(Cell(scen, planner, params))
    return out


@dataclass(frozen=True)
class RunSpec:
    cell: Cell
    seed: int
    overrides: tuple[str, ...]
    scenario_ref: str = ""  # where the cell's scenario is read from (its name in the cell when empty)

    @property
    def run_id(self) -> str:
        return f"{self.cell.cell_id}-{self.seed}"

    @property
    def source(self) -> str:
        """The scenario to load: a bundled name or a file path."""
        return self.scenario_ref or self.cell.scenario


def run_specs(sw: SweepConfig) -> list[RunSpec]:
    specs = []
    for cell in cells(sw):
        sets = [f'planner="{cell.planner}"']
        sets += [f"{k}={_toml_value(v)}" for k, v in sw.base.items()]
        sets += [f"{k}={_toml_value(v)}" for k, v in cell.params]
        ref = sw.scenario_ref(cell.scenario)
        for i in range(sw.runs):
            specs.append(RunSpec(cell, sw.seed + i, tuple(sets), ref))
    return specs


_WORLD_CACHE: dict[tuple, Any] = {}


def execute(spec: RunSpec) -> dict:
    """One run -> one JSONL record (metrics, cell, seed, config hash). Runs in a worker process."""
    from . import __version__
    from .config import config_hash
    from .errors import EadfaError
    from .sim import simulate
    from .world import load_grid, prepare_scenario, resolve_map_path, scene_world

    ref = spec.source
    key = (ref, spec.overrides)
    try:
        if key not in _WORLD_CACHE:
            if len(_WORLD_CACHE) > 32:
                _WORLD_CACHE.clear()
            scn, raw = prepare_scenario(ref, list(spec.overrides), {})
            grid = load_grid(scn, resolve_map_path(scn, raw["_base_dir"])) if scn.map.file else None
            _WORLD_CACHE[key] = (scn, raw, grid)
        scn, raw, grid = _WORLD_CACHE[key]
        if scn.scene is not None:  # a generated scenario: the run's seed picks its scene
            scn, _, grid = scene_world(scn, raw, spec.seed, grid)
        result = simulate(scn, grid, seed=spec.seed)
        m = result.metrics.as_dict()
        # the moving obstacles the run's contacts were with, in order (the events' "obstacle")
        touched = [ev["obstacle"] for ev in result.events if ev["kind"] == "dynamic" and "obstacle" in ev]
        rec = {"run_id": spec.run_id, "cell_id": spec.cell.cell_id, **spec.cell.key, "seed": spec.seed,
               "config_hash": config_hash(scn), "version": __version__, "error": None, **m, "touched": touched}
    except EadfaError as exc:
        rec = {"run_id": spec.run_id, "cell_id": spec.cell.cell_id, **spec.cell.key, "seed": spec.seed,
               "error": str(exc), "outcome": "error", "reached": False}
    return rec


def run_sweep(sw: SweepConfig, out_dir: Path, jobs: int, resume: bool, dask: str | None = None,
              on_done: Callable[[dict], None] | None = None, *, validate: bool = True,
              force: bool = False, on_start: Callable[[int, int], None] | None = None,
              dask_timeout: float = 10.0, cell_hashes: dict[str, str | None] | None = None) -> list[dict]:
    """Run what is missing of ``sw`` into ``out_dir`` (``resume``: continue its runs.jsonl; a
    record of an error is run again). ``validate``: check every cell's configuration first
    (``sweepguard.validate_sweep``; pass False when already done). ``force``: resume even when
    the folder's sweep.json holds another configuration, or its records another configuration of
    their cell than ``cell_hashes`` (``validate_sweep``'s; computed when ``validate``). The
    folder is locked while it runs.
    ``on_start(runs done, runs in all)`` is called once every check has passed, before the first run.
    ``dask``: a scheduler address (connected, within ``dask_timeout`` s, before anything is
    written) or a ``distributed.Client``."""
    from .executors import connect_dask, run_all
    from .sweepguard import validate_sweep

    runs_path = out_dir / "runs.jsonl"
    specs = run_specs(sw)
    if runs_path.exists() and not resume:
        raise ConfigError(f"{runs_path} exists: pass --resume to continue it, or choose another --out")
    if validate:
        cell_hashes = validate_sweep(sw)
    client = connect_dask(dask, dask_timeout) if isinstance(dask, str) else dask
    try:
        return _run_locked(sw, specs, out_dir, jobs, resume, client, on_done, force, on_start, run_all,
                           cell_hashes or {})
    finally:
        if isinstance(dask, str):
            client.close()


def _run_locked(sw, specs, out_dir, jobs, resume, client, on_done, force, on_start, run_all,
                cell_hashes) -> list[dict]:
    from .sweepguard import check_record_hashes, check_resume, folder_lock

    runs_path = out_dir / "runs.jsonl"
    meta = out_dir / "sweep.json"
    out_dir.mkdir(parents=True, exist_ok=True)
    with folder_lock(out_dir):
        if resume:
            check_resume(sw, out_dir, force)
        done = read_done(runs_path) if resume else {}
        if done and not force:
            check_record_hashes(done, cell_hashes, sw, runs_path)
        wanted = {s.run_id for s in specs}
        todo = [s for s in specs if s.run_id not in done]
        if on_start:
            on_start(len(specs) - len(todo), len(specs))
        from .provenance import source_commit

        atomic_write_text(meta, finite_json({"sweep": sw.model_dump(mode="json"), "runs": len(specs),
                                             "commit": source_commit(), "pid": os.getpid()}, indent=2))
        with runs_path.open("a", encoding="utf-8") as f:
            for rec in run_all(todo, execute, jobs, client):
                f.write(finite_json(rec) + "\n")
                f.flush()
                done[rec["run_id"]] = rec
                if on_done:
                    on_done(rec)
    return [done[s.run_id] for s in specs if s.run_id in done and s.run_id in wanted]


# ---------------------------------------------------------------------------------------------
# aggregation


def aggregate(records: list[dict], sw: SweepConfig) -> list[dict]:
    """Per cell: n, success rate, collision-free success rate, mean/std/95 % CI per metric
    (``aggregated_metrics``) over the runs that have a value of it (a metric is ``None`` where it
    does not exist, e.g. path efficiency of a failed run; an errored run has none; the std and
    the CI are ``None`` over a single value)."""
    metrics = aggregated_metrics()
    by_cell: dict[str, list[dict]] = {}
    order: list[Cell] = cells(sw)
    for r in records:
        by_cell.setdefault(r["cell_id"], []).append(r)
    rows = []
    for cell in order:
        rs = sorted(by_cell.get(cell.cell_id, []), key=lambda r: r["seed"])
        if not rs:
            continue
        row: dict[str, Any] = {**cell.key, "n": len(rs)}
        reached = [bool(r.get("reached")) for r in rs]
        clean = [bool(r.get("reached")) and _get(r, "collisions.static") == 0 and _get(r, "collisions.dynamic") == 0
                 for r in rs]
        row["success_rate"] = sum(reached) / len(rs)
        row["clean_success_rate"] = sum(clean) / len(rs)  # reached with 0 contacts; never counts a failure
        row["errors"] = sum(1 for r in rs if r.get("error"))
        outcomes: dict[str, int] = {}
        for r in rs:
            outcomes[r.get("outcome", "error")] = outcomes.get(r.get("outcome", "error"), 0) + 1
        row["outcomes"] = outcomes
        for m in metrics:
            vals = [float(v) for v in (_get(r, m) for r in rs) if v is not None and not r.get("error")]
            name = aggregate_key(m)
            stats = summarise(vals)
            if stats is None:
                row[f"{name}_mean"] = row[f"{name}_std"] = row[f"{name}_ci95"] = None
                continue
            row[f"{name}_mean"] = stats.mean
            # a spread needs two values: with one, the std and the CI are undefined (None), not 0
            row[f"{name}_std"] = stats.std if stats.n > 1 else None
            row[f"{name}_ci95"] = stats.ci95 if stats.n > 1 else None
        rows.append(row)
    return rows

