"""``eadfa plan MAP.map --scen MAP.map.scen``: our A* lengths against Moving AI's optimal ones."""

from __future__ import annotations

import time
from pathlib import Path

from ..io import finite_json


def run_scen(map_path: Path, scen_path: Path, limit: int | None, as_json: bool, overrides: list[str]) -> int:
    from .. import __version__
    from ..loading import load_scenario
    from ..maps import load_map
    from ..movingai import check_scen, read_scen, scen_summary

    scn, _ = load_scenario(None, overrides)  # validates --set; map.max_cells etc. apply
    problems = read_scen(scen_path)
    if limit is not None:
        problems = problems[:limit]
    fmt = scn.map.format if scn.map.format != "auto" else ("movingai" if map_path.suffix == ".map" else "auto")
    grid = load_map(map_path, fmt, max_cells=scn.map.max_cells)
    from ..kernels.astar import MAX_PACKED_SIDE
    from ._common import prepare_kernels

    prepare_kernels(("astar",) if max(grid.shape) <= MAX_PACKED_SIDE else ("astar-large",))
    t0 = time.perf_counter()
    recs = check_scen(grid, problems)
    total_s = time.perf_counter() - t0
    summary = {"version": __version__, "map": str(map_path), "scen": str(scen_path), **scen_summary(recs, total_s)}
    matched = summary["matched"]
    if as_json:
        print(finite_json({**summary, "problems": recs}))
    else:
        from rich.console import Console
        from rich.table import Table

        t = Table(title=f"{map_path.name}: A* vs Moving AI optimal lengths")
        for col in ("problems", "matched", "mismatches", "no path", "expansions", "time (s)"):
            t.add_column(col, justify="right")
        t.add_row(str(summary["total"]), str(matched), str(summary["mismatches"]), str(summary["no_path"]),
                  str(summary["expansions"]), f"{total_s:.3f}")
        Console().print(t)
        bad = [r for r in recs if not r["matched"]][:10]
        for r in bad:
            ln = r["length"]
            Console(stderr=True).print(f"mismatch line {r['line']}: ours "
                                       f"{'no path' if ln is None else f'{ln:.8f}'} vs {r['optimal']}")
    return 0 if matched == len(recs) else 3
