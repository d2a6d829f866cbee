"""What the pictures show, beyond "a file was written": the run plot's legend, labels and ticks,
the animation's frames (count, size, title, close-up, text box beside the map), the report's bar
charts, and every output format by its magic bytes (issue 16)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from eadfa_cli.errors import InputFileError
from eadfa_cli.render import animation as anim
from eadfa_cli.render.formats import PLOT_FORMATS, animation_format, plot_format

MAGIC = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-", "jpeg": b"\xff\xd8\xff"}


def _is_format(data: bytes, fmt: str) -> bool:
    if fmt == "svg":
        return data.lstrip().startswith(b"<?xml") and b"<svg" in data[:2000]
    return data.startswith(MAGIC[fmt])


@pytest.fixture(scope="module")
def run20():
    """A paper-20x20-s1 run record (arrays) with its scenario and map."""
    from eadfa_cli.results import run_record, with_arrays
    from eadfa_cli.sim import simulate
    from eadfa_cli.world import load_world

    scn, _raw, grid = load_world("paper-20x20-s1")
    return with_arrays(run_record(simulate(scn, grid), scn, grid.source)), scn, grid


def _labels(legend) -> list[str]:
    return [t.get_text() for t in legend.get_texts()]


def _no_overlap(labels, renderer, axis: int) -> bool:
    boxes = sorted((lab.get_window_extent(renderer) for lab in labels if lab.get_visible() and lab.get_text()),
                   key=lambda b: b.x0 if axis == 0 else b.y0)
    ends = [(b.x0, b.x1) if axis == 0 else (b.y0, b.y1) for b in boxes]
    return len(ends) >= 3 and all(a[1] <= b[0] for a, b in zip(ends, ends[1:]))


# -- formats by extension ------------------------------------------------------------------------


def test_plot_extensions_name_their_format_and_others_are_refused():
    assert {e: plot_format(f"a{e}") for e in (".png", ".svg", ".pdf", ".jpg", ".jpeg", ".JPG")} == {
        ".png": "png", ".svg": "svg", ".pdf": "pdf", ".jpg": "jpeg", ".jpeg": "jpeg", ".JPG": "jpeg"}
    for bad in ("a.bmp", "a.gif", "a", "a.png.tmp"):
        with pytest.raises(InputFileError) as e:
            plot_format(bad, "--plot")
        msg = str(e.value)
        assert "\n" not in msg and "--plot" in msg and ".png, .svg, .pdf, .jpg or .jpeg" in msg
    assert animation_format("run.GIF") == "gif"
    with pytest.raises(InputFileError, match=r"--gif has extension '\.webm': write an animation as \.gif or \.mp4"):
        animation_format("run.webm", "--gif")


def test_mp4_without_the_ffmpeg_plugin_is_refused_before_anything_runs(monkeypatch, cli, tmp_path):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails as when not installed
    with pytest.raises(InputFileError, match=r"--gif: writing MP4 needs the imageio-ffmpeg package"):
        animation_format("run.mp4", "--gif")
    code, out, err = cli("simulate", "paper-20x20-s1", "--gif", str(tmp_path / "run.mp4"), "--plot",
                         str(tmp_path / "run.png"))
    assert code == 2 and out == ""
    assert err.strip().count("\n") == 0 and "imageio-ffmpeg" in err and "--gif" in err
    assert list(tmp_path.iterdir()) == []


def test_plan_plot_jpg_is_a_jpeg(cli, tmp_path):
    out = tmp_path / "plan.jpg"
    code, _, err = cli("plan", "paper-20x20-s1", "--plot", str(out))
    assert code == 0, err
    assert _is_format(out.read_bytes(), "jpeg") and list(tmp_path.iterdir()) == [out]


def test_every_picture_extension_writes_its_format(tmp_path):
    from eadfa_cli.render.formats import save_figure
    from eadfa_cli.render.plot import new_figure

    for ext, fmt in PLOT_FORMATS.items():
        fig = new_figure(2.0, 1.5)
        fig.add_subplot().plot([0, 1], [1, 0])
        written = save_figure(fig, tmp_path / f"p{ext.upper()}", "--plot", dpi=50)
        assert written.format == fmt and _is_format(written.path.read_bytes(), fmt), ext
    assert len(list(tmp_path.iterdir())) == len(PLOT_FORMATS)


def test_unknown_plot_extension_is_refused_and_nothing_is_written(cli, tmp_path):
    code, out, err = cli("simulate", "paper-20x20-s1", "--plot", str(tmp_path / "run.bmp"), "--gif",
                         str(tmp_path / "run.gif"))
    assert code == 2 and out == ""
    assert "--plot has extension '.bmp'" in err and ".png, .svg, .pdf, .jpg or .jpeg" in err
    assert list(tmp_path.iterdir()) == []


# -- the run plot --------------------------------------------------------------------------------


def test_run_plot_legend_has_one_replan_entry_and_the_squares_tracks_and_contacts(run20):
    from eadfa_cli.render.run import run_figure

    rec, _scn, grid = run20
    s = rec["steps"]
    steps = np.linspace(5, len(s["t"]) - 5, 36).astype(int)
    rec = {**rec, "global_paths": [rec["global_paths"][0]] + [rec["global_paths"][0][::-1].copy() for _ in steps],
           "events": [{"t": float(s["t"][i]), "kind": "replan", "reason": "deadlock", "x": float(s["x"][i]),
                       "y": float(s["y"][i])} for i in steps]
           + [{"t": 10.0, "kind": "static", "x": 3.0, "y": 3.0, "v": 0.2, "gap": -0.01}] * 2
           + [{"t": 20.0, "kind": "dynamic", "x": 7.0, "y": 12.0, "v": 0.1, "gap": -0.02}]}
    fig = run_figure(rec, grid)
    map_ax, speed_ax = fig.axes[:2]
    labels = _labels(map_ax.get_legend())
    assert [lab for lab in labels if "replan" in lab] == ["36 replans: new global path from \u25c6"]
    assert {"moving square, at the end", "moving square's track", "contact with a wall (2)",
            "contact with a moving square (1)", "Start", "Target", "obstacle"} <= set(labels)
    assert labels[0] == "global path" and labels[1].startswith("robot: ")
    assert _labels(speed_ax.get_legend()) == ["robot's speed", "replan", "contact with a wall",
                                              "contact with a moving square"]
    assert len(labels) < 15  # one entry per kind of thing, not per replan


def test_run_plot_ticks_do_not_collide_and_the_speed_panel_is_whole(run20):
    from eadfa_cli.render.run import run_figure

    rec, _scn, grid = run20
    fig = run_figure(rec, grid)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    map_ax, speed_ax = fig.axes[:2]
    assert _no_overlap(map_ax.get_xticklabels(), r, 0) and _no_overlap(map_ax.get_yticklabels(), r, 1)
    assert map_ax.get_xlabel() == "x (m)" and map_ax.get_ylabel() == "y (m)"
    assert speed_ax.get_xlabel() == "t (s)" and speed_ax.get_ylabel() == "v (m/s)"
    for label in (speed_ax.xaxis.label, speed_ax.yaxis.label, map_ax.title):
        box = label.get_window_extent(r)
        assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1 and fig.bbox.y0 <= box.y0 and box.y1 <= fig.bbox.y1


def test_plan_plot_ticks_of_a_28_m_corridor_do_not_collide():
    from eadfa_cli.global_planner import plan
    from eadfa_cli.render.plot import plan_figure
    from eadfa_cli.world import load_world

    scn, _raw, grid = load_world("paper-corridor")
    result = plan(grid, scn.start, scn.goal, scn.global_planner, scn.robot, map_cfg=scn.map)
    fig = plan_figure(grid, result, "corridor")
    fig.canvas.draw()
    ax = fig.axes[0]
    assert _no_overlap(ax.get_xticklabels(), fig.canvas.get_renderer(), 0)
    ticks = [t for t in ax.get_xticks() if 0 <= t <= grid.width_m]
    assert ticks == pytest.approx(np.arange(0, 29, 2))  # every 2 m: 15 labels over 28 m


# -- the animation -------------------------------------------------------------------------------


def _boxes_apart(a, b) -> bool:
    return a[0] + a[2] <= b[0] or b[0] + b[2] <= a[0] or a[1] + a[3] <= b[1] or b[1] + b[3] <= a[1]


@pytest.mark.parametrize("rows,cols", [(30, 30), (11, 28), (120, 240), (60, 20)])
def test_animation_panels_lie_beside_the_map_inside_the_frame(rows, cols):
    from eadfa_cli.types import Grid

    box = anim.layout(Grid(np.zeros((rows, cols), np.uint8)), legend_rows=16, line_px=16)
    w, h = box["size"]
    assert w % 16 == 0 and h % 16 == 0
    for name in ("map", "legend", "view", "text"):
        x, y, bw, bh = box[name]
        assert 0 <= x and 0 <= y and x + bw <= w and y + bh <= h, name
    for name in ("legend", "view", "text"):
        assert _boxes_apart(box["map"], box[name]), name
    assert box["map"][2] / box["map"][3] == pytest.approx(cols / rows)
    assert box["text"][3] >= anim.TEXT_LINES * 16


def test_gif_frames_are_the_drawn_frames_with_title_close_up_and_text(run20, tmp_path):
    import imageio.v3 as iio

    rec, scn, grid = run20
    gif = tmp_path / "run.gif"
    written = anim.write_animation(rec, scn, grid, gif, stride=80, progress=False)
    steps = anim.frame_steps(len(rec["steps"]["t"]), 80)
    frames = iio.imread(gif, index=None)
    assert written.frames == len(steps) == frames.shape[0] and written.format == "gif"
    ref = anim._Frames(rec, scn, grid)
    assert frames.shape[1:] == (ref.size[1], ref.size[0], 3)
    drawn = [ref.draw(k)[:, :, :3].astype(int) for k in steps]
    for got, want in zip(frames, drawn):  # one palette, changed rectangles: the same pictures
        assert np.abs(got.astype(int) - want).mean() < 1.0
    title = frames[:, :36].astype(int)
    assert (title.min(axis=3) < 80).sum(axis=(1, 2)).min() > 50  # dark title text in every frame
    assert np.any(title[0] != title[-1])  # its time changes
    x, y = ref.text_at
    text = frames[:, y: y + anim.TEXT_LINES * ref.mono.height, x: x + 300].astype(int)
    assert (text.min(axis=3) < 80).sum(axis=(1, 2)).min() > 200  # seven lines of figures in each frame


def test_close_up_shows_the_rollouts_when_the_robot_stands(run20):
    rec, scn, grid = run20
    frames = anim._Frames(rec, scn, grid)
    assert rec["steps"]["v"][0] > 0 and frames.replay.explain(0)[1].v.max() <= 0.1  # the start: v from 0
    i0, i1, j0, j1 = frames.view_px
    for k in (0, len(rec["steps"]["t"]) // 2):
        view = frames.draw(k)[i0:i1, j0:j1, :3].astype(int)
        green = (view[..., 1] - view[..., 0] > 60) & (view[..., 1] - view[..., 2] > 60)
        assert green.sum() > 40, k  # allowed rollouts, drawn at a scale where they show


def test_animation_legend_names_what_frames_show(run20):
    rec, _scn, grid = run20
    labels = [h.get_label() for h in anim.legend_handles(rec, grid, 1, {"static": [], "dynamic": [{}]})]
    assert {"global path", "robot's track", "candidate rollout, allowed", "candidate rollout, refused",
            "chosen rollout", "local goal (steered to)", "moving square", "moving square's track",
            "contact with a moving square", "Target", "close-up's extent", "obstacle"} <= set(labels)
    assert "contact with a wall" not in labels and "replanned global path" not in labels


def test_progress_bar_appears_on_stderr_only_after_a_second(monkeypatch):
    import rich.console

    clock = iter([0.0, 0.4, 0.9, 1.2, 1.5])
    monkeypatch.setattr(anim.time, "perf_counter", lambda: next(clock))
    monkeypatch.setattr(rich.console.Console, "is_terminal", property(lambda self: True))
    with anim._Progress(10, True, "writing x.gif") as bar:
        bar.advance()
        bar.advance()
        assert bar.bar is None
        bar.advance()
        assert bar.bar is not None and bar.bar.console.stderr
        assert bar.bar.tasks[0].completed == 3
        bar.advance()
        assert bar.bar.tasks[0].completed == 4
    with anim._Progress(10, False, "x") as quiet:
        quiet.advance()
        assert quiet.bar is None


def test_no_progress_bar_when_stderr_is_not_a_terminal(monkeypatch):
    clock = iter([0.0, 5.0, 6.0])
    monkeypatch.setattr(anim.time, "perf_counter", lambda: next(clock))
    with anim._Progress(10, True, "writing x.gif") as bar:  # pytest captures stderr: not a terminal
        bar.advance()
        bar.advance()
        assert bar.bar is None


def test_mp4_has_every_frame_at_the_frame_size(run20, tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v3 as iio

    rec, scn, grid = run20
    out = tmp_path / "run.mp4"
    written = anim.write_animation(rec, scn, grid, out, stride=120, fps=5, progress=False)
    frames = iio.imread(out, plugin="FFMPEG", index=None)
    assert frames.shape[0] == written.frames == len(anim.frame_steps(len(rec["steps"]["t"]), 120))
    assert written.format == "mp4" and list(tmp_path.iterdir()) == [out]


# -- the report's plots --------------------------------------------------------------------------


def test_bar_axis_starts_above_zero_only_when_zero_hides_the_differences():
    from eadfa_cli.render.report_plots import bar_floor

    speeds = [(0.404, 0.010, 0.010), (0.369, 0.004, 0.004)]  # lows 0.394, 0.365; highs 0.414, 0.373
    assert bar_floor(speeds) == pytest.approx(0.35)  # 0.365 - 0.25 * 0.049 = 0.353, down to 0.01
    assert bar_floor([(0.0, 0.0, 0.0), (2.1, 0.5, 0.5)]) == 0.0  # a count from 0
    assert bar_floor([(1.0, 0.56, 0.0), (0.9, 0.3, 0.1)]) == 0.0  # spread over half the height
    assert bar_floor([(20.5, 0.2, 0.2), (21.5, 0.2, 0.2)]) == pytest.approx(19.0)  # 20.3 - 0.35, to 1


def test_bar_chart_of_close_speeds_is_truncated_labelled_and_its_legend_clear_of_the_bars(tmp_path):
    from eadfa_cli.render.report_plots import bar_figure, bar_plot

    series = {"rho_mode=trajectory-end": [(0.404, 0.01, 0.01), (0.405, 0.004, 0.004)],
              "rho_mode=per-candidate": [(0.404, 0.01, 0.01), (0.369, 0.004, 0.004)]}
    fig = bar_figure("average speed vs strategy", ["fixed", "adaptive-3"], "average speed [m/s]", series)
    fig.canvas.draw()
    ax = fig.axes[0]
    assert ax.get_ylim()[0] == pytest.approx(0.35)
    assert "axis starts at 0.35, not 0" in ax.get_ylabel()
    legend = ax.get_legend().get_window_extent(fig.canvas.get_renderer())
    assert legend.x0 >= ax.get_window_extent(fig.canvas.get_renderer()).x1  # beside the axes
    assert _labels(ax.get_legend()) == list(series)
    for ext, fmt in ((".svg", "svg"), (".pdf", "pdf")):
        w = bar_plot(tmp_path / f"bars{ext}", "t", ["a", "b"], "y", series)
        assert w.format == fmt and _is_format(w.path.read_bytes(), fmt)
