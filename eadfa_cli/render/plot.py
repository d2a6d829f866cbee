"""Static plots (matplotlib, Agg backend), written atomically in the format the file's extension
names (``formats``). The colours and markers every picture of a run shares are :data:`STYLE`."""

from __future__ import annotations

import math

import numpy as np

from .formats import Written, save_figure

_STAGE_STYLE = [("#888888", "--", 1.2), ("#1f77b4", "-", 1.6), ("#2ca02c", "-", 1.6), ("#d62728", "-", 2.2),
                ("#9467bd", "-", 1.6), ("#ff7f0e", "-", 1.6)]

#: one colour per thing drawn, in the run plot, the animation and the docs (docs/pictures.md)
STYLE = {
    "global": "#d62728",  # the global path the run started with (dashed)
    "replan": "#8c564b",  # the global paths of replans (dashed)
    "robot": "#1f77b4",  # the robot's track, its footprint and the speed curve
    "square": "#ff7f0e",  # moving squares (filled) and their tracks (dotted)
    "admissible": "#2ca02c",  # candidate rollouts the rules allow
    "inadmissible": "#a0a0a0",  # candidate rollouts the rules refuse
    "chosen": "#9467bd",  # the rollout the planner chose
    "local_goal": "#17becf",  # the point on the global path the local planner steers to
    "contact_static": "#d62728",  # contact with a wall (filled X, white edge)
    "contact_dynamic": "#000000",  # contact with a moving square (filled X, white edge)
    "start": "#2ca02c",
    "target": "#d62728",
}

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


def tick_step(span_m: float, length_px: float, res: float, label_px: float) -> float:
    """A tick spacing in metres for an axis ``span_m`` long drawn ``length_px`` pixels long: the
    smallest of 1, 2, 5 x 10^k (at least one cell when cells are 1 m or more) that leaves
    ``label_px`` pixels per label, so labels never run into each other."""
    most = max(1, int(length_px // label_px))
    raw = span_m / most
    base = 10.0 ** math.floor(math.log10(raw)) if raw > 0 else 1.0
    for m in (1.0, 2.0, 5.0, 10.0):
        step = m * base
        if step >= raw - 1e-12 and (res < 1.0 or step >= res):
            return step
    return 10.0 * base


def map_axes(ax, grid, costmap=None) -> None:
    """Draw the map into ``ax`` (world frame, y up), with a line at every cell border for maps of
    at most 60 cells a side; :func:`fit_ticks` labels the axes once the layout is known."""
    from matplotlib.collections import LineCollection

    rows, cols = grid.shape
    x0, y0 = grid.origin
    w, h = cols * grid.res, rows * grid.res
    # occ row 0 is the bottom: origin="lower" keeps the world frame (y up)
    ax.imshow(map_image(grid, costmap), origin="lower", interpolation="nearest", extent=(x0, x0 + w, y0, y0 + h))
    ax.set_xlim(x0, x0 + w)
    ax.set_ylim(y0, y0 + h)
    if max(rows, cols) <= 60:  # cell borders: one collection, not a tick per cell
        xs, ys = x0 + grid.res * np.arange(cols + 1), y0 + grid.res * np.arange(rows + 1)
        lines = [((x, y0), (x, y0 + h)) for x in xs] + [((x0, y), (x0 + w, y)) for y in ys]
        ax.add_collection(LineCollection(lines, colors="#dddddd", linewidths=0.4, zorder=1.5))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def label_px(lo: float, hi: float, step: float, font_px: float) -> float:
    """Pixels a tick label of an axis from ``lo`` to ``hi`` needs, with room either side."""
    decimals = max(0, -math.floor(math.log10(step) + 1e-9)) if step < 1 else 0
    chars = max(len(f"{v:.{decimals}f}") for v in (lo, hi))
    return 0.62 * font_px * chars + 1.2 * font_px


def fit_ticks(fig, ax, grid) -> None:
    """Major ticks on both axes at a spacing whose labels fit the axes' size in pixels (the
    figure's layout is run once, without rendering, to know it)."""
    from matplotlib.ticker import MultipleLocator

    fig.draw_without_rendering()
    box = ax.get_window_extent()
    font_px = ax.xaxis.get_ticklabels()[0].get_fontsize() * fig.dpi / 72.0 if ax.xaxis.get_ticklabels() else 14.0
    x0, y0 = grid.origin
    x1, y1 = x0 + grid.width_m, y0 + grid.height_m
    sx = tick_step(x1 - x0, box.width, grid.res, label_px(x0, x1, 1.0, font_px))
    sx = tick_step(x1 - x0, box.width, grid.res, label_px(x0, x1, sx, font_px))
    sy = tick_step(y1 - y0, box.height, grid.res, 1.8 * font_px)
    ax.xaxis.set_major_locator(MultipleLocator(sx))
    ax.yaxis.set_major_locator(MultipleLocator(sy))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)


def new_figure(width_in: float, height_in: float, dpi: float = 100.0, layout: str | None = "constrained"):
    """A matplotlib figure on the Agg canvas (no pyplot, no global state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=dpi, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def map_figure(grid, costmap=None, panel_in: float = 0.0, dpi: float = 100.0):
    """A figure sized to the map's aspect with the map in its first axes and, with ``panel_in``
    inches, a second axes below it: (figure, map axes, panel axes or None)."""
    rows, cols = grid.shape
    map_in = max(3.0, min(12.0, 7.5 * rows / cols))
    fig = new_figure(10.5, map_in + panel_in, dpi)
    if panel_in > 0:
        ax, panel = fig.subplots(2, 1, height_ratios=[map_in, panel_in])
    else:
        ax, panel = fig.add_subplot(), None
    map_axes(ax, grid, costmap)
    return fig, ax, panel


def plot_plan(grid, result, path, title: str = "") -> Written:
    """Write :func:`plan_figure` to ``path`` in the format its extension names."""
    return save_figure(plan_figure(grid, result, title), path, "--plot", dpi=110)


def plan_figure(grid, result, title: str = ""):
    """The map in the robot's configuration space (its lethal margin and cost band shaded) with
    every stage's path, Start and Target."""
    fig, ax, _ = map_figure(grid, result.costmap, dpi=110)
    for i, st in enumerate(result.stages):
        color, ls, lw = _STAGE_STYLE[i % len(_STAGE_STYLE)]
        p = st.points
        ax.plot(p[:, 0], p[:, 1], ls, color=color, lw=lw, marker="o" if len(p) < 80 else None, ms=3,
                label=f"{st.name}: {st.stats.length:.2f} m, {st.stats.transition_points} pts")
    ax.plot(*result.start, "s", color=STYLE["start"], ms=9, label="Start")
    ax.plot(*result.goal, "*", color=STYLE["target"], ms=13, label="Target")
    handles, _labels = ax.get_legend_handles_labels()
    ax.legend(handles=handles + map_legend_handles(grid, result.costmap), loc="upper left",
              bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.9)
    ax.set_title(title)
    fit_ticks(fig, ax, grid)
    return fig
