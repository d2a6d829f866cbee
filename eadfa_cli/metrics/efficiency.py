"""Efficiency of a run against a reference path (docs/metrics.md): path efficiency, SPL, the
time-normalised score, stalled time. Numbers in, numbers out."""

from __future__ import annotations

import numpy as np


def path_efficiency(reached: bool, reference: float, length: float) -> float | None:
    """reference length / driven length, for a run that reached (None otherwise, or when it did
    not move). Above 1 when the robot cut a corner of the reference path."""
    if not reached or length <= 0:
        return None
    return reference / length


def spl(reached: bool, reference: float, length: float) -> float:
    """Success weighted by path length (Anderson et al. 2018): S * l / max(p, l), S = 1 when the
    run reached, l the reference length, p the driven length; 1 for a reached run when both are 0."""
    if not reached:
        return 0.0
    longest = max(length, reference)
    return reference / longest if longest > 0 else 1.0


def time_score(reached: bool, travel_time: float, optimal_time: float, low: float, high: float) -> float | None:
    """success * T_opt / clip(T, low * T_opt, high * T_opt) (the BARN challenge's score with low
    2, high 8): 0 for a failed run, 1 / low for one at or under low * T_opt, 1 / high at or over
    high * T_opt; None when T_opt is 0 (the run started at the Target)."""
    if optimal_time <= 0:
        return None
    if not reached:
        return 0.0
    return optimal_time / float(np.clip(travel_time, low * optimal_time, high * optimal_time))


def stalled_time(v: np.ndarray, dt: float, threshold: float) -> float:
    """Time (s) of the steps whose speed |v| is below ``threshold`` (m/s). Every recorded step is
    before the Target is reached (a run ends on reaching it), so this is time stalled on the way."""
    return float(np.count_nonzero(np.abs(v) < threshold)) * dt
