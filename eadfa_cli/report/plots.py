"""Which plots a report has and what they show: a metric of every cell against one swept value,
one series per combination of the other varying keys. The drawing is ``render.report_plots``."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from ..render.report_plots import bar_plot, line_plot
from .cells import METRIC_LABEL, CellSum, cell_label, metric_with_error, varying_keys
from .text import axis_value_text, short_key


def plot_file_name(*parts: str) -> str:
    """A file-name-safe slug of the parts, lower case."""
    s = "-".join(parts).lower()
    return "".join(ch if ch.isalnum() or ch in "-_." else "-" for ch in s).strip("-")


def all_numeric(vals: list[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals)


def plots_against(out_dir: Path, sums: list[CellSum], axis: str, metrics: Iterable[str], xlabel: str,
                  series_exclude: Iterable[str] = (), categories: list[str] | None = None) -> list[tuple[str, str]]:
    """One plot per metric against the swept key ``axis``: lines when its values are numbers and
    no ``categories`` are given, else bars in the order of ``categories``. Returns (file, title)."""
    vary = varying_keys(sums, [axis, *series_exclude])
    xs = [s.key.get(axis) for s in sums]
    made = []
    for m in metrics:
        name = plot_file_name("plot", m, "vs", short_key(axis)) + ".png"
        ylabel = METRIC_LABEL.get(m, m)
        title = f"{ylabel} vs {xlabel}"
        if all_numeric(xs) and categories is None:
            series: dict[str, list] = {}
            for s in sums:
                v = metric_with_error(s, m)
                series.setdefault(cell_label(s.key, vary), [])
                if v is not None:
                    series[cell_label(s.key, vary)].append((float(s.key.get(axis)), v))
            line_plot(out_dir / name, title, xlabel, ylabel, series)
        else:
            cats = categories or list(dict.fromkeys(axis_value_text(x) for x in xs))
            bars: dict[str, list] = {}
            for s in sums:
                label = cell_label(s.key, vary)
                bars.setdefault(label, [None] * len(cats))
                cx = axis_value_text(s.key.get(axis))
                if cx in cats:
                    bars[label][cats.index(cx)] = metric_with_error(s, m)
            bar_plot(out_dir / name, title, cats, ylabel, bars)
        made.append((name, title))
    return made


def scenario_plots(out_dir: Path, sums: list[CellSum], metrics: Iterable[str]) -> list[tuple[str, str]]:
    """Bars per scenario, in the sweep's scenario order."""
    return plots_against(out_dir, sums, "scenario", metrics, "scenario",
                         categories=list(dict.fromkeys(s.key["scenario"] for s in sums)))
