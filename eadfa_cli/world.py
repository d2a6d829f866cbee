"""A scenario and its map, ready to plan on: the resolved config, the map as loaded and the map the
planners use (with ``map.inflation_radius`` applied), plugins discovered."""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

from . import registry
from .config import Scenario
from .loading import load_scenario, resolve_map_path
from .maps import inflate, load_map
from .types import Grid


class World(NamedTuple):
    scenario: Scenario
    raw: dict[str, Any]  # the merged config before validation, with _base_dir, _source, _sources
    grid: Grid  # inflated by map.inflation_radius: what A* and the DWA plan on
    loaded: Grid  # the map as read from its file (drawn under the plots)


def load_world(scenario: str | None = None, overrides: list[str] | tuple[str, ...] = (),
               extra: dict[str, Any] | None = None) -> World:
    """Resolve the scenario (a bundled name or a file; ``None``: the defaults, then ``extra`` and
    ``overrides`` must name a map), import its plugin modules, check its metric parameters, and
    load its map."""
    from .metrics.catalogue import check_settings

    scn, raw = load_scenario(scenario, overrides, extra)
    registry.discover(scn.plugins.modules)
    check_settings(scn.metrics)
    grid, loaded = load_grids(scn, resolve_map_path(scn, raw["_base_dir"]))
    return World(scn, raw, grid, loaded)


def load_grids(scn: Scenario, path: str | Path) -> tuple[Grid, Grid]:
    """(Grid with inflation applied, Grid as loaded) for the scenario's map settings."""
    m = scn.map
    loaded = load_map(path, m.format, res=m.resolution, origin=m.origin, unknown_blocked=m.unknown_as_blocked,
                      image_threshold=m.image_threshold, max_cells=m.max_cells)
    return inflate(loaded, m.inflation_radius), loaded
