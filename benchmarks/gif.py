"""Benchmark 7: animation export (issue 16). Frames per second of ``render.animation`` for a
paper-30x30-s2 run, against a reference measured in the same run: the export as it was before,
kept here only as the reference (one figure redrawn whole every frame, ``fig.canvas.draw()``,
every frame held in memory and written by imageio at the end). Also the whole command
``eadfa simulate paper-30x30-s2 --gif out.gif`` against the same command without ``--gif``."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .common import ROOT, Table, Timing

SCENARIO = "paper-30x30-s2"


def _run():
    from eadfa_cli.results import run_record, with_arrays
    from eadfa_cli.sim import simulate
    from eadfa_cli.world import load_world

    scn, _raw, grid = load_world(SCENARIO)
    return with_arrays(run_record(simulate(scn, grid), scn, grid.source)), scn, grid


def reference_gif(record: dict, scn, grid, path, stride: int) -> int:
    """The export before issue 16, for timing only: the same figure redrawn whole for every frame
    (map, path, trail, robot, squares, up to 120 candidate rollouts, a text box), all frames kept,
    then one imageio write. Returns the number of frames."""
    import imageio.v3 as iio
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon, Rectangle

    from eadfa_cli.local_planner import LocalPlanner
    from eadfa_cli.render.animation import frame_steps
    from eadfa_cli.render.plot import map_image
    from eadfa_cli.render.run import recorded_obstacles, step_state

    s = record["steps"]
    rows, cols = grid.shape
    fig, ax = plt.subplots(figsize=(10.5, max(3.0, min(12.0, 7.5 * rows / cols))))
    x0, y0 = grid.origin
    ax.imshow(map_image(grid), origin="lower", interpolation="nearest",
              extent=(x0, x0 + cols * grid.res, y0, y0 + rows * grid.res))
    if max(rows, cols) <= 60:
        ax.set_xticks(np.arange(x0, x0 + cols * grid.res + 1e-9, grid.res * max(1, cols // 20)))
        ax.set_yticks(np.arange(y0, y0 + rows * grid.res + 1e-9, grid.res * max(1, rows // 20)))
        ax.grid(True, color="#dddddd", linewidth=0.4)
    fig.set_size_inches(7.5, 7.5 * rows / cols + 0.6)
    gp = record["global_paths"][0]
    ax.plot(gp[:, 0], gp[:, 1], "--", color="#d62728", lw=1.2)
    ax.plot(*scn.goal, "*", color="#d62728", ms=12)
    trail, = ax.plot([], [], "-", color="#1f77b4", lw=1.8)
    cand_lines = [ax.plot([], [], "-", color="#2ca02c", lw=0.5, alpha=0.5)[0] for _ in range(120)]
    chosen_line, = ax.plot([], [], "-", color="#9467bd", lw=1.5)
    lp = LocalPlanner(scn.local_planner, scn.robot, grid)
    fp = lp.footprint
    reach = fp.circumscribed
    robot = (Circle((0, 0), reach, fc="#1f77b4", ec="k", alpha=0.6) if fp.is_disc else
             Polygon(fp.vertices, closed=True, fc="#1f77b4", ec="k", alpha=0.6))
    ax.add_patch(robot)
    head, = ax.plot([], [], "-", color="k", lw=1.5)
    sizes = record["obstacle_sizes"]
    patches = [ax.add_patch(Rectangle((0, 0), sz, sz, color="#ff7f0e", alpha=0.9)) for sz in sizes]
    ax.set_xlim(x0, x0 + grid.width_m)
    ax.set_ylim(y0, y0 + grid.height_m)
    text = ax.text(0.01, 0.99, "", transform=ax.transAxes, va="top", fontsize=9,
                   bbox={"fc": "white", "alpha": 0.8, "lw": 0})
    fig.tight_layout()
    moving = recorded_obstacles(record, scn)
    obs = record["obstacles"]
    frames = []
    try:
        for k in frame_steps(len(s["t"]), stride):
            x, y, th, v, _w = step_state(record, k)
            trail.set_data(s["x"][: k + 1], s["y"][: k + 1])
            if fp.is_disc:
                robot.center = (x, y)
            else:
                c, sn = math.cos(th), math.sin(th)
                robot.set_xy(np.column_stack([x + fp.vertices[:, 0] * c - fp.vertices[:, 1] * sn,
                                              y + fp.vertices[:, 0] * sn + fp.vertices[:, 1] * c]))
            head.set_data([x, x + reach * math.cos(th)], [y, y + reach * math.sin(th)])
            for j, p in enumerate(patches):
                p.set_xy((obs[k, j, 0] - sizes[j] / 2, obs[k, j, 1] - sizes[j] / 2))
            traj = lp.rollouts(step_state(record, k), moving.states(float(s["t"][k])), want_traj=True)[1]
            shown = traj[:: max(1, -(-len(traj) // len(cand_lines)))]
            for i, line in enumerate(cand_lines):
                line.set_data(*((shown[i, :, 0], shown[i, :, 1]) if i < len(shown) else ([], [])))
            ci = int(s["chosen"][k])
            chosen_line.set_data(*((traj[ci, :, 0], traj[ci, :, 1]) if 0 <= ci < len(traj) else ([], [])))
            text.set_text(f"t = {s['t'][k]:.1f} s   v = {s['v'][k]:.2f} m/s   w = {math.degrees(s['w'][k]):.0f} °/s\n"
                          f"beta = {s['beta'][k]:.3f}   rho = {s['rho'][k]:.2f}")
            fig.canvas.draw()
            frames.append(np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy())
    finally:
        plt.close(fig)
    iio.imwrite(path, np.stack(frames), extension=".gif", duration=100.0, loop=0)
    return len(frames)


def _cpu() -> float:
    """CPU seconds of this process and of its children waited for (ffmpeg, eadfa subprocesses)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def _timed(fn) -> tuple[float, float]:
    """(wall s, CPU s) of one call."""
    t0, c0 = time.perf_counter(), _cpu()
    fn()
    return time.perf_counter() - t0, _cpu() - c0


def _cli(args: list[str], cwd: str):
    exe = shutil.which("eadfa", path=str(Path(sys.executable).parent))
    cmd = [exe] if exe else [sys.executable, "-c", "from eadfa_cli.cli import main; main()"]

    def call():
        proc = subprocess.run([*cmd, *args], cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if proc.returncode not in (0, 3):
            raise RuntimeError(f"eadfa {' '.join(args)} exited {proc.returncode}: {proc.stderr.decode()[-1000:]}")

    return call


def run(quick: bool, out: dict) -> list[Table]:
    from eadfa_cli.render.animation import frame_steps, write_animation
    from eadfa_cli.render.formats import ffmpeg_missing

    # every row exports the same frames: the default stride (5), or in --quick every 20th step
    stride, runs, ref_runs, cli_runs = (20, 3, 2, 2) if quick else (5, 5, 3, 3)
    out["load_average_start"] = os.getloadavg()
    record, scn, grid = _run()
    n = len(record["steps"]["t"])
    frames = len(frame_steps(n, stride))
    with tempfile.TemporaryDirectory(prefix="eadfa-bench-gif-") as tmp:
        tmp_p = Path(tmp)
        jobs = {"ref": (lambda: reference_gif(record, scn, grid, tmp_p / "ref.gif", stride), ref_runs),
                "gif": (lambda: write_animation(record, scn, grid, tmp_p / "new.gif", stride=stride, progress=False),
                        runs)}
        if not ffmpeg_missing():
            jobs["mp4"] = (lambda: write_animation(record, scn, grid, tmp_p / "new.mp4", stride=stride,
                                                   progress=False), runs)
        jobs["cli_plain"] = (_cli(["simulate", SCENARIO], tmp), cli_runs)
        jobs["cli_gif"] = (_cli(["simulate", SCENARIO, "--gif", str(tmp_p / "cli.gif"), "--stride", str(stride)], tmp),
                           cli_runs)
        for name, (fn, _) in jobs.items():  # warm-up: caches, fonts, numba, the page cache
            if name != "ref":
                fn()
        # interleaved rounds, so that every job meets the same changes of load on a shared machine
        got: dict[str, list[tuple[float, float]]] = {name: [] for name in jobs}
        for i in range(max(k for _, k in jobs.values())):
            for name, (fn, k) in jobs.items():
                if i < k:
                    got[name].append(_timed(fn))
    cols = [("what", "export", "s"), ("frames", "frames", "d"), ("fps", "frames/s (median)", "f1"),
            ("range", "min–max", "range_f2s"), ("ratio", "/ reference", "x"), ("cpu_fps", "frames per CPU s", "f1"),
            ("cpu_ratio", "/ reference (CPU)", "x"), ("runs", "runs", "d")]
    table = Table(f"Animation export of a {SCENARIO} run ({n} control steps, every {stride}th: {frames} frames), "
                  "frames per second of wall time and of CPU time (ratios: median / the reference's median, "
                  "same run)", cols)

    def rates(name, col):
        return Timing([frames / t[col] for t in got[name]])

    ref_w, ref_c = rates("ref", 0), rates("ref", 1)
    labels = {"ref": "GIF: the whole figure redrawn every frame (reference: the export before issue 16)",
              "gif": "GIF: one figure, only what changed drawn, streamed (eadfa)",
              "mp4": "MP4 (imageio-ffmpeg, its encoder's CPU included): the same frames"}
    for name, label in labels.items():
        if name in got:
            w, c = rates(name, 0), rates(name, 1)
            table.rows.append({"what": label, "frames": frames, "fps": w.median, "range": (w.lo, w.hi),
                               "ratio": w.median / ref_w.median, "cpu_fps": c.median,
                               "cpu_ratio": c.median / ref_c.median, "runs": len(w.times), "wall_fps": w.as_dict(),
                               "cpu": c.as_dict()})
    plain = [Timing([t[col] for t in got["cli_plain"]]).median for col in (0, 1)]
    with_gif = [Timing([t[col] for t in got["cli_gif"]]).median for col in (0, 1)]
    fps = [frames / (g - p) if g > p else None for g, p in zip(with_gif, plain)]
    table.rows.append({"what": f"CLI: eadfa simulate {SCENARIO} --gif out.gif --stride {stride}, minus the same "
                               "without --gif", "frames": frames, "fps": fps[0], "cpu_fps": fps[1], "runs": cli_runs,
                       "ratio": fps[0] / ref_w.median if fps[0] else None,
                       "cpu_ratio": fps[1] / ref_c.median if fps[1] else None,
                       "with_gif_s": with_gif, "without_gif_s": plain})
    out["load_average_end"] = os.getloadavg()
    table.notes += [
        f"{runs} timed exports each ({ref_runs} of the reference, which keeps every frame in memory and writes "
        f"them at the end, as it did), in interleaved rounds after one untimed each (none for the reference); "
        f"frames/s = frames / the time of one export, setup included (figure, palette, local planner). CPU time: "
        "this process and the children it waited for (ffmpeg, the CLI runs).",
        f"CLI row: whole processes, {cli_runs} runs each; medians {with_gif[0]:.2f} s with --gif, {plain[0]:.2f} s "
        f"without (CPU {with_gif[1]:.2f} s, {plain[1]:.2f} s); frames/s = frames / their difference.",
        f"load average (1, 5, 15 min) at start {tuple(round(v, 2) for v in out['load_average_start'])}, "
        f"at end {tuple(round(v, 2) for v in out['load_average_end'])}: the machine is shared, so wall times vary; "
        "CPU times vary less.",
        f"run from {ROOT}",
    ]
    return [table]
