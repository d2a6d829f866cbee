"""Drawings of a run record (``results.run_record`` / ``load_run``): the trajectory over the map
with the linear-velocity curve (``plot_run``), and the replay of its control steps that the
animation (``animation.write_animation``) and ``eadfa render --step`` share. Nothing here
simulates: a step is re-rolled and re-scored from the recorded state with the run's own local
planner and the same kernels the run chose with."""

from __future__ import annotations

from .formats import Written, save_figure
from .plot import STYLE, fit_ticks, map_figure, map_legend_handles


def step_state(record: dict, k: int):
    """(x, y, theta, v, w) the planner saw at step k: pose k and the command of step k-1."""
    s = record["steps"]
    v = s["v"][k - 1] if k > 0 else 0.0
    w = s["w"][k - 1] if k > 0 else 0.0
    return (float(s["x"][k]), float(s["y"][k]), float(s["theta"][k]), float(v), float(w))


def recorded_obstacles(record: dict, scn):
    """The run's moving obstacles, rebuilt from its config and seed (positions are a pure
    function of time, so they are the run's own)."""
    from ..sim.perturb import true_obstacles

    return true_obstacles(scn, int(record["seed"]))


class Replay:
    """A run's control steps re-evaluated with its own local planner, map and sensed obstacles:
    ``explain(k)`` is step k exactly as the run decided it. Steps asked for in increasing order
    replay the sensor's draws once (an animation); an earlier step starts the sensor again."""

    def __init__(self, record: dict, scn, grid):
        from ..local_planner import LocalPlanner

        self.record, self.scn = record, scn
        self.steps = record["steps"]
        self.n = len(self.steps["t"])
        self.lp = LocalPlanner(scn.local_planner, scn.robot, grid)
        self.moving = recorded_obstacles(record, scn)
        self.lp.begin(self.moving)
        self._sensor, self._drawn = None, 0

    def _sensed(self, dyn, k: int):
        from ..sim.perturb import exact, obstacle_sensor

        if self._sensor is None or k < self._drawn:
            self._sensor, self._drawn = obstacle_sensor(self.scn.sim, self.record["seed"]), 0
        if self._sensor is exact:
            return dyn
        while self._drawn < k:  # every step draws for each square: the same stream, skipped
            self._sensor(dyn)
            self._drawn += 1
        self._drawn += 1
        return self._sensor(dyn)

    def explain(self, k: int):
        """Step k re-evaluated: (Decision, Explanation, trajectories ``(n_cand, n + 1, 3)``)."""
        s = self.steps
        if not 0 <= k < self.n:
            from ..errors import ConfigError

            raise ConfigError(f"step {k} is outside the run (0..{self.n - 1})", source="--step")
        goal = (float(s["goal_x"][k]), float(s["goal_y"][k]))
        dyn = self._sensed(self.moving.states(float(s["t"][k])), k)
        self.lp.observe(k * self.scn.local_planner.dt, dyn)
        return self.lp.explain(step_state(self.record, k), goal, tuple(self.scn.goal), dyn,
                               (float(s["rho_x"][k]), float(s["rho_y"][k])))


def explain_step(record: dict, scn, grid, k: int):
    """Re-evaluate step k exactly as the run did: (Decision, Explanation, trajectories)."""
    return Replay(record, scn, grid).explain(k)


def recovery_at(record: dict, k: int) -> dict | None:
    """The recovery event whose behaviour commanded step k (``[recovery]``), else None: step k's
    recorded ``chosen`` is ``sim.recovery.RECOVERY_CHOICE`` and its start time lies in the
    behaviour's [t, t_end)."""
    from ..sim.recovery import RECOVERY_CHOICE

    s = record["steps"]
    if int(s["chosen"][k]) != RECOVERY_CHOICE:
        return None
    t = float(s["t"][k])
    for ev in record["events"]:
        if ev["kind"] == "recovery" and ev["t"] - 1e-9 <= t < ev["t_end"] + 1e-9:
            return ev
    return None


def recovery_note(ev: dict, v: float, w: float) -> str:
    """One line on a recovery step: which behaviour, why, when, how it ended."""
    import math

    return (f"recovery: behaviour {ev['behaviour']!r} (trigger {ev['trigger']}, t {ev['t']:.1f}-{ev['t_end']:.1f} s, "
            f"{ev['result']}) sent v = {v:.2f} m/s, w = {math.degrees(w):.0f} deg/s; the DWA's candidates "
            f"below were not used at this step")


def replan_events(record: dict) -> list[dict]:
    """The run's replan events in time order; the i-th made ``record["global_paths"][i + 1]``."""
    return [ev for ev in record["events"] if ev["kind"] == "replan"]


def contact_events(record: dict, kind: str) -> list[dict]:
    """The run's contacts of ``kind`` ("static": a wall, "dynamic": a moving square)."""
    return [ev for ev in record["events"] if ev["kind"] == kind]


def obstacle_discs(record: dict) -> list[bool]:
    """Which moving obstacles of the run are discs (``config.obstacles``' shapes; the rest squares)."""
    obstacles = record.get("config", {}).get("obstacles") or []
    return [isinstance(o, dict) and o.get("shape") == "disc" for o in obstacles]


def obstacle_outline(x: float, y: float, size: float, disc: bool):
    """The outline (n, 2) of a moving obstacle centred at (x, y): a square of side ``size``, or a
    disc of that diameter as a 32-gon."""
    import numpy as np

    if disc:
        a = np.linspace(0.0, 2.0 * np.pi, 32, endpoint=False)
        return np.column_stack([x + 0.5 * size * np.cos(a), y + 0.5 * size * np.sin(a)])
    h = 0.5 * size
    return np.array([[x - h, y - h], [x + h, y - h], [x + h, y + h], [x - h, y + h]])


def contact_marker(kind: str) -> dict:
    """Matplotlib marker keywords of a contact: a filled X with a white edge (seen on walls too)."""
    return {"marker": "X", "ms": 11, "mfc": STYLE[f"contact_{kind}"], "mec": "white", "mew": 1.0,
            "linestyle": "none"}


CONTACT_LABEL = {"static": "contact with a wall", "dynamic": "contact with a moving square"}


def plot_run(record: dict, grid, path, option: str = "--plot") -> Written:
    """Write :func:`run_figure` to ``path`` in the format its extension names."""
    return save_figure(run_figure(record, grid), path, option, dpi=100)


def run_figure(record: dict, grid):
    """Trajectory over the map and the linear-velocity curve (the paper's Figures 8, 23, 25):
    the global path and every replan, the robot's track, the moving squares' tracks and where
    they ended, each contact, Start and Target; below, v(t) with the contacts and replans."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Polygon, Rectangle

    s = record["steps"]
    fig, ax, ax2 = map_figure(grid, panel_in=2.0)
    paths = record["global_paths"]
    gp = paths[0]
    ax.plot(gp[:, 0], gp[:, 1], "--", color=STYLE["global"], lw=1.3, label="global path")
    replans = replan_events(record)
    for p in paths[1:]:
        ax.plot(p[:, 0], p[:, 1], "--", color=STYLE["replan"], lw=0.9, alpha=0.7)
    if len(paths) > 1:
        ax.plot([ev["x"] for ev in replans], [ev["y"] for ev in replans], "D", color=STYLE["replan"], ms=4)
    ax.plot(s["x"], s["y"], "-", color=STYLE["robot"], lw=2, label=f"robot: {record['length']:.2f} m")
    obs = record["obstacles"]
    n_obs = obs.shape[1] if obs.ndim == 3 else 0
    discs = obstacle_discs(record)
    for j in range(n_obs):
        ax.plot(obs[:, j, 0], obs[:, j, 1], ":", color=STYLE["square"], lw=1)
        disc = j < len(discs) and discs[j]
        outline = obstacle_outline(obs[-1, j, 0], obs[-1, j, 1], record["obstacle_sizes"][j], disc)
        ax.add_patch(Polygon(outline, closed=True, color=STYLE["square"], alpha=0.8))
    counts = {}
    for kind in ("static", "dynamic"):
        evs = contact_events(record, kind)
        counts[kind] = len(evs)
        if evs:
            ax.plot([e["x"] for e in evs], [e["y"] for e in evs], **contact_marker(kind))
            ax2.plot([e["t"] for e in evs], [e["v"] for e in evs], **contact_marker(kind))
    cfg = record["config"]
    ax.plot(*cfg["start"], "s", color=STYLE["start"], ms=9, label="Start")
    ax.plot(*cfg["goal"], "*", color=STYLE["target"], ms=13, label="Target")
    handles, _ = ax.get_legend_handles_labels()
    handles = handles[:2]  # global path, robot: the proxies below follow, then Start and Target
    extra = []
    if len(paths) > 1:
        n = len(paths) - 1
        extra.append(Line2D([], [], ls="--", marker="D", ms=4, color=STYLE["replan"],
                            label=f"{n} replan{'s' if n > 1 else ''}: new global path from \u25c6"))
    if n_obs:
        extra.append(Rectangle((0, 0), 1, 1, color=STYLE["square"], alpha=0.8, label="moving square, at the end"))
        extra.append(Line2D([], [], ls=":", color=STYLE["square"], label="moving square's track"))
    for kind in ("static", "dynamic"):
        if counts[kind]:
            extra.append(Line2D([], [], **contact_marker(kind), label=f"{CONTACT_LABEL[kind]} ({counts[kind]})"))
    start_target = ax.get_legend_handles_labels()[0][-2:]
    ax.legend(handles=handles + extra + start_target + map_legend_handles(grid), loc="upper left",
              bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.9)
    ax.set_title(f"{record['scenario']} — {record['planner']}: {record['outcome']}, "
                 f"contacts {record['collisions']['static']} static / {record['collisions']['dynamic']} dynamic")
    ax2.plot(s["t"], s["v"], color=STYLE["robot"], lw=1.4, label="v")
    for ev in replans:
        ax2.axvline(ev["t"], color=STYLE["replan"], ls=":", lw=1)
    ax2.set_xlim(0, max(float(s["t"][-1]) if len(s["t"]) else 1.0, 1e-9))
    ax2.set_ylim(bottom=min(0.0, float(s["v"].min()) if len(s["v"]) else 0.0))
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("v (m/s)")
    ax2.grid(True, alpha=0.3)
    marks = [Line2D([], [], color=STYLE["robot"], lw=1.4, label="robot's speed")]
    if replans:
        marks.append(Line2D([], [], color=STYLE["replan"], ls=":", label="replan"))
    marks += [Line2D([], [], **contact_marker(kind), label=CONTACT_LABEL[kind]) for kind in ("static", "dynamic")
              if counts[kind]]
    ax2.legend(handles=marks, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.9)
    fit_ticks(fig, ax, grid)
    return fig
