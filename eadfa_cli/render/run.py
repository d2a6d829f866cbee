"""Drawings of a run record (``results.run_record`` / ``load_run``): a PNG of the trajectory with
the linear-velocity curve, and an animated GIF. Nothing here simulates; the candidate rollouts of
a GIF frame are re-rolled from the recorded state with the run's own local planner, and a step's
explanation re-scores it with the same kernels the run chose with."""

from __future__ import annotations

import math

import numpy as np

from ..io import atomic_path
from .plot import _STAGE_STYLE, _figure


def step_state(record: dict, k: int):
    """(x, y, theta, v, w) the planner saw at step k: pose k and the command of step k-1."""
    s = record["steps"]
    v = s["v"][k - 1] if k > 0 else 0.0
    w = s["w"][k - 1] if k > 0 else 0.0
    return (float(s["x"][k]), float(s["y"][k]), float(s["theta"][k]), float(v), float(w))


def recorded_obstacles(record: dict, scn):
    """The run's moving obstacles, rebuilt from its config and seed (positions are a pure
    function of time, so they are the run's own)."""
    from ..obstacles import build_obstacles

    sim = scn.sim
    return build_obstacles(scn.obstacles, record["seed"], sim.jitter, sim.jitter_pos, sim.jitter_speed)


def explain_step(record: dict, scn, grid, k: int):
    """Re-evaluate step k exactly as the run did: (Decision, Explanation, trajectories)."""
    from ..local_planner import LocalPlanner
    from ..sim.perturb import sensed_at

    s = record["steps"]
    n = len(s["t"])
    if not 0 <= k < n:
        from ..errors import ConfigError

        raise ConfigError(f"step {k} is outside the run (0..{n - 1})", source="--step")
    lp = LocalPlanner(scn.local_planner, scn.robot, grid)
    goal = (float(s["goal_x"][k]), float(s["goal_y"][k]))
    dyn = sensed_at(scn.sim, record["seed"], recorded_obstacles(record, scn).states(float(s["t"][k])), k)
    return lp.explain(step_state(record, k), goal, tuple(scn.goal), dyn, (float(s["rho_x"][k]), float(s["rho_y"][k])))


def plot_run(record: dict, grid, path) -> None:
    """Trajectory over the map and the linear-velocity curve (the paper's Figures 8, 23, 25)."""
    import matplotlib.pyplot as plt

    fig, ax = _figure(grid)
    s = record["steps"]
    for i, gp in enumerate(record["global_paths"]):
        ax.plot(gp[:, 0], gp[:, 1], "--", color=_STAGE_STYLE[3 if i == 0 else 4][0], lw=1.2,
                label="global path" if i == 0 else f"replan {i}")
    ax.plot(s["x"], s["y"], "-", color="#1f77b4", lw=2, label=f"robot: {record['length']:.2f} m")
    obs = record["obstacles"]
    for j in range(obs.shape[1] if obs.ndim == 3 else 0):
        ax.plot(obs[:, j, 0], obs[:, j, 1], ":", color="#ff7f0e", lw=1)
        h = record["obstacle_sizes"][j] / 2
        ax.add_patch(plt.Rectangle((obs[-1, j, 0] - h, obs[-1, j, 1] - h), 2 * h, 2 * h, color="#ff7f0e", alpha=0.8))
    for ev in record["events"]:
        if ev["kind"] in ("static", "dynamic"):
            ax.plot(ev["x"], ev["y"], "x", color="#d62728", ms=10, mew=2)
    cfg = record["config"]
    ax.plot(*cfg["start"], "s", color="#2ca02c", ms=9, label="Start")
    ax.plot(*cfg["goal"], "*", color="#d62728", ms=13, label="Target")
    ax.set_title(f"{record['scenario']} — {record['planner']}: {record['outcome']}, "
                 f"contacts {record['collisions']['static']} static / {record['collisions']['dynamic']} dynamic")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    # velocity curve below the map
    pos = ax.get_position()
    ax2 = fig.add_axes([pos.x0, 0.04, pos.width, 0.12])
    fig.subplots_adjust(bottom=0.24)
    ax.set_position([pos.x0, 0.24, pos.width, pos.height * 0.8])
    ax2.plot(s["t"], s["v"], color="#1f77b4")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("v (m/s)")
    ax2.grid(True, alpha=0.3)
    with atomic_path(path, "--plot") as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)


def write_gif(record: dict, scn, grid, path, stride: int = 5, fps: float = 10.0, progress: bool = True) -> int:
    """Animated GIF: map, global path, trail, robot footprint and heading, moving obstacles, the
    step's candidate rollouts, time and speed. Returns the number of frames."""
    import imageio.v3 as iio
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon, Rectangle

    from ..local_planner import LocalPlanner

    s = record["steps"]
    n = len(s["t"])
    frames_idx = list(range(0, n, stride)) or [0]
    if n and frames_idx[-1] != n - 1:
        frames_idx.append(n - 1)
    fig, ax = _figure(grid)
    fig.set_size_inches(7.5, 7.5 * grid.shape[0] / grid.shape[1] + 0.6)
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
    obs_patches = [Rectangle((0, 0), sz, sz, color="#ff7f0e", alpha=0.9) for sz in sizes]
    for p in obs_patches:
        ax.add_patch(p)
    x0, y0 = grid.origin
    ax.set_xlim(x0, x0 + grid.width_m)  # patches start at (0, 0): keep autoscale out of it
    ax.set_ylim(y0, y0 + grid.height_m)
    text = ax.text(0.01, 0.99, "", transform=ax.transAxes, va="top", fontsize=9,
                   bbox={"fc": "white", "alpha": 0.8, "lw": 0})
    fig.tight_layout()
    moving = recorded_obstacles(record, scn)
    obs = record["obstacles"]
    frames = []
    bar = None
    if progress:
        from rich.progress import Progress

        bar = Progress(transient=True)
        bar.start()
        task = bar.add_task("writing GIF", total=len(frames_idx))
    try:
        for k in frames_idx:
            x, y, th, v, w = step_state(record, k)
            trail.set_data(s["x"][: k + 1], s["y"][: k + 1])
            if fp.is_disc:
                robot.center = (x, y)
            else:
                c, sn = math.cos(th), math.sin(th)
                robot.set_xy(np.column_stack([x + fp.vertices[:, 0] * c - fp.vertices[:, 1] * sn,
                                              y + fp.vertices[:, 0] * sn + fp.vertices[:, 1] * c]))
            head.set_data([x, x + reach * math.cos(th)], [y, y + reach * math.sin(th)])
            for j, p in enumerate(obs_patches):
                p.set_xy((obs[k, j, 0] - sizes[j] / 2, obs[k, j, 1] - sizes[j] / 2))
            traj = lp.rollouts((x, y, th, v, w), moving.states(float(s["t"][k])), want_traj=True)[1]
            step_n = max(1, len(traj) // len(cand_lines) + (len(traj) % len(cand_lines) > 0))
            shown = traj[::step_n]
            for i, line in enumerate(cand_lines):
                if i < len(shown):
                    line.set_data(shown[i, :, 0], shown[i, :, 1])
                else:
                    line.set_data([], [])
            ci = int(s["chosen"][k])
            if 0 <= ci < len(traj):
                chosen_line.set_data(traj[ci, :, 0], traj[ci, :, 1])
            else:
                chosen_line.set_data([], [])
            text.set_text(f"t = {s['t'][k]:.1f} s   v = {s['v'][k]:.2f} m/s   w = {math.degrees(s['w'][k]):.0f} °/s\n"
                          f"beta = {s['beta'][k]:.3f}   rho = {s['rho'][k]:.2f}")
            fig.canvas.draw()
            frames.append(np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy())
            if bar is not None:
                bar.advance(task)
    finally:
        if bar is not None:
            bar.stop()
        plt.close(fig)
    with atomic_path(path, "--gif") as tmp:
        iio.imwrite(tmp, np.stack(frames), extension=".gif", duration=1000.0 / fps, loop=0)
    return len(frames)
