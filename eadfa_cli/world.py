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
               extra: dict[str, Any] | None = None) -> World:
    """Resolve the scenario (a bundled name or a file; ``None``: the defaults, then ``extra`` and
    ``overrides`` must name a map), import its plugin modules, check its metric parameters, and
    load its map."""
    from .metrics.catalogue import check_settings

    scn, raw = load_scenario(scenario, overrides, extra)
    registry.discover(scn.plugins.modules)
    check_settings(scn.metrics)
    return World(scn, raw, load_grid(scn, resolve_map_path(scn, raw["_base_dir"])))


def load_grid(scn: Scenario, path: str | Path) -> Grid:
    """The scenario's map, read with its map settings."""
    m = scn.map
    return load_map(path, m.format, res=m.resolution, origin=m.origin, unknown_blocked=m.unknown_as_blocked,
                    image_threshold=m.image_threshold, max_cells=m.max_cells)
