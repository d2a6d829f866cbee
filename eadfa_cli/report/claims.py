"""The paper's claims and our own targets, read from the package's ``claims.toml``: one entry per
quantitative claim, with the paper's figure, the scenario, the metric, the comparison and the
test that judges it (``judge.py``)."""

from __future__ import annotations

import functools
import importlib.resources
import tomllib
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

CLAIMS_FILE = "claims.toml"

#: how a claim is judged (``judge.py``); the number of cells each test compares
TESTS = {"greater": 2, "less": 2, "decreasing": None, "increasing": None, "above": 1, "below": 1, "none": 1,
         "every": 1, "never": 1, "rate_at_least": 1, "plan_less": 0, "plan_share_above": 0,
         "plan_growth_below": 0, "not_measured": 0}
_BOUNDED = {"above", "below", "rate_at_least", "plan_share_above", "plan_growth_below"}


class Claim(BaseModel):
    """One claim of ``claims.toml`` (the file's header says what each field holds)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    id: str = Field(min_length=1)
    sweep: str
    source: Literal["paper", "ours"]
    where: str
    claim: str
    scenario: str = ""
    metric: str
    comparison: str
    paper_value: str
    test: str
    cells: list[dict[str, Any]] = Field(default_factory=list)
    bound: float | None = None
    quantities: list[str] = Field(default_factory=list)
    scenarios: list[str] = Field(default_factory=list)
    why: str = ""

    @model_validator(mode="after")
    def _shape(self):
        if self.test not in TESTS:
            raise ValueError(f"test {self.test!r} is not one of {sorted(TESTS)}")
        want = TESTS[self.test]
        if want is None and len(self.cells) < 2:
            raise ValueError(f"test {self.test!r} needs at least two cells")
        if want is not None and len(self.cells) != want:
            raise ValueError(f"test {self.test!r} compares {want} cell(s), not {len(self.cells)}")
        if (self.bound is None) == (self.test in _BOUNDED):
            raise ValueError(f"test {self.test!r} {'needs' if self.test in _BOUNDED else 'takes no'} bound")
        if self.test.startswith("plan_") and not self.quantities:
            raise ValueError(f"test {self.test!r} needs its plan quantities")
        if self.test == "plan_growth_below" and len(self.scenarios) != 2:
            raise ValueError("test 'plan_growth_below' compares two scenarios")
        if self.test == "not_measured" and not self.why:
            raise ValueError("a claim that is not measured says why")
        return self

    def selectors(self) -> list[dict[str, Any]]:
        """The cells' swept keys and values, the claim's scenario included when it names one."""
        base = {"scenario": self.scenario} if self.scenario else {}
        return [{**base, **sel} for sel in self.cells]


@functools.cache
def all_claims() -> tuple[Claim, ...]:
    """Every claim of the data file, in its order (a ValueError names a bad entry)."""
    text = importlib.resources.files(__package__).joinpath(CLAIMS_FILE).read_text(encoding="utf-8")
    out, seen = [], set()
    for i, entry in enumerate(tomllib.loads(text).get("claim", [])):
        try:
            claim = Claim.model_validate(entry)
        except ValidationError as exc:
            raise ValueError(f"{CLAIMS_FILE}: claim {i + 1} ({entry.get('id', '?')}): "
                             f"{exc.errors()[0]['msg']}") from None
        if claim.id in seen:
            raise ValueError(f"{CLAIMS_FILE}: claim id {claim.id!r} is used twice")
        seen.add(claim.id)
        out.append(claim)
    return tuple(out)


def claims_of(sweep: str) -> list[Claim]:
    """The claims the report of ``sweep`` judges, the paper's and ours ([] for any other sweep)."""
    return [c for c in all_claims() if c.sweep == sweep]
