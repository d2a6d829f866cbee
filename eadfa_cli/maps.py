"""Map loaders and the clearance field.

Formats (SPEC §1 frames: the files list the top row first; the loaders flip so row 0 is the bottom):
  text      ``#``/``1`` blocked, ``.``/``0`` free, one row per line
  image     any image imageio reads (PNG, BMP, ...): dark (grey < threshold) = blocked
  ros       ROS map_server YAML + PGM/PNG: image relative to the YAML, resolution, origin, negate,
            occupied_thresh, free_thresh, mode trinary/scale/raw; unknown -> blocked by default
  movingai  Moving AI ``.map`` (``type octile``): ``movingai.py``, with the ``.scen`` problem files
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path

import numpy as np

from .errors import InputFileError, MapError
from .io import YamlAliasBomb, load_yaml
from .mapio import MAX_CELLS_DEFAULT, check_size, decode_text, grid_from_rows, map_byte_limit, read_bytes
from .movingai import load_movingai
from .types import Grid

FORMATS = ("auto", "text", "image", "ros", "movingai")
_IMAGE_EXT = {".png", ".bmp", ".gif", ".jpg", ".jpeg", ".tif", ".tiff", ".pgm", ".pbm", ".ppm"}


def detect_format(path: Path) -> str:
    ext = path.suffix.lower()
    if ext == ".map":
        return "movingai"
    if ext in (".yaml", ".yml"):
        return "ros"
    if ext in _IMAGE_EXT:
        return "image"
    return "text"


def load_text(path: Path, res: float = 1.0, origin=(0.0, 0.0), max_cells: int = MAX_CELLS_DEFAULT) -> Grid:
    text = decode_text(path, read_bytes(path, map_byte_limit(max_cells)))
    lines = [ln.rstrip("\r\n \t") for ln in text.splitlines()]
    while lines and not lines[-1]:
        lines.pop()
    if not lines:
        raise MapError("empty map file", source=str(path))
    width = len(lines[0])
    rows = []
    for i, ln in enumerate(lines, start=1):
        if not ln:
            raise MapError(f"line {i} is blank (a text map has one row of cells per line, no blank lines)",
                           source=str(path))
        if len(ln) != width:
            raise MapError(f"line {i} has {len(ln)} cells, line 1 has {width} (ragged rows)", source=str(path))
        row = []
        for j, ch in enumerate(ln, start=1):
            if ch in "#1":
                row.append(1)
            elif ch in ".0":
                row.append(0)
            else:
                raise MapError(f"line {i} column {j}: unknown cell character {ch!r} (use # or 1 for blocked, "
                               ". or 0 for free)", source=str(path))
        rows.append(row)
    check_size(path, len(rows), width, max_cells)
    return grid_from_rows(path, np.array(rows, dtype=np.uint8), res, origin, "text")


def _read_pgm(path: Path, data: bytes, max_cells: int = MAX_CELLS_DEFAULT) -> np.ndarray:
    """8-bit P5 (binary) or P2 (ASCII) PGM, strictly checked; its size against ``max_cells`` from
    the header, before the pixels are read."""
    magic = data[:2]
    if magic not in (b"P5", b"P2"):
        raise MapError(f"not a PGM image (magic {magic!r}, expected b'P5' or b'P2')", source=str(path))
    # header tokens: magic, width, height, maxval, with '#' comments
    tokens: list[bytes] = []
    i = 2
    while len(tokens) < 3:
        while i < len(data) and data[i:i + 1].isspace():
            i += 1
        if i < len(data) and data[i:i + 1] == b"#":
            while i < len(data) and data[i:i + 1] not in (b"\n", b"\r"):
                i += 1
            continue
        j = i
        while j < len(data) and not data[j:j + 1].isspace() and data[j:j + 1] != b"#":
            j += 1
        if j == i:
            raise MapError("truncated PGM header", source=str(path))
        tokens.append(data[i:j])
        i = j
    try:
        w, h, maxval = (int(t) for t in tokens)
    except ValueError:
        raise MapError(f"malformed PGM header {b' '.join(tokens)!r}", source=str(path)) from None
    if w <= 0 or h <= 0:
        raise MapError(f"PGM size {w}x{h} must be positive", source=str(path))
    if maxval > 255:
        raise MapError(f"16-bit PGM (maxval {maxval}) is not supported; convert it to 8-bit", source=str(path))
    if maxval <= 0:
        raise MapError(f"PGM maxval {maxval} must be 1..255", source=str(path))
    check_size(path, h, w, max_cells)
    if magic == b"P5":
        i += 1  # exactly one whitespace byte after maxval
        pix = np.frombuffer(data, np.uint8, count=-1, offset=i) if i <= len(data) else np.empty(0, np.uint8)
        if pix.size < w * h:
            raise MapError(f"truncated PGM: {pix.size} of {w * h} pixels present", source=str(path))
        img = pix[: w * h].reshape(h, w)
    else:
        vals = data[i:].split()
        if len(vals) < w * h:
            raise MapError(f"truncated PGM: {len(vals)} of {w * h} pixels present", source=str(path))
        nums = []
        for n, v in enumerate(vals[: w * h], start=1):
            if not v.isdigit():
                raise MapError(f"pixel {n} is not a non-negative integer: {v.decode('latin-1')!r}",
                               source=str(path))
            nums.append(int(v))
        img = np.array(nums, dtype=np.int64).reshape(h, w)
    if img.size and int(img.max()) > maxval:
        raise MapError(f"pixel value {int(img.max())} exceeds maxval {maxval}", source=str(path))
    if maxval != 255:
        img = np.round(img.astype(np.float64) * 255.0 / maxval)
    return img.astype(np.uint8)


def _image_size(path: Path, data: bytes) -> tuple[int, int] | None:
    """(width, height) from an image's header, without decoding its pixels: a PNG's IHDR, else
    what Pillow reads from the header; None when neither can tell."""
    if data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR":
        return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    try:
        import io
        import warnings

        from PIL import Image
    except ImportError:  # pragma: no cover - imageio without Pillow
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # DecompressionBombWarning: we check the size ourselves
            limit, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None
            try:
                with Image.open(io.BytesIO(data)) as im:
                    return im.size
            finally:
                Image.MAX_IMAGE_PIXELS = limit
    except Exception:  # not an image Pillow knows: imageio says so below
        return None


def _read_image(path: Path, max_cells: int = MAX_CELLS_DEFAULT) -> np.ndarray:
    """Grey uint8 (rows, cols), top row first; the size checked against ``max_cells`` from the
    header, before decoding (a small file can hold a huge image)."""
    data = read_bytes(path, map_byte_limit(max_cells))
    if data[:2] in (b"P5", b"P2") or path.suffix.lower() == ".pgm":
        return _read_pgm(path, data, max_cells)
    size = _image_size(path, data)
    if size is not None:
        check_size(path, size[1], size[0], max_cells)
    import imageio.v3 as iio

    try:
        img = np.asarray(iio.imread(data))
    except Exception as exc:
        raise MapError(f"not an image imageio can read ({type(exc).__name__})", source=str(path)) from None
    if img.ndim not in (2, 3) or (img.ndim == 3 and img.shape[2] not in (1, 2, 3, 4)):
        raise MapError(f"unsupported image shape {img.shape}", source=str(path))
    img = _to_255(path, img)
    if img.ndim == 3:
        if img.shape[2] in (2, 4):  # grey/colour + alpha: transparent pixels count as free
            alpha = img[:, :, -1:] / 255.0
            img = img[:, :, :-1] * alpha + 255.0 * (1.0 - alpha)
        img = img.mean(axis=2)
    return np.asarray(np.clip(np.round(img), 0, 255), dtype=np.uint8)


def _to_255(path: Path, img: np.ndarray) -> np.ndarray:
    """Pixel values as float64 on the 0..255 scale, whatever the image's sample type."""
    if img.dtype == np.bool_:  # 1-bit images: True = white
        return img.astype(np.float64) * 255.0
    if img.dtype == np.uint8:
        return img.astype(np.float64)
    if img.dtype == np.uint16:
        return img.astype(np.float64) / 257.0
    if np.issubdtype(img.dtype, np.integer):  # e.g. int32 ("I" mode): 16-bit samples
        lo, hi = (int(img.min()), int(img.max())) if img.size else (0, 0)
        if lo < 0 or hi > 65535:
            raise MapError(f"{img.dtype} pixel values {lo}..{hi} outside 0..65535", source=str(path))
        return img.astype(np.float64) / 257.0
    if np.issubdtype(img.dtype, np.floating):
        f = img.astype(np.float64)
        if not np.isfinite(f).all() or (f.size and (f.min() < 0.0 or f.max() > 1.0)):
            raise MapError("floating-point image values must be finite and in 0..1", source=str(path))
        return f * 255.0
    raise MapError(f"unsupported pixel type {img.dtype}", source=str(path))


def sidecar_yaml(path: Path) -> Path | None:
    """The ROS map YAML beside an image (``plan.yaml`` for ``plan.png``) whose ``image`` is that
    image, or None."""
    for ext in (".yaml", ".yml"):
        side = path.with_suffix(ext)
        if side.is_file():
            import yaml

            try:
                doc = load_yaml(decode_text(side, read_bytes(side)))
            except (yaml.YAMLError, MapError, ValueError, InputFileError):
                return None
            if isinstance(doc, dict) and isinstance(doc.get("image"), str) and \
                    (side.parent / doc["image"]).resolve() == path.resolve():
                return side
    return None


def load_image(path: Path, res: float | None = None, origin=(0.0, 0.0), threshold: float = 0.5,
               max_cells: int = MAX_CELLS_DEFAULT, unknown_blocked: bool = True) -> Grid:
    """An image map: dark pixels (grey below ``threshold``) are blocked. Its resolution is ``res``;
    unset, the one a sidecar YAML gives (the image is then read as that ROS map), else 1 m per
    pixel, with a warning when the image is larger than 100 pixels."""
    if res is None:
        side = sidecar_yaml(path)
        if side is not None:
            return load_ros(side, unknown_blocked, max_cells)
    img = _read_image(path, max_cells)
    if res is None:
        res = 1.0
        if max(img.shape) > 100:
            import warnings

            from .errors import EadfaWarning

            warnings.warn(EadfaWarning(f"{path}: {img.shape[1]}x{img.shape[0]} px read at 1 m per pixel (set "
                                       "map.resolution, or put a ROS map YAML with the same name beside it)"),
                          stacklevel=2)
    return grid_from_rows(path, (img < threshold * 255.0).astype(np.uint8), res, origin, "image")


def load_ros(path: Path, unknown_blocked: bool = True, max_cells: int = MAX_CELLS_DEFAULT) -> Grid:
    """ROS map_server YAML. Pixel v -> p = (255 - v)/255 (v/255 when negate); trinary/scale:
    p > occupied_thresh occupied, p < free_thresh free, else unknown (scale: in-between cells are
    unknown to a binary planner). raw: v itself is the occupancy 0..100, >100 unknown."""
    import yaml

    text = decode_text(path, read_bytes(path))
    try:
        doc = load_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        raise MapError(f"malformed YAML{where}", source=str(path)) from None
    except (YamlAliasBomb, RecursionError) as exc:
        raise MapError(str(exc) if isinstance(exc, YamlAliasBomb) else "YAML nested too deep",
                       source=str(path)) from None
    if not isinstance(doc, dict):
        raise MapError("expected a YAML mapping with image, resolution, origin", source=str(path))
    for key in ("image", "resolution", "origin"):
        if key not in doc:
            raise MapError(f"missing key {key!r}", source=str(path))
    try:
        res = float(doc["resolution"])
    except (TypeError, ValueError):
        raise MapError(f"resolution {doc['resolution']!r} is not a number", source=str(path)) from None
    if not math.isfinite(res) or res < 1e-6:
        raise MapError(f"resolution must be a number >= 1e-6 m, got {doc['resolution']!r}", source=str(path))
    origin = doc["origin"]
    if (not isinstance(origin, list) or len(origin) not in (2, 3)
            or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in origin)):
        raise MapError(f"origin must be [x, y, yaw] numbers, got {origin!r}", source=str(path))
    if len(origin) == 3 and abs(origin[2]) > 1e-9:
        raise MapError(f"origin yaw {origin[2]} is not supported (rotated maps)", source=str(path))
    negate = doc.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise MapError(f"negate must be 0 or 1, got {negate!r}", source=str(path))
    occ_t = doc.get("occupied_thresh", 0.65)
    free_t = doc.get("free_thresh", 0.196)
    for key, val in (("occupied_thresh", occ_t), ("free_thresh", free_t)):
        if not isinstance(val, (int, float)) or not 0.0 <= val <= 1.0:
            raise MapError(f"{key} must be a number in [0, 1], got {val!r}", source=str(path))
    if free_t > occ_t:
        raise MapError(f"free_thresh {free_t} is above occupied_thresh {occ_t}", source=str(path))
    mode = doc.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapError(f"mode must be trinary, scale or raw, got {mode!r}", source=str(path))
    if not isinstance(doc["image"], str) or not doc["image"]:
        raise MapError("image must be a file name", source=str(path))
    img_path = Path(doc["image"])
    if not img_path.is_absolute():
        img_path = path.parent / img_path
    if not img_path.exists():
        raise MapError(f"image {doc['image']!r} not found (looked for {img_path})", source=str(path))
    img = _read_image(img_path, max_cells).astype(np.float64)
    unknown_val = 1 if unknown_blocked else 0
    if mode == "raw":
        occupied = img > occ_t * 100.0
        free = img < free_t * 100.0
        unknown = (img > 100.0) | ~(occupied | free)
        occupied &= img <= 100.0
    else:
        p = img / 255.0 if negate else (255.0 - img) / 255.0
        occupied = p > occ_t
        free = p < free_t
        unknown = ~(occupied | free)
    grid = np.where(occupied, 1, np.where(unknown, unknown_val, 0)).astype(np.uint8)
    out = grid_from_rows(path, grid, res, (origin[0], origin[1]), "ros", image=str(img_path), mode=mode,
                         unknown_cells=int(unknown.sum()))
    return dataclasses.replace(out, unknown=np.ascontiguousarray(unknown[::-1])) if unknown.any() else out


def load_map(path: str | os.PathLike, fmt: str = "auto", *, res: float | None = None, origin=(0.0, 0.0),
             unknown_blocked: bool = True, image_threshold: float = 0.5,
             max_cells: int = MAX_CELLS_DEFAULT) -> Grid:
    path = Path(path)
    if fmt == "auto":
        fmt = detect_format(path)
    if fmt == "text":
        return load_text(path, 1.0 if res is None else res, origin, max_cells)
    if fmt == "movingai":
        return load_movingai(path, 1.0 if res is None else res, origin, max_cells)
    if fmt == "image":
        return load_image(path, res, origin, image_threshold, max_cells, unknown_blocked)
    if fmt == "ros":
        return load_ros(path, unknown_blocked, max_cells)
    raise MapError(f"unknown map format {fmt!r} (one of {', '.join(FORMATS)})", source=str(path))


# ---------------------------------------------------------------------------------------------
# the clearance field


def clearance_field(grid: Grid) -> np.ndarray:
    """Exact distance (m) from every cell centre to the nearest occupied square or the border.

    The squared distance to a square separates per axis into ``max(|d| - 1/2, 0)^2`` (in cells),
    an integer in half-cells, so a separable exact distance transform gives it
    (``kernels/field.py``; 0.15 s on a 2000x2000 map). The border is a blocked frame around the map.
    """
    from .kernels.field import square_distance_sq

    occ = np.pad((grid.occ != 0).astype(np.uint8), 1, constant_values=1)
    k = square_distance_sq(occ)[1:-1, 1:-1]
    return np.ascontiguousarray(np.sqrt(k.astype(np.float64)) * (0.5 * grid.res))

