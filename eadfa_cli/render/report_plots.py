"""The sweep report's plots (matplotlib, Agg backend): a metric with error bars against one swept
value, as lines (numeric values) or grouped bars (categories). Written atomically as PNG."""

from __future__ import annotations

from pathlib import Path

from ..io import atomic_path

# a point or bar: (value, error below, error above)
Bar = tuple[float, float, float]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    with atomic_path(path, "plot") as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    _pyplot().close(fig)


def line_plot(path: Path, title: str, xlabel: str, ylabel: str, series: dict[str, list[tuple[float, Bar]]]) -> None:
    """One line with error bars per series label ("" for a single unnamed series), over x."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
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
        ax.legend(fontsize=8)
    _save(fig, path)


def bar_plot(path: Path, title: str, categories: list[str], ylabel: str,
             series: dict[str, list[Bar | None]]) -> None:
    """Grouped bars with error bars: per series label one bar per category (None: no bar)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(max(6.0, 1.2 * len(categories) * max(1, len(series)) ** 0.5 + 2), 4.2))
    width = 0.8 / max(1, len(series))
    for i, (label, vals) in enumerate(series.items()):
        xs, ys, lo, hi = [], [], [], []
        for j, v in enumerate(vals):
            if v is None:
                continue
            xs.append(j - 0.4 + width * (i + 0.5))
            ys.append(v[0])
            lo.append(v[1])
            hi.append(v[2])
        ax.bar(xs, ys, width=width, yerr=[lo, hi], capsize=3, label=label or "all")
    many = len(categories) > 3
    ax.set_xticks(range(len(categories)))
    ax.set_xticklabels(categories, rotation=20 if many else 0, ha="right" if many else "center", fontsize=8)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3, axis="y")
    if series and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    _save(fig, path)
