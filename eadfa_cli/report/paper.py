"""The paper's own numbers, read from the package's ``paper.toml`` when a report is written."""

from __future__ import annotations

import functools
import importlib.resources
import tomllib
from typing import Any

PAPER_FILE = "paper.toml"


@functools.cache
def _paper() -> dict[str, Any]:
    text = importlib.resources.files(__package__).joinpath(PAPER_FILE).read_text(encoding="utf-8")
    return tomllib.loads(text)


def paper_rows(sweep: str) -> dict[str, dict[str, Any]]:
    """The paper's table rows for a bundled sweep, in the file's order ({} for any other sweep)."""
    return dict(_paper().get(sweep, {}).get("rows", {}))

