"""The report's tables of metrics per cell: mean ± 95 % CI over the runs that have a value (a
metric is None where it does not exist, e.g. path efficiency of a failed run). By default one
table per metric plugin (every installed plugin's metrics appear without a change here); a
chosen list (``eadfa report --metrics``) in one table."""

from __future__ import annotations

import math

from ..metrics.catalogue import catalogue
from ..render.tables import text_table
from ..sweep import SweepConfig, aggregate_key, aggregated_metrics
from .cells import CellSum
from .text import MISSING, axis_value_text, short_key


def sig_text(mean: float | None, ci: float | None) -> str:
    """``mean ± CI`` with three significant digits of the mean (at most six decimals)."""
    if mean is None:
        return MISSING
    m = abs(float(mean))
    decimals = 2 if m == 0 else min(6, max(0, 2 - math.floor(math.log10(m))))
    return f"{mean:.{decimals}f} ± {ci or 0.0:.{decimals}f}"


def metric_columns(sums: list[CellSum], names: list[str]) -> list[list[str]]:
    """Each name's cell text: ``mean ± CI`` of every cell, in cell order (one list per name)."""
    return [[sig_text(*s.all_runs_metric(aggregate_key(n))) for s in sums] for n in names]


def metric_head(name: str) -> str:
    """A metric's column head: its name and unit (no unit when its plugin is not installed)."""
    info = catalogue().get(name)
    unit = info.unit if info else ""
    return f"{name} {unit}" if unit and unit != "count" else name


def _table(sums: list[CellSum], sw: SweepConfig, names: list[str]) -> list[str]:
    keys = ["scenario", "planner", *sw.grid, *sw.zip]
    cols = metric_columns(sums, names)
    body = [[axis_value_text(s.key.get(k)) for k in keys] + [str(s.n)] + [c[i] for c in cols]
            for i, s in enumerate(sums)]
    return text_table([short_key(k) for k in keys] + ["runs"] + [metric_head(n) for n in names], body)


def metrics_section(sums: list[CellSum], sw: SweepConfig, names: list[str] | None = None) -> list[str]:
    """The lines of the report's "Metrics" section."""
    lines = ["## Metrics", "", "Mean ± 95 % CI over the runs that have a value; `eadfa metrics --list` "
             "defines each metric.", ""]
    if names is not None:
        return lines + _table(sums, sw, names) + [""]
    cat = catalogue()
    groups: dict[str, list[str]] = {}
    for name in aggregated_metrics():
        if cat[name].plugin:
            groups.setdefault(cat[name].plugin, []).append(name)
    for plugin, group in groups.items():
        lines += [f"### {plugin}", ""]
        if all(s.all_runs_metric(aggregate_key(n))[0] is None for s in sums for n in group):
            lines += [f"No run of this sweep recorded the {plugin} metrics (written before they existed, "
                      "or by an eadfa without the plugin): run the sweep again to have them.", ""]
            continue
        lines += _table(sums, sw, group) + [""]
    return lines
