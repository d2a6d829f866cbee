"""Seeded perturbations of the robot's side of a run: its start pose and what it senses.

SPEC §8's jitter moves only the moving obstacles (``sim.jitter``), so a planner that does not
perceive them (dwa) repeats one run for every seed. These give such a planner a sample too. Each
is off at 0 (the default), so every run without them is unchanged, and each draws from its own
stream of the run's seed, so switching one on leaves the obstacles' draws as they were:

- ``sim.jitter_start_pos`` (m): the start's x and y, each shifted uniformly in ±jitter_start_pos;
  the global path is planned from the shifted start.
- ``sim.jitter_start_heading_deg`` (degrees): the initial heading, shifted uniformly in ±that.
- ``sim.sensing_noise`` (m): the standard deviation of a Gaussian error added, every step and
  independently per square, to the moving obstacles' centres as the local planner reads them.
  Contacts, gaps and the global replans use the true positions.

The obstacles' side, judged against what a predictor assumes (``motion_warp``):

- ``sim.motion_stop`` (probability) and ``sim.motion_speed`` (fraction): the true motion runs on a
  clock of its own, in intervals of ``sim.motion_interval`` s; in each, an obstacle stands still
  with probability ``motion_stop``, else moves at its speed times 1 +- ``motion_speed`` (uniform).
  Its path is the scripted one; only when it is where changes.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

# the streams of a run's seed: the obstacles' jitter draws from np.random.default_rng(seed)
_START_STREAM, _SENSING_STREAM, _MOTION_STREAM = 1, 2, 3


def start_pose(sim, start, seed: int) -> tuple[float, float, float]:
    """(x, y, heading offset in radians) of the robot's start under ``sim``'s start jitter."""
    x, y = float(start[0]), float(start[1])
    if sim.jitter_start_pos <= 0 and sim.jitter_start_heading_deg <= 0:
        return x, y, 0.0
    # three draws always, so the heading's draw does not depend on whether the position is jittered
    ux, uy, uth = np.random.default_rng([seed, _START_STREAM]).uniform(-1.0, 1.0, 3)
    return (x + float(ux) * sim.jitter_start_pos, y + float(uy) * sim.jitter_start_pos,
            float(uth) * math.radians(sim.jitter_start_heading_deg))


def obstacle_sensor(sim, seed: int) -> Callable[[np.ndarray], np.ndarray]:
    """What the local planner reads of the moving obstacles' states (``layouts.OBSTACLE_STATE``):
    the states themselves, or with ``sim.sensing_noise`` a noisy copy of their centres."""
    sigma = float(sim.sensing_noise)
    if sigma <= 0:
        return exact
    rng = np.random.default_rng([seed, _SENSING_STREAM])

    def noisy(dyn: np.ndarray) -> np.ndarray:
        seen = dyn.copy()
        seen["x"] += rng.normal(0.0, sigma, len(seen))
        seen["y"] += rng.normal(0.0, sigma, len(seen))
        return seen

    return noisy


def sensed_at(sim, seed: int, dyn: np.ndarray, step: int) -> np.ndarray:
    """The states ``dyn`` as the planner of a run read them at control step ``step`` (0-based):
    the sensor's draws replayed, so a recorded step re-evaluates exactly (``eadfa render --step``)."""
    sense = obstacle_sensor(sim, seed)
    if sense is exact:
        return dyn
    for _ in range(step):  # every step draws x then y for each square: the same stream, skipped
        sense(dyn)
    return sense(dyn)


def exact(dyn: np.ndarray) -> np.ndarray:
    """The obstacles as they are (no sensing noise)."""
    return dyn


def motion_warp(sim, seed: int, k: int, horizon: float) -> np.ndarray | None:
    """The (k, m, 2) clocks (t, tau) of ``kernels.world.obstacle_clock`` for ``k`` obstacles up to
    ``horizon`` s, or None when the true motion is not perturbed (every run as before)."""
    if k == 0 or (sim.motion_stop <= 0 and sim.motion_speed <= 0):
        return None
    step = float(sim.motion_interval)
    m = int(math.ceil(horizon / step)) + 1
    rng = np.random.default_rng([seed, _MOTION_STREAM])
    u_stop = rng.uniform(0.0, 1.0, (k, m - 1))  # two draws per interval always: one setting leaves the other's draws
    u_speed = rng.uniform(-1.0, 1.0, (k, m - 1))
    rate = np.where(u_stop < sim.motion_stop, 0.0, 1.0 + sim.motion_speed * u_speed)
    warp = np.zeros((k, m, 2))
    warp[:, :, 0] = np.arange(m) * step
    warp[:, 1:, 1] = np.cumsum(rate * step, axis=1)
    return warp


def true_obstacles(scn, seed: int):
    """The run's moving obstacles as they really move: jittered by the seed (``sim.jitter``), their
    clocks perturbed (``motion_warp``) when asked."""
    from dataclasses import replace

    from ..obstacles import build_obstacles

    sim = scn.sim
    obs = build_obstacles(scn.obstacles, seed, sim.jitter, sim.jitter_pos, sim.jitter_speed)
    warp = motion_warp(sim, seed, len(obs), sim.max_time + scn.local_planner.predict_time + 1.0)
    return obs if warp is None else replace(obs, warp=warp)
