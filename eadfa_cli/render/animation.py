"""The animation of a run (``--gif``: GIF, or MP4 when the path ends in .mp4).

One figure is laid out once: the map with everything that does not move (walls, the global
path, the squares' tracks, Start, Target, the legend, the frames of the panels) is drawn a single
time and kept as a bitmap. Each frame restores it and draws only what changed: the robot, its
track, the squares, the candidate rollouts, the contacts so far, the close-up around the robot
(its map written straight into the pixels), and the title's time and the text box (stamped,
``stamp``); then hands the pixels to a streaming writer (``encode``). A frame shows the step as
the run decided it: its rollouts re-rolled and re-scored by ``run.Replay``."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from .formats import Written, animation_format
from .plot import STYLE, fit_ticks, map_axes, map_image, map_legend_handles, new_figure
from .run import (
    CONTACT_LABEL,
    Replay,
    contact_events,
    contact_marker,
    obstacle_discs,
    obstacle_outline,
    replan_events,
)
from .stamp import TextStamp

DPI = 100.0
MAX_LINES = 400  # candidate rollouts drawn per frame at most (evenly over the window)
TEXT_LINES = 7  # lines of the text box
VIEW_PX = 240  # the close-up's side
MIN_VIEW_M = 0.1  # the close-up is at least about this wide (m)


def frame_steps(n: int, stride: int) -> list[int]:
    """The control steps drawn: every ``stride``-th from 0, and the last one."""
    idx = list(range(0, n, stride)) or [0]
    if n and idx[-1] != n - 1:
        idx.append(n - 1)
    return idx


def _round16(px: float) -> int:
    return int(math.ceil(px / 16.0) * 16)


def layout(grid, legend_rows: int, line_px: int) -> dict:
    """Pixel boxes (left, bottom, width, height) of the panels and the frame's size (a multiple
    of 16 pixels each way, as video encoders want): the map, and beside it (below it, for a map
    less than 0.6 as high as wide) the legend, the close-up and the text box; the title runs
    along the top."""
    aspect = grid.height_m / grid.width_m
    title, ml, mb, pad = 40, 62, 48, 16
    legend_h = 17 * legend_rows + 6
    view_h = VIEW_PX + 22  # with its title
    text_h = TEXT_LINES * line_px + 6
    if aspect >= 0.6:  # a column right of the map: legend, close-up, text
        map_w = min(560.0, 560.0 / aspect)
        map_h = map_w * aspect
        col_w = 300
        column = legend_h + view_h + text_h + 2 * pad
        height = _round16(title + max(map_h + mb, column) + 10)
        width = _round16(ml + map_w + 2 * pad + col_w)
        x, top = ml + map_w + 2 * pad, height - title
        boxes = {"legend": (x, top - legend_h, col_w, legend_h),
                 "view": (x + 20, top - legend_h - pad - view_h, VIEW_PX, VIEW_PX),
                 "text": (x, top - legend_h - 2 * pad - view_h - text_h, col_w, text_h)}
    else:  # a row below the map: legend, close-up, text
        map_w = 900.0
        map_h = map_w * aspect
        row_h = max(legend_h, view_h, text_h)
        width = _round16(ml + map_w + 20)
        height = _round16(title + map_h + mb + row_h + 10)
        boxes = {"legend": (12, 10 + row_h - legend_h, 330, legend_h),
                 "view": (12 + 330 + pad, 10 + row_h - view_h, VIEW_PX, VIEW_PX),
                 "text": (12 + 330 + 2 * pad + VIEW_PX + 20, 10 + row_h - text_h, 300, text_h)}
    return {"size": (width, height), "map": (ml, height - title - map_h, map_w, map_h), **boxes}


def _axes(fig, box, size):
    w, h = size
    return fig.add_axes((box[0] / w, box[1] / h, box[2] / w, box[3] / h))


def _zoom(radius: float) -> float:
    """Half the close-up's width: ``radius`` rounded up to a power of sqrt(2) metres, so the
    scale changes in steps, not every frame."""
    return 2.0 ** (math.ceil(2.0 * math.log2(max(radius, 1e-3))) / 2.0)


def legend_handles(record: dict, grid, n_squares: int, contacts: dict) -> list:
    """The animation's legend: everything a frame may show."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle

    pt = {"ls": "none"}
    handles = [Line2D([], [], ls="--", color=STYLE["global"], label="global path"),
               Line2D([], [], color=STYLE["robot"], lw=2, label="robot's track"),
               Patch(fc=STYLE["robot"], ec="k", alpha=0.6, label="robot, line: heading"),
               Line2D([], [], color=STYLE["admissible"], marker=".", label="candidate rollout, allowed"),
               Line2D([], [], color=STYLE["inadmissible"], marker=".", label="candidate rollout, refused"),
               Line2D([], [], color=STYLE["chosen"], lw=2.4, label="chosen rollout"),
               Line2D([], [], marker="D", color=STYLE["local_goal"], **pt, label="local goal (steered to)")]
    if n_squares:
        handles += [Rectangle((0, 0), 1, 1, color=STYLE["square"], alpha=0.9, label="moving square"),
                    Line2D([], [], ls=":", color=STYLE["square"], label="moving square's track")]
    if len(record["global_paths"]) > 1:
        handles.append(Line2D([], [], ls="--", color=STYLE["replan"], label="replanned global path"))
    for kind in ("static", "dynamic"):
        if contacts[kind]:
            handles.append(Line2D([], [], **contact_marker(kind), label=CONTACT_LABEL[kind]))
    handles += [Line2D([], [], marker="s", color=STYLE["start"], **pt, label="Start"),
                Line2D([], [], marker="*", ms=11, color=STYLE["target"], **pt, label="Target"),
                Rectangle((0, 0), 1, 1, fill=False, ec="#555555", label="close-up's extent")]
    return handles + map_legend_handles(grid)


class _Frames:
    """The figure and its moving artists; ``draw(k)`` renders step k into the canvas."""

    def __init__(self, record: dict, scn, grid):
        self.record, self.grid, self.s = record, grid, record["steps"]
        self.replay = Replay(record, scn, grid)
        self.fp = self.replay.lp.footprint
        obs = record["obstacles"]
        self.obs = obs if obs.ndim == 3 else np.zeros((len(self.s["t"]), 0, 2))
        self.sizes = np.asarray(record["obstacle_sizes"], float)
        self.discs = obstacle_discs(record)
        self.replans = replan_events(record)
        self.contacts = {k: contact_events(record, k) for k in ("static", "dynamic")}
        self.small, self.mono, self.big = TextStamp(8, DPI), TextStamp(9, DPI), TextStamp(12, DPI, weight="bold")
        handles = legend_handles(record, grid, self.obs.shape[1], self.contacts)
        box = layout(grid, len(handles), self.mono.height)
        self.size = w, h = box["size"]
        fig = self.fig = new_figure(w / DPI, h / DPI, DPI, layout=None)
        ax = self.ax = _axes(fig, box["map"], self.size)
        map_axes(ax, grid)
        gp = record["global_paths"][0]
        ax.plot(gp[:, 0], gp[:, 1], "--", color=STYLE["global"], lw=1.2)
        for j in range(self.obs.shape[1]):
            ax.plot(self.obs[:, j, 0], self.obs[:, j, 1], ":", color=STYLE["square"], lw=0.8, alpha=0.6)
        ax.plot(*record["config"]["goal"], "*", color=STYLE["target"], ms=12)
        ax.plot(*record["config"]["start"], "s", color=STYLE["start"], ms=7)
        fit_ticks(fig, ax, grid)
        vax = self.vax = _axes(fig, box["view"], self.size)
        vax.set_xticks([])
        vax.set_yticks([])
        vax.set_title("close-up: every candidate rollout", fontsize=9)
        lax = _axes(fig, box["legend"], self.size)
        lax.axis("off")
        lax.legend(handles=handles, loc="upper left", fontsize=8, frameon=False, borderaxespad=0.0)
        self.main, self.view = self._artists(ax, True), self._artists(vax, False)
        self.view_box = ax.add_patch(_rect(fill=False, ec="#555555", lw=0.8))
        # the close-up's map, written straight into its pixels: the map's colours, top row first,
        # and a last column for "outside the map"
        rgb = (map_image(grid) * 255 + 0.5).astype(np.uint8)
        rgba = np.concatenate([np.dstack([rgb, np.full(rgb.shape[:2], 255, np.uint8)]),
                               np.full((rgb.shape[0], 1, 4), (230, 230, 230, 255), np.uint8)], axis=1)
        self.map_px = np.ascontiguousarray(rgba).view(np.uint32)[..., 0]  # one uint32 a cell
        vb, tb = box["view"], box["text"]
        self.scale_at = (int(vb[0] + 4), int(h - vb[1] - 4 - self.small.height))
        self.text_at = (int(tb[0]), int(h - tb[1] - tb[3]) + 3)
        self.title_head = f"{record['scenario']} — {record['planner']} — t ="
        fig.canvas.draw()
        self.background = fig.canvas.copy_from_bbox(fig.bbox)
        self.base = np.asarray(fig.canvas.buffer_rgba()).copy()  # what every frame starts from
        vbox = vax.get_window_extent()  # display pixels, y up; inside the frame line
        self.view_px = (int(round(h - vbox.y1)) + 1, int(round(h - vbox.y0)) - 1,
                        int(round(vbox.x0)) + 1, int(round(vbox.x1)) - 1)

    def _artists(self, ax, main: bool) -> dict:
        """The moving artists of one axes, in drawing order: on the map the robot is filled and
        of its rollouts only the chosen one shows; in the close-up the robot is an outline, so
        every rollout inside it shows, and each rollout's end is a dot (seen even when the
        rollout has no length)."""
        from matplotlib.collections import PolyCollection
        from matplotlib.patches import Circle, Polygon

        a = {"animated": True}
        robot = {"fc": STYLE["robot"] if main else "none", "ec": "k" if main else STYLE["robot"],
                 "alpha": 0.6 if main else 1.0, "lw": 1.0 if main else 2.0, **a}
        fp = self.fp
        return {
            "replan": ax.plot([], [], "--", color=STYLE["replan"], lw=1.2, **a)[0],
            "trail": ax.plot([], [], "-", color=STYLE["robot"], lw=1.8, **a)[0],
            "squares": ax.add_collection(PolyCollection([], fc=STYLE["square"], ec="none", alpha=0.9, **a)),
            "robot": ax.add_patch(Circle((0, 0), fp.circumscribed, **robot) if fp.is_disc else
                                  Polygon(fp.vertices, closed=True, **robot)),
            "head": ax.plot([], [], "-", color="k", lw=1.5, **a)[0],
            **{f"contact_{k}": ax.plot([], [], **contact_marker(k), **a)[0] for k in ("static", "dynamic")},
            # each a single path (rollouts apart at NaNs): one stroke, not one per rollout
            **{f"fan_{kind}": None if main else ax.plot([], [], "-", color=STYLE[kind], lw=1.1, alpha=alpha, **a)[0]
               for kind, alpha in (("inadmissible", 0.8), ("admissible", 1.0))},
            **{f"ends_{kind}": None if main else ax.plot([], [], "o", color=STYLE[kind], ms=2.5, mew=0, **a)[0]
               for kind in ("inadmissible", "admissible")},
            "chosen": ax.plot([], [], "-", color=STYLE["chosen"], lw=2.0 if main else 3.0, **a)[0],
            "goal": ax.plot([], [], "D", color=STYLE["local_goal"], ms=5, **a)[0],
        }

    def _close_up_map(self, buf: np.ndarray, x: float, y: float, half: float) -> None:
        """The map around (x, y), ``half`` metres each way, written into the close-up's pixels
        (nearest cell; outside the map light grey)."""
        i0, i1, j0, j1 = self.view_px
        g = self.grid
        rows, cols = g.shape
        xs = x - half + (np.arange(j1 - j0) + 0.5) * (2.0 * half / (j1 - j0))
        ys = y + half - (np.arange(i1 - i0) + 0.5) * (2.0 * half / (i1 - i0))
        c = np.floor((xs - g.origin[0]) / g.res).astype(np.int64)
        r = np.floor((ys - g.origin[1]) / g.res).astype(np.int64)
        c[(c < 0) | (c >= cols)] = cols  # the "outside" column
        r_out = (r < 0) | (r >= rows)
        block = self.map_px[np.clip(r, 0, rows - 1)][:, c]
        block[r_out] = self.map_px[0, cols]
        buf.view(np.uint32)[i0:i1, j0:j1, 0] = block

    def _place(self, arts: dict, k: int, x, y, th, traj, allowed, chosen, t) -> list:
        """Move ``arts`` to step k; returns those with something to draw, in drawing order."""
        s = self.s
        empty = {key for key, art in arts.items() if art is None}
        paths = self.record["global_paths"]
        n_rep = sum(1 for ev in self.replans if ev["t"] <= t)
        if n_rep:
            p = paths[min(n_rep, len(paths) - 1)]
            arts["replan"].set_data(p[:, 0], p[:, 1])
        else:
            empty.add("replan")
        arts["trail"].set_data(s["x"][: k + 1], s["y"][: k + 1])
        if len(self.sizes):
            arts["squares"].set_verts([obstacle_outline(self.obs[k, j, 0], self.obs[k, j, 1], self.sizes[j],
                                                        j < len(self.discs) and self.discs[j])
                                       for j in range(len(self.sizes))])
        else:
            empty.add("squares")
        if self.fp.is_disc:
            arts["robot"].center = (x, y)
        else:
            c, sn = math.cos(th), math.sin(th)
            v = self.fp.vertices
            arts["robot"].set_xy(np.column_stack([x + v[:, 0] * c - v[:, 1] * sn, y + v[:, 0] * sn + v[:, 1] * c]))
        r = self.fp.circumscribed
        arts["head"].set_data([x, x + r * math.cos(th)], [y, y + r * math.sin(th)])
        if arts["fan_admissible"] is not None:
            show = np.unique(np.linspace(0, len(traj) - 1, min(len(traj), MAX_LINES)).astype(int)) if len(traj) else []
            for kind, pick in (("inadmissible", ~allowed[show]), ("admissible", allowed[show])):
                # through every 3rd pose and the last: the arcs stay within a pixel
                poses = np.unique(np.r_[np.arange(0, traj.shape[1], 3), traj.shape[1] - 1]) if len(traj) else []
                lines = traj[np.asarray(show)[pick]][:, poses, :2] if len(traj) else np.zeros((0, 1, 2))
                if not len(lines):
                    empty |= {f"fan_{kind}", f"ends_{kind}"}
                    continue
                gaps = np.concatenate([lines, np.full((len(lines), 1, 2), np.nan)], axis=1).reshape(-1, 2)
                arts[f"fan_{kind}"].set_data(gaps[:, 0], gaps[:, 1])
                arts[f"ends_{kind}"].set_data(lines[:, -1, 0], lines[:, -1, 1])
        if 0 <= chosen < len(traj):
            arts["chosen"].set_data(traj[chosen, :, 0], traj[chosen, :, 1])
        else:
            empty.add("chosen")
        arts["goal"].set_data([s["goal_x"][k]], [s["goal_y"][k]])
        for kind in ("static", "dynamic"):
            evs = [e for e in self.contacts[kind] if e["t"] <= t]
            arts[f"contact_{kind}"].set_data([e["x"] for e in evs], [e["y"] for e in evs])
            if not evs:
                empty.add(f"contact_{kind}")
        return [art for key, art in arts.items() if key not in empty]

    def draw(self, k: int) -> np.ndarray:
        """Render step k; returns the canvas's RGBA pixels (a view, valid until the next draw)."""
        s = self.s
        t = float(s["t"][k])
        x, y, th = float(s["x"][k]), float(s["y"][k]), float(s["theta"][k])
        _dec, ex, traj = self.replay.explain(k)
        allowed = np.asarray(ex.admissible, dtype=bool)
        drawn = [self._place(arts, k, x, y, th, traj, allowed, ex.chosen, t) for arts in (self.main, self.view)]
        # the close-up is sized to the rollouts, however short (at a standstill the robot's
        # outline may lie beyond it), at a scale that changes in steps
        pts = traj[:, :, :2].reshape(-1, 2) if len(traj) else np.array([[x, y]])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        cx, cy = (lo + hi) / 2
        half = _zoom(0.55 * max(float(np.max(hi - lo)), MIN_VIEW_M))
        self.vax.set_xlim(cx - half, cx + half)
        self.vax.set_ylim(cy - half, cy + half)
        self.view_box.set_bounds(cx - half, cy - half, 2 * half, 2 * half)
        canvas = self.fig.canvas
        canvas.restore_region(self.background)
        buf = np.asarray(canvas.buffer_rgba())
        self._close_up_map(buf, cx, cy, half)
        for arts, ax in zip(drawn, (self.ax, self.vax)):
            for art in arts:
                ax.draw_artist(art)
        self.ax.draw_artist(self.view_box)
        n_c = {kind: sum(1 for e in self.contacts[kind] if e["t"] <= t) for kind in ("static", "dynamic")}
        title = f"{self.title_head} {t:.1f} s"
        self.big.draw(buf, (self.size[0] - self.big.width(title)) // 2, 10, title)
        self.small.draw(buf, *self.scale_at, f"{2 * half:.3g} m across")
        self.mono.draw(buf, *self.text_at, (
            f"t    {t:7.1f} s\nv    {s['v'][k]:7.2f} m/s\nω    {math.degrees(s['w'][k]):7.0f} °/s\n"
            f"β    {s['beta'][k]:7.3f}   safety weight\nρ    {s['rho'][k]:7.2f}   occupancy\n"
            f"rollouts allowed {int(allowed.sum())} of {len(allowed)}\n"
            f"contacts so far  {n_c['static']} wall, {n_c['dynamic']} square"))
        return buf


def _rect(**kw):
    from matplotlib.patches import Rectangle

    return Rectangle((0, 0), 1, 1, animated=True, **kw)


class _Progress:
    """A rich progress bar on stderr (a terminal) that appears once the export has taken a second."""

    def __init__(self, total: int, enabled: bool, label: str):
        self.total, self.enabled, self.label = total, enabled, label
        self.done, self.bar, self.task = 0, None, None

    def __enter__(self):
        self.t0 = time.perf_counter()
        return self

    def advance(self) -> None:
        self.done += 1
        if self.bar is None and self.enabled and time.perf_counter() - self.t0 > 1.0:
            from rich.console import Console
            from rich.progress import Progress

            console = Console(stderr=True)
            self.enabled = console.is_terminal  # no bar into a log file or a pipe
            if self.enabled:
                self.bar = Progress(console=console, transient=True)
                self.bar.start()
                self.task = self.bar.add_task(self.label, total=self.total, completed=self.done)
        elif self.bar is not None:
            self.bar.update(self.task, completed=self.done)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()


def write_animation(record: dict, scn, grid, path, stride: int = 5, fps: float = 10.0, progress: bool = True,
                    option: str = "--gif") -> Written:
    """Write the run's animation to ``path`` (GIF, or MP4 for a .mp4 path), one frame every
    ``stride`` control steps and the last, ``fps`` frames a second; atomically (an interrupted
    export leaves nothing). ``progress``: a progress bar on stderr when it takes over a second."""
    from .. import interrupts
    from ..io import atomic_path
    from .encode import GifStream, Mp4Stream, palette_from

    fmt = animation_format(path, option)
    steps = frame_steps(len(record["steps"]["t"]), stride)
    frames = _Frames(record, scn, grid)
    if fmt == "gif":  # one palette, from a few frames across the run
        picks = sorted({steps[0], steps[len(steps) // 3], steps[2 * len(steps) // 3], steps[-1]})
        palette = palette_from([frames.draw(k)[::2, ::2, :3].copy() for k in picks])
    with atomic_path(path, option) as tmp:
        sink = (GifStream(tmp, frames.size, fps, palette, frames.base) if fmt == "gif" else
                Mp4Stream(tmp, frames.size, fps))
        with sink, _Progress(len(steps), progress, f"writing {Path(path).name}") as bar:
            for k in steps:
                interrupts.check()  # a Ctrl-C lost in matplotlib's finalisers stops the export here
                sink.add(frames.draw(k))
                bar.advance()
    return Written(Path(path), fmt, len(steps))
