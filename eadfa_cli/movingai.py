"""Moving AI benchmarks: ``.map`` grids (``type octile``), ``.scen`` problem files, and the check
of our A* lengths against the optimal lengths a ``.scen`` lists."""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import MapError
from .mapio import MAX_CELLS_DEFAULT, check_size, decode_text, grid_from_rows, map_byte_limit, read_bytes
from .types import Grid


def load_movingai(path: Path, res: float = 1.0, origin=(0.0, 0.0), max_cells: int = MAX_CELLS_DEFAULT) -> Grid:
    """Moving AI ``.map``: ``.``/``G``/``S`` passable, ``@``/``O``/``T``/``W`` blocked."""
    text = decode_text(path, read_bytes(path, map_byte_limit(max_cells)))
    lines = text.splitlines()
    if not any(ln.strip() == "map" for ln in lines):
        raise MapError("missing 'map' line: not a Moving AI .map file", source=str(path))
    header: dict[str, str] = {}
    k = 0
    while k < len(lines) and lines[k].strip() != "map":
        parts = lines[k].split()
        if len(parts) == 2:
            header[parts[0]] = parts[1]
        elif parts:
            raise MapError(f"line {k + 1}: malformed header line {lines[k].strip()!r}", source=str(path))
        k += 1
    if k == len(lines):
        raise MapError("missing 'map' line: not a Moving AI .map file", source=str(path))
    for key in ("type", "height", "width"):
        if key not in header:
            raise MapError(f"missing header key {key!r}", source=str(path))
    if header["type"] != "octile":
        raise MapError(f"unsupported map type {header['type']!r} (only 'octile')", source=str(path))
    try:
        h, w = int(header["height"]), int(header["width"])
    except ValueError:
        raise MapError("height/width are not integers", source=str(path)) from None
    if h <= 0 or w <= 0:
        raise MapError(f"height {h} / width {w} must be positive", source=str(path))
    check_size(path, h, w, max_cells)
    body = [ln.rstrip("\r\n") for ln in lines[k + 1:]]
    while body and not body[-1].strip():
        body.pop()
    if len(body) != h:
        raise MapError(f"header says height {h} but {len(body)} rows follow", source=str(path))
    lut = np.full(256, 255, np.uint8)
    for ch in ".GS":
        lut[ord(ch)] = 0
    for ch in "@OTW":
        lut[ord(ch)] = 1
    grid = np.empty((h, w), np.uint8)
    for i, ln in enumerate(body):
        if len(ln) != w:
            raise MapError(f"row {i} has {len(ln)} cells, header says width {w}", source=str(path))
        raw = np.frombuffer(ln.encode("latin-1", "replace"), np.uint8)
        vals = lut[raw]
        if (vals == 255).any():
            j = int(np.argmax(vals == 255))
            raise MapError(f"row {i} column {j}: unknown terrain {ln[j]!r}", source=str(path))
        grid[i] = vals
    return grid_from_rows(path, grid, res, origin, "movingai")


@dataclass(frozen=True)
class ScenProblem:
    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]  # (x, y) Moving AI: x = column, y = row from the top
    goal: tuple[int, int]
    optimal: float
    optimal_text: str
    line: int

    @property
    def tolerance(self) -> float:
        """One unit of the last printed digit. Files print 8 decimals or 6 significant digits,
        and the 6-digit ones truncate rather than round (AcrosstheCape: 234.76450 is printed
        234.764), so half a unit would reject correct lengths."""
        t = self.optimal_text
        decimals = len(t.split(".", 1)[1]) if "." in t else 0
        tol = 10.0 ** (-decimals)
        if self.optimal > 0:
            tol = min(tol, 10.0 ** (math.floor(math.log10(self.optimal)) - 5))
        return tol + 1e-9 * max(1.0, self.optimal)


def read_scen(path: str | os.PathLike) -> list[ScenProblem]:
    path = Path(path)
    text = decode_text(path, read_bytes(path))
    lines = text.splitlines()
    if not lines or not lines[0].strip().lower().startswith("version"):
        raise MapError("first line must be 'version N': not a Moving AI .scen file", source=str(path))
    out = []
    for i, ln in enumerate(lines[1:], start=2):
        if not ln.strip():
            continue
        parts = ln.split("\t") if "\t" in ln else ln.split()
        if len(parts) != 9:
            raise MapError(f"line {i}: expected 9 fields, got {len(parts)}", source=str(path))
        try:
            b, w, h, sx, sy, gx, gy = (int(parts[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            opt = float(parts[8])
        except ValueError:
            raise MapError(f"line {i}: malformed numbers", source=str(path)) from None
        out.append(ScenProblem(b, parts[1], w, h, (sx, sy), (gx, gy), opt, parts[8].strip(), i))
    return out


def check_scen(grid: Grid, problems: list[ScenProblem]) -> list[dict]:
    """Plan every problem on ``grid`` (loaded with row 0 at the bottom): one record per problem,
    ``matched`` when our A* length is the listed optimum within its printed precision (or both
    find no path). Moving AI's (x, y) has y counted from the top, so its cell is (x, H-1-y)."""
    from .kernels.astar import astar_grid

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


def scen_summary(records: list[dict], time_s: float) -> dict:
    """The counts of a ``check_scen`` result: problems, matched, mismatches, no path, A* expansions."""
    matched = sum(r["matched"] for r in records)
    return {"total": len(records), "matched": matched, "mismatches": len(records) - matched,
            "no_path": sum(r["status"] == "no_path" for r in records),
            "expansions": sum(r.get("expansions", 0) for r in records), "time_s": time_s}
