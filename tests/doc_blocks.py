"""The fenced code blocks of a Markdown page, for the tests that run the docs' examples as written."""

from __future__ import annotations

import re

FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def fenced_blocks(text: str, lang: str | None = None) -> list[tuple[str, str]] | list[str]:
    """(language, text) of every fenced block of ``text``, in order; with ``lang``, the texts of
    the blocks in that language only."""
    blocks = [(m.group(1), m.group(2)) for m in FENCE.finditer(text)]
    return blocks if lang is None else [b for lg, b in blocks if lg == lang]
