"""Static plots (matplotlib, Agg backend), written atomically."""

from __future__ import annotations

import numpy as np

from ..io import atomic_path

_STAGE_STYLE = [("#888888", "--", 1.2), ("#1f77b4", "-", 1.6), ("#2ca02c", "-", 1.6), ("#d62728", "-", 2.2),
                ("#9467bd", "-", 1.6), ("#ff7f0e", "-", 1.6)]


_WALL = (0.15, 0.15, 0.15)
_UNKNOWN = (0.62, 0.68, 0.80)  # blue-grey: neither seen free nor seen blocked
_LETHAL = (0.80, 0.80, 0.80)  # the robot's origin cannot be there (configuration space)


def map_image(grid, costmap=None) -> np.ndarray:
    """RGB (rows, cols, 3), row 0 at the bottom: walls dark, unknown cells blue-grey, and with a
    ``costmap`` its lethal margin light grey and its cost band shaded by the cost."""
    rgb = np.ones(grid.occ.shape + (3,))
    if costmap is not None:
        if costmap.cost is not None and costmap.cost_weight > 0:
            shade = 1.0 - 0.12 * (costmap.cost / costmap.cost_weight)
            rgb *= shade[:, :, None]
        rgb[costmap.lethal != 0] = _LETHAL
    rgb[grid.occ != 0] = _WALL
    if grid.unknown is not None:
        rgb[grid.unknown] = _UNKNOWN
    return rgb


def map_legend_handles(grid, costmap=None) -> list:
    """Legend entries for what ``map_image`` drew."""
    from matplotlib.patches import Patch

    handles = [Patch(color=_WALL, label="obstacle")]
    if grid.unknown is not None and grid.unknown.any():
        handles.append(Patch(color=_UNKNOWN, label="unknown"))
    if costmap is not None and (costmap.lethal != (grid.occ != 0)).any():
        handles.append(Patch(color=_LETHAL, label=f"within the robot's {costmap.inscribed:g} m inscribed radius"))
    return handles


def _figure(grid, costmap=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, cols = grid.shape
    aspect = rows / cols
    fig, ax = plt.subplots(figsize=(10.5, max(3.0, min(12.0, 7.5 * aspect))))
    x0, y0 = grid.origin
    # occ row 0 is the bottom: origin="lower" keeps the world frame (y up)
    ax.imshow(map_image(grid, costmap), origin="lower", interpolation="nearest",
              extent=(x0, x0 + cols * grid.res, y0, y0 + rows * grid.res))
    if max(rows, cols) <= 60:
        ax.set_xticks(np.arange(x0, x0 + cols * grid.res + 1e-9, grid.res * max(1, cols // 20)))
        ax.set_yticks(np.arange(y0, y0 + rows * grid.res + 1e-9, grid.res * max(1, rows // 20)))
        ax.grid(True, color="#dddddd", linewidth=0.4)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig, ax


def plot_plan(grid, result, path, title: str = "") -> None:
    """The map in the robot's configuration space (its lethal margin and cost band shaded) with
    every stage's path, Start and Target."""
    import matplotlib.pyplot as plt

    fig, ax = _figure(grid, result.costmap)
    for i, st in enumerate(result.stages):
        color, ls, lw = _STAGE_STYLE[i % len(_STAGE_STYLE)]
        p = st.points
        ax.plot(p[:, 0], p[:, 1], ls, color=color, lw=lw, marker="o" if len(p) < 80 else None, ms=3,
                label=f"{st.name}: {st.stats.length:.2f} m, {st.stats.transition_points} pts")
    ax.plot(*result.start, "s", color="#2ca02c", ms=9, label="Start")
    ax.plot(*result.goal, "*", color="#d62728", ms=13, label="Target")
    handles, _labels = ax.get_legend_handles_labels()
    ax.legend(handles=handles + map_legend_handles(grid, result.costmap), loc="upper left",
              bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.9)
    ax.set_title(title)
    fig.tight_layout()
    with atomic_path(path, "--plot") as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
