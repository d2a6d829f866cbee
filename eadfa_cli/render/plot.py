"""Static plots (matplotlib, Agg backend), written atomically."""

from __future__ import annotations

import numpy as np

from ..io import atomic_path

_STAGE_STYLE = [("#888888", "--", 1.2), ("#1f77b4", "-", 1.6), ("#2ca02c", "-", 1.6), ("#d62728", "-", 2.2),
                ("#9467bd", "-", 1.6), ("#ff7f0e", "-", 1.6)]


def _figure(grid, loaded=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, cols = grid.shape
    aspect = rows / cols
    fig, ax = plt.subplots(figsize=(10.5, max(3.0, min(12.0, 7.5 * aspect))))
    x0, y0 = grid.origin
    # occ row 0 is the bottom: origin="lower" keeps the world frame (y up)
    # inflated margin (blocked for the planner, free on the map) drawn lighter than obstacles
    shade = grid.occ.astype(np.float64)
    if loaded is not None and loaded is not grid:
        shade = np.where(loaded.occ != 0, 1.0, np.where(grid.occ != 0, 0.35, 0.0))
    ax.imshow(shade, cmap="gray_r", origin="lower", vmin=0, vmax=1.6, interpolation="nearest",
              extent=(x0, x0 + cols * grid.res, y0, y0 + rows * grid.res))
    if max(rows, cols) <= 60:
        ax.set_xticks(np.arange(x0, x0 + cols * grid.res + 1e-9, grid.res * max(1, cols // 20)))
        ax.set_yticks(np.arange(y0, y0 + rows * grid.res + 1e-9, grid.res * max(1, rows // 20)))
        ax.grid(True, color="#dddddd", linewidth=0.4)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig, ax


def plot_plan(grid, result, path, title: str = "", loaded=None) -> None:
    """The map (inflation margin lighter) with every stage's path, Start and Target."""
    import matplotlib.pyplot as plt

    fig, ax = _figure(grid, loaded)
    for i, st in enumerate(result.stages):
        color, ls, lw = _STAGE_STYLE[i % len(_STAGE_STYLE)]
        p = st.points
        ax.plot(p[:, 0], p[:, 1], ls, color=color, lw=lw, marker="o" if len(p) < 80 else None, ms=3,
                label=f"{st.name}: {st.stats.length:.2f} m, {st.stats.transition_points} pts")
    ax.plot(*result.start, "s", color="#2ca02c", ms=9, label="Start")
    ax.plot(*result.goal, "*", color="#d62728", ms=13, label="Target")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.9)
    ax.set_title(title)
    fig.tight_layout()
    with atomic_path(path, "--plot") as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
