"""Text drawn straight into a frame's pixels, for the animation's text that changes every frame.

matplotlib lays out and rasterises a text artist glyph by glyph on every draw (a few ms for a
few lines), more than everything else in a frame. Here each character of a monospaced font is
rasterised once, by matplotlib, into a mask; a line is the masks side by side at the font's
advance, blended once over a plain background (lines are kept, as they repeat) and copied into
the RGBA buffer."""

from __future__ import annotations

import math

import numpy as np


class TextStamp:
    """Monospaced text of ``size_pt`` points at ``dpi``, drawn into RGBA uint8 buffers."""

    def __init__(self, size_pt: float, dpi: float, family: str = "DejaVu Sans Mono", weight: str = "normal"):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.height = int(math.ceil(size_pt * dpi / 72.0 * 1.45))  # a line's height in pixels
        fig = Figure(figsize=(64 / dpi, self.height / dpi), dpi=dpi)
        canvas = FigureCanvasAgg(fig)
        self._text = fig.text(1 / 64, 0.28, "", fontsize=size_pt, family=family, weight=weight, color="black")
        self._canvas = canvas
        self._text.set_text("0" * 8)
        canvas.draw()
        self.advance = self._text.get_window_extent(canvas.get_renderer()).width / 8
        self.cell = int(math.ceil(self.advance)) + 3
        self._glyphs: dict[str, np.ndarray] = {}
        self._lines: dict[str, np.ndarray] = {}
        self._patches: dict[tuple, np.ndarray] = {}

    def _glyph(self, ch: str) -> np.ndarray:
        g = self._glyphs.get(ch)
        if g is None:
            self._text.set_text(ch)
            self._canvas.draw()
            buf = np.asarray(self._canvas.buffer_rgba())
            g = (255 - buf[:, : self.cell, 0]).astype(np.float32) / 255.0  # black on white: darkness
            self._glyphs[ch] = g
        return g

    def mask(self, line: str) -> np.ndarray:
        """(height, width) coverage in 0..1 of ``line``."""
        m = self._lines.get(line)
        if m is None:
            m = np.zeros((self.height, int(math.ceil(len(line) * self.advance)) + self.cell), np.float32)
            for i, ch in enumerate(line):
                if ch == " ":
                    continue
                x = int(round(i * self.advance))
                np.maximum(m[:, x: x + self.cell], self._glyph(ch), out=m[:, x: x + self.cell])
            if len(self._lines) > 2048:
                self._lines.clear()
            self._lines[line] = m
        return m

    def width(self, line: str) -> int:
        return int(math.ceil(len(line) * self.advance))

    def patch(self, line: str, colour, background) -> np.ndarray:
        """(height, width, 3) uint8 pixels of ``line`` in ``colour`` over a plain ``background``."""
        key = (line, tuple(colour), tuple(background))
        p = self._patches.get(key)
        if p is None:
            a = self.mask(line)[:, :, None]
            p = (np.asarray(background, np.float32) * (1.0 - a) + np.asarray(colour, np.float32) * a + 0.5)
            p = p.astype(np.uint8)
            if len(self._patches) > 2048:
                self._patches.clear()
            self._patches[key] = p
        return p

    def draw(self, buf: np.ndarray, x: int, y: int, text: str, colour=(0, 0, 0), background=(255, 255, 255)) -> None:
        """Write ``text`` (lines split at newlines) into ``buf`` (rows top first) over a plain
        ``background``, its first line's top-left pixel at (x, y); what falls outside ``buf`` is
        cut off. Each line replaces the rectangle it covers."""
        h, w = buf.shape[:2]
        for i, line in enumerate(text.split("\n")):
            p = self.patch(line, colour, background)
            y0 = y + i * self.height
            y1, x1 = min(h, y0 + p.shape[0]), min(w, x + p.shape[1])
            if y1 <= max(y0, 0) or x1 <= max(x, 0):
                continue
            buf[max(y0, 0): y1, max(x, 0): x1, :3] = p[max(0, -y0): y1 - y0, max(0, -x): x1 - x]
