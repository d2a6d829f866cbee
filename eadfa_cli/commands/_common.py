"""Shared by commands: resolve config + map, and turn results into plain rows."""

from __future__ import annotations


def load_world(scenario, overrides, extra):
    """(Scenario, raw dict, Grid with inflation applied, Grid as loaded)."""
    from .. import registry
    from ..loading import load_scenario, resolve_map_path

    scn, raw = load_scenario(scenario, overrides, extra)
    registry.discover(scn.plugins.modules)
    grid, loaded = load_grids(scn, resolve_map_path(scn, raw["_base_dir"]))
    return scn, raw, grid, loaded


def load_grids(scn, path):
    """(Grid with inflation applied, Grid as loaded) for the scenario's map settings."""
    from ..maps import inflate, load_map

    m = scn.map
    loaded = load_map(path, m.format, res=m.resolution, origin=m.origin, unknown_blocked=m.unknown_as_blocked,
                      image_threshold=m.image_threshold, max_cells=m.max_cells)
    return inflate(loaded, m.inflation_radius), loaded


def stage_rows(result) -> list[dict]:
    base = result.stages[0].stats.length
    rows = []
    for st in result.stages:
        s = st.stats
        rows.append({
            "name": st.name,
            "plugin": st.plugin,
            "length": s.length,
            "change_pct": 100.0 * (s.length - base) / base if base > 0 else 0.0,
            "transition_points": s.transition_points,
            "turning_deg": s.turning_deg,
            "min_clearance": s.min_clearance,
            "time_s": s.time_s,
        })
    return rows
