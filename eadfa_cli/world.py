"""A scenario and its map, ready to plan on: the resolved config and the map, plugins discovered.
(The planners' configuration space is derived from the map by ``global_planner.plan``; the map
itself is what gaps and contacts are measured against.)"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

from . import registry
from .config import Scenario
from .loading import load_scenario, resolve_map_path
from .maps import load_map
from .types import Grid


class World(NamedTuple):
    scenario: Scenario
    raw: dict[str, Any]  # the merged config before validation, with _base_dir, _source, _sources
    grid: Grid  # the map as read from its file


def load_world(scenario: str | None = None, overrides: list[str] | tuple[str, ...] = (),
               extra: dict[str, Any] | None = None, seed: int | None = None) -> World:
    """Resolve the scenario (a bundled name or a file; ``None``: the defaults, then ``extra`` and
    ``overrides`` must name a map), import its plugin modules, check its metric parameters, and
    load its map. A scenario with a ``[scene]`` table gets the scene of ``seed`` (default
    ``sim.seed``): its map, start, goal and obstacles (``scenes/``)."""
    scn, raw = prepare_scenario(scenario, overrides, extra)
    if scn.scene is not None:
        return scene_world(scn, raw, scn.sim.seed if seed is None else seed)
    return World(scn, raw, load_grid(scn, resolve_map_path(scn, raw["_base_dir"])))


def prepare_scenario(scenario: str | None = None, overrides: list[str] | tuple[str, ...] = (),
                     extra: dict[str, Any] | None = None) -> tuple[Scenario, dict[str, Any]]:
    """``load_scenario``, then the scenario's plugin modules and its metric parameters checked."""
    from .metrics.catalogue import check_settings

    scn, raw = load_scenario(scenario, overrides, extra)
    registry.discover(scn.plugins.modules)
    check_settings(scn.metrics)
    return scn, raw


def scene_world(scn: Scenario, raw: dict[str, Any], seed: int, base: Grid | None = None) -> World:
    """The world of a generated scenario for ``seed``: the scene's map (or the scenario's own, for
    kinds that place things on it: ``base``, read from ``map.file`` when not given), with its
    start, goal and moving obstacles filled in."""
    from .config import ObstacleConfig
    from .scenes import generate

    if base is None and scn.map.file:
        base = load_grid(scn, resolve_map_path(scn, raw.get("_base_dir", ".")))
    scene = generate(scn, seed, base)
    obstacles = [ObstacleConfig.model_validate(o) for o in scene.obstacles] + list(scn.obstacles)
    scn = scn.model_copy(update={"start": scene.start, "goal": scene.goal, "obstacles": obstacles})
    return World(scn, {**raw, "_scene": scene.info}, scene.grid)


def run_grid(scn: Scenario, map_file: str, seed: int) -> Grid:
    """The map a run record was made on: its file, or its scene regenerated from the seed."""
    if scn.scene is not None:
        return scene_world(scn, {}, seed).grid
    return load_grid(scn, map_file)


def load_grid(scn: Scenario, path: str | Path) -> Grid:
    """The scenario's map, read with its map settings."""
    m = scn.map
    return load_map(path, m.format, res=m.resolution, origin=m.origin, unknown_blocked=m.unknown_as_blocked,
                    image_threshold=m.image_threshold, max_cells=m.max_cells)
