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
INDISTINGUISHABLE, NOT_MEASURED = "indistinguishable", "not measured"
#: a verdict: the claim holds, does not hold, the runs cannot tell (the stated test finds no
#: difference at alpha = 0.05), or nothing of ours measures it
HOLDS: tuple[bool | str, ...] = (True, False, INDISTINGUISHABLE, NOT_MEASURED)
WORDS = {True: "holds", False: "does not hold", INDISTINGUISHABLE: "indistinguishable",
         NOT_MEASURED: "not measured"}


@dataclass(frozen=True)
class Verdict:
    """One claim judged on one group of cells.

    ``holds`` is True, False, ``"indistinguishable"`` or ``"not measured"`` (None is taken as
    not measured: the sweep has no cell for it), never a guess; ``reason`` says why when it is
    not True. ``source`` says whose claim it is: the paper's, or one of our own targets (such as
    the acceptance test of ea-dfa+), counted apart from the paper's."""

    claim: str
    group: str
    holds: bool | str | None
    figures: str  # our value: the figures the verdict was computed from
    paper: str = ""  # the paper's own figure for the claim
    source: Source = "paper"
    id: str = ""
    scenario: str = ""
    metric: str = ""
    comparison: str = ""
    ci: list[float] | None = None  # the 95 % interval of our value (of the difference, for two cells)
    n: int | None = None  # the runs behind our value (the smallest sample of the cells compared)
    reason: str = ""
    note: str = ""  # small samples, deterministic or identical cells
    test: str = ""
    p: float | None = None  # the test's p-value, when one ran
    where: str = ""  # where the paper says it

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ValueError(f"a verdict's source is one of {SOURCES}, not {self.source!r}")
        if self.holds is None:
            object.__setattr__(self, "holds", NOT_MEASURED)
        if not any(self.holds is h or (isinstance(h, str) and self.holds == h) for h in HOLDS):
            raise ValueError(f"a verdict holds {HOLDS}, not {self.holds!r}")

    @property
    def word(self) -> str:
        return WORDS[self.holds]

    @property
    def anchor(self) -> str:
        """The verdict's anchor in a Markdown page."""
        slug = "".join(ch if ch.isalnum() else "-" for ch in f"{self.id or self.claim}-{self.group}".lower())
        return "-".join(filter(None, slug.split("-")))

    def line(self) -> str:
        g = f" [{self.group}]" if self.group else ""
        p = f" · paper: {self.paper}" if self.paper else ""
        why = f" — **why:** {self.reason}" if self.reason and self.holds is not True else ""
        note = f" ({self.note})" if self.note else ""
        return f"- <a id=\"{self.anchor}\"></a>**{self.word}** — {self.claim}{g}: {self.figures}{p}{why}{note}"

    def as_json(self) -> dict:
        """The verdict as verdicts.json writes it."""
        out = {"id": self.id, "claim": self.claim, "source": self.source, "where": self.where,
               "scenario": self.scenario, "group": self.group, "metric": self.metric,
               "comparison": self.comparison, "paper_value": self.paper, "our_value": self.figures,
               "ci": self.ci, "n": self.n, "holds": self.holds, "test": self.test, "p": self.p}
        if self.holds is not True:
            out["reason"] = self.reason
        if self.note:
            out["note"] = self.note
        return out


def count_text(verdicts: list[Verdict]) -> str:
    counts = {h: sum(1 for v in verdicts if v.holds is h or (isinstance(h, str) and v.holds == h)) for h in HOLDS}
    return (f"{counts[True]} hold, {counts[False]} do not hold, {counts[INDISTINGUISHABLE]} indistinguishable, "
            f"{counts[NOT_MEASURED]} not measured")


def verdict_summary(verdicts: list[Verdict]) -> list[str]:
    """The headline: the paper's claims only; our own targets on a line of their own."""
    paper = [v for v in verdicts if v.source == "paper"]
    ours = [v for v in verdicts if v.source == "ours"]
    lines = []
    if paper:
        claims = len({v.id or v.claim for v in paper})
        lines.append(f"**The paper's claims** ({claims} claims, {len(paper)} verdicts): {count_text(paper)}.")
    if ours:
        lines += ["" if paper else None, f"Our own targets, not counted above ({len(ours)} verdicts): "
                                         f"{count_text(ours)}."]
    return [x for x in lines if x is not None]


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
