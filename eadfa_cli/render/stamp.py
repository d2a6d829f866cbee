"""Text drawn straight into a frame's pixels, for the animation's text that changes every frame.

matplotlib lays out and rasterises a text artist glyph by glyph on every draw (a few ms for a
few lines), more than everything else in a frame. Here each character of a monospaced font is
rasterised once, by matplotlib, into a cell one advance wide (rounded to whole pixels), blended
once over a plain background in the text's colour; a line is its characters' cells side by side
(kept, as lines repeat), copied into the RGBA buffer."""

from __future__ import annotations

import math

import numpy as np


class TextStamp:
    """Monospaced text of ``size_pt`` points at ``dpi``, written into RGBA uint8 buffers."""

    def __init__(self, size_pt: float, dpi: float, family: str = "DejaVu Sans Mono", weight: str = "normal"):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.height = int(math.ceil(size_pt * dpi / 72.0 * 1.45))  # a line's height in pixels
        fig = Figure(figsize=(64 / dpi, self.height / dpi), dpi=dpi)
        self._canvas = FigureCanvasAgg(fig)
        self._text = fig.text(0.0, 0.28, "0" * 8, fontsize=size_pt, family=family, weight=weight, color="black")
        self._canvas.draw()
        self.advance = max(1, round(self._text.get_window_extent(self._canvas.get_renderer()).width / 8))
        self._cells: dict[tuple, np.ndarray] = {}
        self._lines: dict[tuple, np.ndarray] = {}

    def _cell(self, ch: str, colour: tuple, background: tuple) -> np.ndarray:
        """(height, advance, 3) uint8: ``ch`` in ``colour`` over ``background``."""
        key = (ch, colour, background)
        cell = self._cells.get(key)
        if cell is None:
            self._text.set_text(ch)
            self._canvas.draw()
            buf = np.asarray(self._canvas.buffer_rgba())
            a = (255 - buf[:, : self.advance, 0, None]).astype(np.float32) / 255.0  # black on white: coverage
            cell = (np.asarray(background, np.float32) * (1 - a) + np.asarray(colour, np.float32) * a + 0.5)
            cell = cell.astype(np.uint8)
            self._cells[key] = cell
        return cell

    def line(self, text: str, colour=(0, 0, 0), background=(255, 255, 255)) -> np.ndarray:
        """(height, advance * len(text), 3) uint8 pixels of one line of ``text``."""
        key = (text, tuple(colour), tuple(background))
        px = self._lines.get(key)
        if px is None:
            cells = [self._cell(ch, key[1], key[2]) for ch in text]
            px = np.concatenate(cells, axis=1) if cells else np.zeros((self.height, 0, 3), np.uint8)
            if len(self._lines) > 2048:
                self._lines.clear()
            self._lines[key] = px
        return px

    def width(self, text: str) -> int:
        return self.advance * len(text)

    def draw(self, buf: np.ndarray, x: int, y: int, text: str, colour=(0, 0, 0), background=(255, 255, 255)) -> None:
        """Write ``text`` (lines split at newlines) into ``buf`` (rows top first) over a plain
        ``background``, its first line's top-left pixel at (x, y); what falls outside ``buf`` is
        cut off. Each line replaces the rectangle it covers."""
        h, w = buf.shape[:2]
        for i, line in enumerate(text.split("\n")):
            p = self.line(line, colour, background)
            y0 = y + i * self.height
            y1, x1 = min(h, y0 + p.shape[0]), min(w, x + p.shape[1])
            if y1 <= max(y0, 0) or x1 <= max(x, 0):
                continue
            buf[max(y0, 0): y1, max(x, 0): x1, :3] = p[max(0, -y0): y1 - y0, max(0, -x): x1 - x]
