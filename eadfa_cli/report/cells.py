"""A sweep's cells as the report reads them: aggregates over all runs and over reached runs, contact
and outcome counts, and the matching and grouping of cells by their swept keys."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from ..stats import mean_ci95, wilson_interval
from ..sweep import SweepConfig, aggregate, cells
from .text import axis_value_text, short_key

SAFETY_FORM = "local_planner.safety_form"

# the aggregate row's keys that are not swept keys
# record keys that say nothing of what a run did: its identity, seed and wall times
_NOT_THE_RUN = {"run_id", "cell_id", "seed", "config_hash", "version", "compute_s", "step_ms"}
_ROW_COUNTS = {"n", "success_rate", "clean_success_rate", "errors", "outcomes"}


def contacts_of(rec: dict) -> int:
    """A run's contact events, static + dynamic."""
    c = rec.get("collisions") or {}
    return int(c.get("static") or 0) + int(c.get("dynamic") or 0)


@dataclass
class CellSum:
    """One cell: the aggregate rows (all runs; reached runs only) plus contact and outcome counts."""

    key: dict[str, Any]
    row: dict[str, Any]
    reached_row: dict[str, Any] | None
    records: list[dict] = field(default_factory=list)

    @property
    def n(self) -> int:
        return int(self.row["n"])

    @property
    def ok(self) -> list[dict]:
        """The runs that did not end in an error."""
        return [r for r in self.records if not r.get("error")]

    @property
    def reached(self) -> int:
        return sum(1 for r in self.records if r.get("reached"))

    @property
    def clean(self) -> int:
        """Runs that reached with 0 contacts."""
        return round(self.row["clean_success_rate"] * self.n)

    def contacts(self) -> list[int]:
        return [contacts_of(r) for r in self.ok]

    @property
    def contacts_total(self) -> int:
        return sum(self.contacts())

    @property
    def runs_with_contact(self) -> int:
        return sum(1 for c in self.contacts() if c > 0)

    @property
    def closest(self) -> float | None:
        """The smallest gap (m) any run of the cell came to an obstacle."""
        gaps = [float(r["min_gap"]) for r in self.ok if r.get("min_gap") is not None]
        return min(gaps) if gaps else None

    def kind_total(self, kind: str) -> int:
        """Contact events of one kind (``static`` or ``dynamic``) over the cell's runs."""
        return sum(int((r.get("collisions") or {}).get(kind) or 0) for r in self.ok)

    @property
    def outcomes(self) -> dict[str, int]:
        return dict(self.row.get("outcomes") or {})

    def reached_metric(self, name: str) -> tuple[float | None, float | None]:
        """(mean, 95 % CI half-width) of a metric over the reached runs."""
        if not self.reached_row:
            return None, None
        return self.reached_row.get(f"{name}_mean"), self.reached_row.get(f"{name}_ci95")

    def all_runs_metric(self, name: str) -> tuple[float | None, float | None]:
        """(mean, 95 % CI half-width) of a metric over all runs."""
        return self.row.get(f"{name}_mean"), self.row.get(f"{name}_ci95")

    def hashes(self) -> list[str]:
        return sorted({str(r["config_hash"]) for r in self.records if r.get("config_hash")})

    def signature(self, rec: dict) -> str:
        """What a run did, without its seed, its wall times or the cell's own keys: two runs
        with one signature are the same run."""
        return json.dumps({k: v for k, v in rec.items() if k not in _NOT_THE_RUN and k not in self.key},
                          sort_keys=True)

    @property
    def deterministic(self) -> bool:
        """Every seed of the cell gave the same run (the jitter does not reach its planner): the
        cell is one run, whatever its count of seeds."""
        ok = self.ok
        return len(ok) > 1 and len({self.signature(r) for r in ok}) == 1

    @property
    def samples(self) -> list[dict]:
        """The cell's distinct runs as a sample: its one run when deterministic, else every run."""
        return self.ok[:1] if self.deterministic else self.ok

    def identical_to(self, other: CellSum) -> bool:
        """The two cells are the same runs, seed by seed."""
        a = {r["seed"]: self.signature(r) for r in self.ok}
        b = {r["seed"]: other.signature(r) for r in other.ok}
        return bool(a) and a == b

    def runs_text(self) -> str:
        """The run count, and ``(1 distinct)`` for a deterministic cell."""
        return f"{self.n} (1 distinct)" if self.deterministic else str(self.n)


def row_key(row: dict) -> str:
    """An aggregate row's swept keys as a canonical string (matches rows of two aggregations)."""
    return json.dumps({k: v for k, v in row.items() if k not in _ROW_COUNTS and not _is_statistic(k)},
                      sort_keys=True)


def _is_statistic(k: str) -> bool:
    return k.endswith(("_mean", "_std", "_ci95"))


def summarise_cells(records: list[dict], sw: SweepConfig) -> list[CellSum]:
    """The cells of ``sw`` that have runs, in the sweep's cell order."""
    rows = {row_key(r): r for r in aggregate(records, sw)}
    reached_rows = {row_key(r): r for r in aggregate([r for r in records if r.get("reached")], sw)}
    by_cell: dict[str, list[dict]] = {}
    for r in records:
        by_cell.setdefault(r["cell_id"], []).append(r)
    out = []
    for c in cells(sw):
        k = json.dumps(c.key, sort_keys=True)
        if k in rows:
            out.append(CellSum(c.key, rows[k], reached_rows.get(k),
                               sorted(by_cell.get(c.cell_id, []), key=lambda r: r["seed"])))
    return out


METRIC_LABEL = {
    "success": "success rate (reached)",
    "clean_success": "clean success rate (reached, 0 contacts)",
    "contacts": "contacts per run (static + dynamic)",
    "travel_time": "travel time of reached runs [s]",
    "length": "path length of reached runs [m]",
    "avg_speed": "average speed [m/s]",
    "min_gap": "mean of the runs' minimum gaps [m]",
}


def metric_with_error(s: CellSum, name: str) -> tuple[float, float, float] | None:
    """(value, error below, error above) of a plotted metric, or None: rates with their Wilson
    interval, means with their 95 % CI; travel time and length over reached runs only."""
    if name in ("success", "clean_success"):
        k = s.reached if name == "success" else s.clean
        p = k / s.n if s.n else 0.0
        lo, hi = wilson_interval(k, s.n)
        return p, max(0.0, p - lo), max(0.0, hi - p)
    if name == "contacts":
        m, ci = mean_ci95([float(c) for c in s.contacts()])
    elif name in ("travel_time", "length"):
        m, ci = s.reached_metric(name)
    else:
        m, ci = s.all_runs_metric(name)
    if m is None:
        return None
    ci = float(ci or 0.0)
    # counts, lengths, times and speeds are never negative: clip the lower bar at 0 (small n, wide CIs)
    below = ci if name == "min_gap" else min(ci, max(0.0, float(m)))
    return float(m), below, ci


def values_equal(a: Any, b: Any) -> bool:
    """Swept values compare as numbers when both are (1 == 1.0), else exactly."""
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) \
            and not isinstance(b, bool):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    return a == b


def find_cell(sums: list[CellSum], key: str, value: Any) -> CellSum | None:
    """The first cell whose swept ``key`` equals ``value``."""
    for s in sums:
        if key in s.key and values_equal(s.key[key], value):
            return s
    return None


def varying_keys(sums: list[CellSum], exclude: Iterable[str] = ()) -> list[str]:
    """The swept keys that take more than one value over ``sums``, in first-seen order."""
    ex = set(exclude)
    keys: list[str] = []
    for s in sums:
        for k in s.key:
            if k not in ex and k not in keys:
                keys.append(k)
    return [k for k in keys if len({json.dumps(s.key.get(k), sort_keys=True) for s in sums}) > 1]


def cell_label(key: dict[str, Any], keys: list[str]) -> str:
    return ", ".join(f"{short_key(k)}={axis_value_text(key.get(k))}" for k in keys)


def group_cells(sums: list[CellSum], exclude: Iterable[str], sw: SweepConfig) -> list[tuple[str, list[CellSum]]]:
    """Partition the cells by every varying key except ``exclude``; label each part. A single
    part is labelled by its safety form, the one setting that changes what every claim means."""
    vary = varying_keys(sums, list(exclude))
    out: dict[str, list[CellSum]] = {}
    for s in sums:
        out.setdefault(cell_label(s.key, vary), []).append(s)
    if len(out) == 1 and "" in out:
        form = sw.base.get(SAFETY_FORM)
        if form is None and all(SAFETY_FORM in s.key for s in sums):
            form = sums[0].key[SAFETY_FORM]
        return [(f"safety_form={form}" if form else "default safety form", out[""])]
    return list(out.items())
