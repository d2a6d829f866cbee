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
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

# the streams of a run's seed: the obstacles' jitter draws from np.random.default_rng(seed)
_START_STREAM, _SENSING_STREAM = 1, 2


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
