"""The sweep report's plots (matplotlib, Agg backend): a metric with error bars against one swept
value, as lines (numeric values) or grouped bars (categories). Written atomically in the format
the file's extension names; legends sit beside the axes, never over the data."""

from __future__ import annotations

import math
from pathlib import Path

from .formats import Written, save_figure
from .plot import new_figure

# a point or bar: (value, error below, error above)
Bar = tuple[float, float, float]
OPTION = "report plot"


def _legend(ax) -> None:
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.9)


def line_plot(path: Path, title: str, xlabel: str, ylabel: str, series: dict[str, list[tuple[float, Bar]]]) -> Written:
    """Write :func:`line_figure` to ``path`` in the format its extension names."""
    return save_figure(line_figure(title, xlabel, ylabel, series), path, OPTION, dpi=100)


def line_figure(title: str, xlabel: str, ylabel: str, series: dict[str, list[tuple[float, Bar]]]):
    """One line with error bars per series label ("" for a single unnamed series), over x."""
    fig = new_figure(7.0, 4.2)
    ax = fig.add_subplot()
    for label, pts in series.items():
        pts = sorted(pts)
        if not pts:
            continue
        xs = [p[0] for p in pts]
        ys = [p[1][0] for p in pts]
        err = [[p[1][1] for p in pts], [p[1][2] for p in pts]]
        ax.errorbar(xs, ys, yerr=err, marker="o", capsize=4, label=label or "all")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if (len(series) > 1 or any(series)) and ax.get_legend_handles_labels()[0]:
        _legend(ax)
    return fig


def _nice_floor(x: float, span: float) -> float:
    """``x`` rounded down to a round number at the scale of ``span``."""
    step = 10.0 ** math.floor(math.log10(span)) if span > 0 else 1.0
    return math.floor(x / step) * step


def bar_floor(bars: list[Bar]) -> float:
    """Where a bar chart's value axis starts: 0, unless every bar and error bar lies above 0
    and their spread is less than half the tallest (bars from 0 would then look alike): then a
    round number a little below the lowest error bar."""
    lows = [v - lo for v, lo, _ in bars]
    highs = [v + hi for v, _, hi in bars]
    if not bars or min(lows) <= 0:
        return 0.0
    lo, hi = min(lows), max(highs)
    if hi - lo >= 0.5 * hi:
        return 0.0
    span = max(hi - lo, 1e-12 * hi)
    return max(0.0, _nice_floor(lo - 0.25 * span, span))


def bar_plot(path: Path, title: str, categories: list[str], ylabel: str,
             series: dict[str, list[Bar | None]]) -> Written:
    """Write :func:`bar_figure` to ``path`` in the format its extension names."""
    return save_figure(bar_figure(title, categories, ylabel, series), path, OPTION, dpi=100)


def bar_figure(title: str, categories: list[str], ylabel: str, series: dict[str, list[Bar | None]]):
    """Grouped bars with error bars: per series label one bar per category (None: no bar). The
    value axis starts above 0 when bars from 0 would hide their differences (``bar_floor``),
    and the chart says so."""
    fig = new_figure(max(6.0, 1.2 * len(categories) * max(1, len(series)) ** 0.5 + 2), 4.2)
    ax = fig.add_subplot()
    width = 0.8 / max(1, len(series))
    every = [v for vals in series.values() for v in vals if v is not None]
    floor = bar_floor(every)
    for i, (label, vals) in enumerate(series.items()):
        xs, ys, lo, hi = [], [], [], []
        for j, v in enumerate(vals):
            if v is None:
                continue
            xs.append(j - 0.4 + width * (i + 0.5))
            ys.append(v[0] - floor)
            lo.append(v[1])
            hi.append(v[2])
        ax.bar(xs, ys, width=width, bottom=floor, yerr=[lo, hi], capsize=3, label=label or "all")
    many = len(categories) > 3
    ax.set_xticks(range(len(categories)))
    ax.set_xticklabels(categories, rotation=20 if many else 0, ha="right" if many else "center", fontsize=8)
    ax.set_ylabel(ylabel if floor == 0 else f"{ylabel}\n(axis starts at {floor:g}, not 0)")
    ax.set_title(title)
    ax.grid(alpha=0.3, axis="y")
    if floor > 0:
        top = max(v[0] + v[2] for v in every)
        ax.set_ylim(floor, top + 0.08 * (top - floor))
    if series and ax.get_legend_handles_labels()[0]:
        _legend(ax)
    return fig
