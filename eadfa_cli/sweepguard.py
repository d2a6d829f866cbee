"""What a sweep checks before its first run: every cell's configuration (``validate_sweep``), that
no other sweep writes into its folder (``folder_lock``), and that ``--resume`` continues the
same sweep (``check_resume``).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Iterator
from pathlib import Path

from .errors import ConfigError, EadfaError
from .sweep import SweepConfig, run_specs


def _cell_text(cell) -> str:
    return ", ".join(f"{k}={json.dumps(v) if not isinstance(v, str) else v}" for k, v in cell.key.items())


def validate_sweep(sw: SweepConfig) -> dict[str, str | None]:
    """Load every cell's configuration (the scenario, the planner, ``[base]`` and the cell's
    ``[grid]``/``[zip]`` values) and read each map it names once, before any run: the first
    problem is a ``ConfigError`` naming the cell and the key. Returns each cell's config hash
    by cell id, the hash its runs record (None for a generated scene: each seed has its own)."""
    from . import registry
    from .config import config_hash
    from .loading import load_scenario
    from .metrics.catalogue import check_settings
    from .world import load_grid, resolve_map_path

    first = {}  # one spec per cell: the runs of a cell differ only by their seed
    for spec in run_specs(sw):
        first.setdefault(spec.cell.cell_id, spec)
    maps: set = set()
    hashes: dict[str, str | None] = {}
    for i, spec in enumerate(first.values(), start=1):
        try:
            scn, raw = load_scenario(spec.source, list(spec.overrides), {}, label="sweep key")
            registry.discover(scn.plugins.modules)  # as world.prepare_scenario does for a run
            check_settings(scn.metrics)
            check_plugins(scn)
            if scn.map.file and scn.scene is None:
                m = scn.map
                path = resolve_map_path(scn, raw["_base_dir"])
                key = (str(path), m.format, m.resolution, m.origin, m.unknown_as_blocked, m.image_threshold,
                       m.max_cells)
                if key not in maps:
                    load_grid(scn, path)
                    maps.add(key)
        except EadfaError as exc:
            where = f"cell {i} of {len(first)} ({_cell_text(spec.cell)})"
            raise ConfigError(f"{where}: {exc}", source=sw.source or None) from None
        hashes[spec.cell.cell_id] = config_hash(scn) if scn.scene is None else None
    return hashes


def check_record_hashes(done: dict[str, dict], hashes: dict[str, str | None], sw: SweepConfig,
                        runs_path: Path) -> None:
    """Refuse to ``--resume`` over records made with another configuration of their cell than
    the one the cell has now (a scenario file, a preset, a map setting or a default changed
    since): their config hash differs from the cell's."""
    from .sweep import cells

    stale = [r for r in done.values() if hashes.get(r.get("cell_id")) and r.get("config_hash")
             and r["config_hash"] != hashes[r["cell_id"]]]
    if stale:
        cell = next(c for c in cells(sw) if c.cell_id == stale[0]["cell_id"])
        raise ConfigError(f"{len(stale)} of its runs were made with another configuration than their cell has now "
                          f"(first: {_cell_text(cell)}, config hash {stale[0]['config_hash']}, now "
                          f"{hashes[cell.cell_id]}): a scenario file, preset or default changed; choose another "
                          "--out, or pass --force", source=str(runs_path))


def check_plugins(scn) -> None:
    """The plugins a run of ``scn`` builds exist and take their parameters: the optimiser chain,
    the safety weighting and the evaluators with a weight (a run builds them the same way)."""
    from pydantic import ValidationError

    from . import registry
    from .errors import PluginError
    from .global_planner import build_chain

    build_chain(scn.global_planner)
    lp = scn.local_planner
    wanted = [("weighting", lp.weighting, lp.weighting_params, "local_planner.weighting")]
    wanted += [("evaluator", n, None, f"local_planner.weights.{n}") for n, w in lp.weights.items() if w > 0]
    for kind, name, params, key in wanted:
        try:
            cls = registry.get(kind, name)
        except PluginError as exc:
            raise PluginError(str(exc), source=key) from None
        try:
            cls.Params.model_validate(params or {})
        except ValidationError as exc:
            e = exc.errors()[0]
            raise ConfigError(f"{key} params.{'.'.join(map(str, e['loc']))}: {e['msg']}") from None


def sweep_fingerprint(sw: SweepConfig) -> str:
    """What identifies a sweep's runs apart from how many there are: the sha256 (16 hex digits) of
    its config without ``runs`` and ``description`` (more runs, or a new description, may resume
    the same folder; another grid, base, scenario or seed may not)."""
    doc = sw.model_dump(mode="json", exclude={"runs", "description"})
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def check_resume(sw: SweepConfig, out_dir: Path, force: bool) -> None:
    """Refuse to ``--resume`` a folder whose ``sweep.json`` holds another sweep (a changed grid,
    base, scenario list, seed, ...), unless ``force``."""
    meta = out_dir / "sweep.json"
    if force or not meta.is_file():
        return
    try:
        old = SweepConfig.model_validate(json.loads(meta.read_text(encoding="utf-8"))["sweep"])
    except (OSError, ValueError, KeyError, TypeError):
        raise ConfigError("not a sweep config (pass --force to resume over it anyway)", source=str(meta)) from None
    if sweep_fingerprint(old) != sweep_fingerprint(sw):
        new_doc, old_doc = sw.model_dump(mode="json"), old.model_dump(mode="json")
        changed = [k for k in new_doc if k not in ("runs", "description") and new_doc[k] != old_doc.get(k)]
        raise ConfigError(f"the sweep's configuration changed since these runs ({', '.join(changed)}): resuming "
                          "would mix two sweeps; choose another --out, or pass --force", source=str(meta))


@contextlib.contextmanager
def folder_lock(out_dir: Path) -> Iterator[None]:
    """An exclusive lock on the sweep folder for as long as the block runs: a second sweep into
    the same folder exits 2, naming the process that holds it (the ``pid`` of its ``sweep.json``).
    The lock is a ``flock`` on the folder itself: no lock file, and it goes with its process, so a
    killed sweep never leaves the folder locked."""
    import fcntl

    fd = os.open(out_dir, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConfigError(f"another sweep is writing to this folder ({_holder(out_dir)}); wait for it to "
                              "finish, or choose another --out", source=str(out_dir)) from None
        yield
    finally:
        os.close(fd)


def _holder(out_dir: Path) -> str:
    try:
        pid = json.loads((out_dir / "sweep.json").read_text(encoding="utf-8")).get("pid")
    except (OSError, ValueError, AttributeError):
        pid = None
    return f"pid {pid}" if isinstance(pid, int) else "its pid is not recorded yet"
