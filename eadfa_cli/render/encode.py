"""Frame writers for animations: a streaming GIF writer and an MP4 writer (imageio's ffmpeg
plugin). Frames arrive one at a time as RGB arrays of one size; nothing keeps more than the
previous frame, so a long run at stride 1 needs no more memory than a short one.

The GIF writer maps every frame onto one palette of 255 colours, chosen once from sample frames
(``palette_from``), through a 32 768-entry lookup table (5 bits a channel), and writes each
frame as the rectangle that changed since the previous one, its unchanged pixels transparent
(index 255), over the previous frame (GIF disposal 1): a small, fast frame when little moves. Pillow's encoder compresses each rectangle (``GifImagePlugin.getdata``); the file's
header, loop block and trailer are written here (GIF89a)."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

_BITS = 5  # per channel in the lookup table
TRANSPARENT = 255  # the palette index of "as in the previous frame"
_SHIFT = 8 - _BITS


def _packed(rgba: np.ndarray) -> np.ndarray:
    """An (h, w, 4) uint8 image as (h, w) uint32, one a pixel (r in the low byte)."""
    return np.ascontiguousarray(rgba).view(np.uint32)[..., 0]


def _key32(v: np.ndarray) -> np.ndarray:
    """Lookup-table indices of RGBA pixels packed as uint32 (``_packed``)."""
    if not np.little_endian:
        v = v.byteswap()
    return (((v & 0xF8) << 7) | ((v & 0xF800) >> 6) | ((v & 0xF80000) >> 19)).astype(np.uint16)


def _cube_key(rgb: np.ndarray) -> np.ndarray:
    """The lookup-table index of each pixel of an (h, w, 3 or 4) uint8 image: r, g, b truncated to
    5 bits each (r highest)."""
    if rgb.shape[-1] == 4:
        return _key32(_packed(rgb))
    r = (rgb[..., 0] >> _SHIFT).astype(np.uint16)
    g = (rgb[..., 1] >> _SHIFT).astype(np.uint16)
    b = (rgb[..., 2] >> _SHIFT).astype(np.uint16)
    return (r << (2 * _BITS)) | (g << _BITS) | b


def _cells() -> np.ndarray:
    """(32768, 3) uint8: the centre colour of every 5-bit-per-channel cell, in key order."""
    levels = ((np.arange(1 << _BITS) << _SHIFT) + (1 << (_SHIFT - 1))).astype(np.uint8)
    return np.stack(np.meshgrid(levels, levels, levels, indexing="ij"), axis=-1).reshape(-1, 3)


class Palette:
    """Up to 255 RGB colours and, for each 5-bit-per-channel colour cell, the nearest of them;
    the colours listed first map to themselves whatever shares their cell. Index 255 is never a
    colour (``TRANSPARENT``)."""

    def __init__(self, colours: np.ndarray):
        from PIL import Image

        colours = np.asarray(colours, dtype=np.uint8).reshape(-1, 3)[:TRANSPARENT]
        n = len(colours)
        self.colours = np.zeros((256, 3), np.uint8)
        self.colours[:n] = colours
        pal = Image.new("P", (1, 1))
        pal.putpalette(self.colours[:n].tobytes())
        cells = Image.fromarray(_cells().reshape(1, -1, 3))
        self.lut = np.asarray(cells.quantize(palette=pal, dither=Image.Dither.NONE), np.uint8).reshape(-1).copy()
        keys = _cube_key(colours)
        self.lut[keys[::-1]] = np.arange(n, dtype=np.uint8)[::-1]

    def indices(self, rgb: np.ndarray) -> np.ndarray:
        """(h, w) palette indices of an (h, w, 3 or 4) uint8 image."""
        return self.lut[_cube_key(rgb)]


def palette_from(samples: list[np.ndarray]) -> Palette:
    """A palette for frames like ``samples`` (RGB uint8 arrays): the colours that cover most
    pixels kept exactly (background, walls, grid lines), the rest by Pillow's median cut."""
    from PIL import Image

    stack = np.concatenate([np.ascontiguousarray(s[..., :3]) for s in samples], axis=0)
    flat = stack.reshape(-1, 3)
    packed = (flat[:, 0].astype(np.uint32) << 16) | (flat[:, 1].astype(np.uint32) << 8) | flat[:, 2]
    values, counts = np.unique(packed, return_counts=True)
    order = np.argsort(counts)[::-1][:48]
    order = order[counts[order] > len(flat) // 5000]
    v = values[order]
    exact = np.stack([(v >> 16) & 255, (v >> 8) & 255, v & 255], axis=1).astype(np.uint8)
    img = Image.fromarray(stack).quantize(colors=TRANSPARENT - len(exact), method=Image.Quantize.MEDIANCUT)
    cut = np.asarray(img.getpalette()[: 3 * (TRANSPARENT - len(exact))], np.uint8).reshape(-1, 3)
    return Palette(np.concatenate([exact, cut]))


class GifStream:
    """Write an animated GIF frame by frame to ``path`` (looping forever, ``fps`` frames a
    second) from RGBA uint8 frames. ``base``: a frame most pixels of every frame keep (the
    animation's static background); its palette indices are computed once and only the pixels
    that differ from it are looked up again."""

    def __init__(self, path: Path, size: tuple[int, int], fps: float, palette: Palette,
                 base: np.ndarray | None = None):
        self.width, self.height = size
        self.palette = palette
        self.duration_ms = 1000.0 / fps
        self.base = None if base is None else _packed(base).copy()
        self.base_idx = None if base is None else palette.indices(base)
        self.prev: np.ndarray | None = None  # the previous frame's palette indices
        self.frames = 0
        self.fh = open(path, "wb")  # noqa: SIM115 (closed in __exit__)

    def __enter__(self):
        self.fh.write(b"GIF89a" + struct.pack("<HHBBB", self.width, self.height, 0xF7, 0, 0))
        self.fh.write(self.palette.colours.tobytes())
        self.fh.write(b"!\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")  # loop forever
        return self

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is None:
                self.fh.write(b";")
        finally:
            self.fh.close()

    def indices(self, rgba: np.ndarray) -> np.ndarray:
        """The frame's palette indices (h, w)."""
        if self.base is None:
            return self.palette.indices(rgba)
        packed = _packed(rgba)
        moved = packed != self.base
        idx = self.base_idx.copy()
        idx[moved] = self.palette.lut[_key32(packed[moved])]
        return idx

    def add(self, rgba: np.ndarray) -> None:
        """Append a frame (h, w, 4) uint8: the rectangle that changed since the previous frame."""
        from PIL import GifImagePlugin, Image

        if rgba.shape != (self.height, self.width, 4):
            raise ValueError(f"frame of shape {rgba.shape} in a {self.width}x{self.height} RGBA GIF")
        idx = self.indices(rgba)
        extra = {}
        if self.prev is None:
            y0, y1, x0, x1 = 0, self.height, 0, self.width
            out = idx
        else:
            changed = idx != self.prev
            rows = np.flatnonzero(changed.any(axis=1))
            if len(rows) == 0:  # nothing moved: one unchanged pixel keeps the frame (and its time)
                y0, y1, x0, x1 = 0, 1, 0, 1
            else:
                cols = np.flatnonzero(changed[rows[0]: rows[-1] + 1].any(axis=0))
                y0, y1, x0, x1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
            out = np.where(changed, idx, np.uint8(TRANSPARENT))
            extra["transparency"] = TRANSPARENT
        self.prev = idx
        crop = np.ascontiguousarray(out[y0:y1, x0:x1])
        im = Image.frombuffer("P", (crop.shape[1], crop.shape[0]), crop.tobytes(), "raw", "P", 0, 1)
        for chunk in GifImagePlugin.getdata(im, offset=(int(x0), int(y0)), duration=self.duration_ms, disposal=1,
                                            **extra):
            self.fh.write(chunk)
        self.frames += 1


class Mp4Stream:
    """Write an H.264 MP4 frame by frame through imageio's ffmpeg plugin (``imageio-ffmpeg``)."""

    def __init__(self, path: Path, size: tuple[int, int], fps: float):
        self.path, self.size, self.fps = path, size, fps
        self.frames = 0
        self.writer = None

    def __enter__(self):
        import imageio.v2 as iio2

        # frame sizes are multiples of 16 (the caller's), so ffmpeg never rescales them
        self.writer = iio2.get_writer(self.path, format="FFMPEG", mode="I", fps=self.fps, codec="libx264",
                                      pixelformat="yuv420p", macro_block_size=16, ffmpeg_log_level="error")
        return self

    def __exit__(self, exc_type, exc, tb):
        try:
            self.writer.close()
        except Exception:  # ffmpeg gone too (Ctrl-C reaches it as well): the first error stands
            if exc_type is None:
                raise

    def add(self, rgb: np.ndarray) -> None:
        self.writer.append_data(np.ascontiguousarray(rgb[..., :3]))
        self.frames += 1
