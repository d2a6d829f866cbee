"""``eadfa plan MAP.map --scen MAP.map.scen``: our A* lengths against Moving AI's optimal ones."""

from __future__ import annotations

import json
import time
from pathlib import Path


def check_scen(grid, problems) -> list[dict]:
    """Plan every problem on ``grid`` (loaded with row 0 at the bottom). Moving AI's (x, y) has
    y counted from the top, so its cell is (x, H-1-y)."""
    from ..kernels.astar import astar_grid

    rows, cols = grid.shape
    out = []
    for pb in problems:
        sx, sy = pb.start
        gx, gy = pb.goal
        s = (rows - 1 - sy) * cols + sx
        g = (rows - 1 - gy) * cols + gx
        rec = {"line": pb.line, "bucket": pb.bucket, "start": [sx, sy], "goal": [gx, gy],
               "optimal": pb.optimal}
        valid = all(0 <= v < lim for v, lim in ((sx, cols), (gx, cols), (sy, rows), (gy, rows)))
        if not valid or grid.occ[rows - 1 - sy, sx] or grid.occ[rows - 1 - gy, gx]:
            rec.update(length=None, status="invalid", matched=False)
            out.append(rec)
            continue
        t0 = time.perf_counter()
        cells, cost, exp = astar_grid(grid.occ, s, g)
        rec["time_s"] = time.perf_counter() - t0
        rec["expansions"] = int(exp)
        unreachable_listed = pb.optimal == 0.0 and pb.start != pb.goal
        if len(cells) == 0:
            rec.update(length=None, status="no_path", matched=unreachable_listed)
        else:
            length = float(cost) * grid.res
            rec.update(length=length, status="path",
                       matched=(not unreachable_listed) and abs(length - pb.optimal) <= pb.tolerance)
        out.append(rec)
    return out


def run_scen(map_path: Path, scen_path: Path, limit: int | None, as_json: bool, overrides: list[str]) -> int:
    from .. import __version__
    from ..loading import load_scenario
    from ..maps import load_map, read_scen

    scn, _ = load_scenario(None, overrides)  # validates --set; map.max_cells etc. apply
    problems = read_scen(scen_path)
    if limit is not None:
        problems = problems[:limit]
    fmt = scn.map.format if scn.map.format != "auto" else ("movingai" if map_path.suffix == ".map" else "auto")
    grid = load_map(map_path, fmt, max_cells=scn.map.max_cells)
    t0 = time.perf_counter()
    recs = check_scen(grid, problems)
    total_s = time.perf_counter() - t0
    matched = sum(r["matched"] for r in recs)
    summary = {"version": __version__, "map": str(map_path), "scen": str(scen_path), "total": len(recs),
               "matched": matched, "mismatches": len(recs) - matched,
               "no_path": sum(r["status"] == "no_path" for r in recs),
               "expansions": sum(r.get("expansions", 0) for r in recs), "time_s": total_s}
    if as_json:
        print(json.dumps({**summary, "problems": recs}))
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
