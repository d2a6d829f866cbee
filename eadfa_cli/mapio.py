"""Reading map files: the bytes (one-line errors naming the file), UTF-8 text, the size guard, and
the Grid built from rows listed top row first (SPEC §1: row 0 of a Grid is the bottom)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import MapError
from .types import Grid

MAX_CELLS_DEFAULT = 50_000_000
#: bytes a map file may have per cell of ``map.max_cells`` (an ASCII PGM with comments, a text
#: map with CRLF line ends), plus a fixed allowance for headers and compressed images
BYTES_PER_CELL = 16
BYTES_EXTRA = 1 << 20
#: the files that hold no cells (a ROS map YAML, a Moving AI .scen) are capped at this
MAX_SIDE_FILE_BYTES = 64 << 20


def map_byte_limit(max_cells: int) -> int:
    """The largest map file read for a ``map.max_cells`` limit (the file is refused unread beyond)."""
    return BYTES_PER_CELL * max_cells + BYTES_EXTRA


def read_bytes(path: Path, limit: int = MAX_SIDE_FILE_BYTES) -> bytes:
    """The bytes of a map file, ``limit`` at most (``io.read_limited``: a regular file by its size,
    a FIFO or device after ``limit + 1`` bytes)."""
    from .io import read_limited

    return read_limited(path, limit, "map file")


def decode_text(path: Path, data: bytes) -> str:
    """UTF-8 text; a leading byte-order mark (as Windows editors write) is dropped."""
    if b"\x00" in data:
        raise MapError("binary data where a text map was expected", source=str(path))
    try:
        return data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        raise MapError(f"not UTF-8 text (byte {exc.start})", source=str(path)) from None


def check_size(path: Path, rows: int, cols: int, max_cells: int) -> None:
    """Refuse a map of more than ``max_cells`` cells (call it with the header's size, before the
    cells are decoded)."""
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
