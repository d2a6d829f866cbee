"""Reading map files: the bytes (one-line errors naming the file), UTF-8 text, the size guard, and
the Grid built from rows listed top row first (SPEC §1: row 0 of a Grid is the bottom)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import InputFileError, MapError
from .types import Grid

MAX_CELLS_DEFAULT = 50_000_000


def read_bytes(path: Path) -> bytes:
    if not path.exists():
        raise InputFileError("no such file", source=str(path))
    if path.is_dir():
        raise InputFileError("is a directory, not a map file", source=str(path))
    try:
        return path.read_bytes()
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror or exc}", source=str(path)) from exc


def decode_text(path: Path, data: bytes) -> str:
    if b"\x00" in data:
        raise MapError("binary data where a text map was expected", source=str(path))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MapError(f"not UTF-8 text (byte {exc.start})", source=str(path)) from None


def check_size(path: Path, rows: int, cols: int, max_cells: int) -> None:
    if rows * cols > max_cells:
        raise MapError(
            f"{cols}x{rows} = {rows * cols} cells exceeds the limit of {max_cells} (raise map.max_cells)",
            source=str(path),
        )


def grid_from_rows(path: Path, top_first: np.ndarray, res: float, origin, fmt: str, **meta) -> Grid:
    """The Grid of a map whose first row is the top one; refuses maps without cells or without a free cell."""
    occ = np.ascontiguousarray(top_first[::-1], dtype=np.uint8)
    if occ.size == 0:
        raise MapError("map has no cells", source=str(path))
    if not (occ == 0).any():
        raise MapError("map has no free cell", source=str(path))
    return Grid(occ=occ, res=float(res), origin=(float(origin[0]), float(origin[1])), source=str(path),
                meta={"format": fmt, **meta})
