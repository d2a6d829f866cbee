"""Verdicts on claims, and the registry of the report sections that make them.

A bundled paper sweep has one section writer, registered under the sweep's name with
``@sweep_section(name)``; the writer sets the paper's table beside ours and returns a
:class:`Verdict` per claim, computed from the runs. A sweep with no registered section gets the
generic report (cells table and plots) and no verdicts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from ..sweep import SweepConfig
from .cells import CellSum

Source = Literal["paper", "ours"]
SOURCES: tuple[Source, ...] = ("paper", "ours")


@dataclass(frozen=True)
class Verdict:
    """One claim checked against one group of cells.

    ``holds`` is None when the claim could not be evaluated (the sweep has no cell for it), never
    a guess. ``source`` says whose claim it is: the paper's, or one of our own targets (such as the
    acceptance test of ea-dfa+), which are counted apart from the paper's."""

    claim: str
    group: str
    holds: bool | None
    figures: str  # the figures the verdict was computed from
    paper: str = ""  # the paper's own figure for the claim
    source: Source = "paper"

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ValueError(f"a verdict's source is one of {SOURCES}, not {self.source!r}")

    @property
    def word(self) -> str:
        return {True: "holds", False: "does not hold", None: "not evaluated"}[self.holds]

    def line(self) -> str:
        g = f" [{self.group}]" if self.group else ""
        p = f" · paper: {self.paper}" if self.paper else ""
        return f"- **{self.word}** — {self.claim}{g}: {self.figures}{p}"


def count_text(verdicts: list[Verdict]) -> str:
    held = sum(1 for v in verdicts if v.holds is True)
    failed = sum(1 for v in verdicts if v.holds is False)
    unknown = sum(1 for v in verdicts if v.holds is None)
    return f"{held} hold, {failed} do not hold, {unknown} not evaluated"


def verdict_summary(verdicts: list[Verdict]) -> list[str]:
    """The count line over all verdicts and, when the report checks our own targets too, the
    count per source, so the paper's claims can be read apart from ours."""
    lines = [count_text(verdicts) + "."]
    present = [src for src in SOURCES if any(v.source == src for v in verdicts)]
    if len(present) > 1:
        names = {"paper": "Of the paper's claims", "ours": "of our own targets"}
        lines += ["", "; ".join(f"{names[src]}: {count_text([v for v in verdicts if v.source == src])}"
                                for src in present) + "."]
    return lines


@dataclass
class Section:
    """What a section writer adds to the report: Markdown lines, verdicts and plots (file, title)."""

    lines: list[str] = field(default_factory=list)
    verdicts: list[Verdict] = field(default_factory=list)
    plots: list[tuple[str, str]] = field(default_factory=list)


SectionWriter = Callable[[list[CellSum], SweepConfig, Path], Section]

SECTIONS: dict[str, SectionWriter] = {}


def sweep_section(sweep_name: str) -> Callable[[SectionWriter], SectionWriter]:
    """Register the decorated function as the report section of the sweep named ``sweep_name``."""

    def register(writer: SectionWriter) -> SectionWriter:
        if sweep_name in SECTIONS:
            raise ValueError(f"a report section for sweep {sweep_name!r} is already registered")
        SECTIONS[sweep_name] = writer
        return writer

    return register
