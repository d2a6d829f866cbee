"""Smoothness of a run (docs/metrics.md): rates of the commanded speeds, the geometry of the
driven polyline (curvature, roughness, cusps) and turning.

Arrays in, numbers out; no run record here. Rates are finite differences of the recorded
commands: the unicycle moves with exactly the command of each step, so the step's v and w are its
speeds, and acceleration and jerk are their first and second differences divided by dt. The
start from rest before the first step is not counted.
"""

from __future__ import annotations

import math

import numpy as np


def turning(theta: np.ndarray) -> np.ndarray:
    """The heading change between consecutive headings, wrapped into [-pi, pi) (rad)."""
    return np.mod(np.diff(theta) + np.pi, 2 * np.pi) - np.pi


def rate(values: np.ndarray, dt: float) -> np.ndarray:
    """The finite-difference rate of a sampled quantity: (values[i+1] - values[i]) / dt."""
    return np.diff(values) / dt


def mean_max_abs(values: np.ndarray) -> tuple[float | None, float | None]:
    """(mean |value|, max |value|), (None, None) for no values."""
    if len(values) == 0:
        return None, None
    a = np.abs(values)
    return float(a.mean()), float(a.max())


def distinct(points: np.ndarray, min_segment: float) -> np.ndarray:
    """The polyline with every point dropped that lies less than ``min_segment`` (m) from its
    predecessor: standing still (and turning in place) adds no vertex."""
    if len(points) < 2:
        return points
    seg = np.hypot(*np.diff(points, axis=0).T)
    return points[np.concatenate([[True], seg >= min_segment])]


def triangles(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Of each three consecutive points a, b, c: twice the triangle's area |(b - a) x (c - a)|,
    and the side lengths |ab|, |bc|, |ac| (m)."""
    a, b, c = points[:-2], points[1:-1], points[2:]
    ab, bc, ac = b - a, c - b, c - a
    cross2 = np.abs(ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0])
    return cross2, np.hypot(*ab.T), np.hypot(*bc.T), np.hypot(*ac.T)


def menger_curvature(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Of each three consecutive distinct points: the Menger curvature 4 A / (|ab| |bc| |ac|)
    (1/m; the inverse radius of the circle through them, 0 when they are collinear), and the path
    length the vertex stands for, (|ab| + |bc|) / 2 (m)."""
    if len(points) < 3:
        return np.zeros(0), np.zeros(0)
    cross2, ab, bc, ac = triangles(points)
    den = ab * bc * ac
    kappa = np.divide(2.0 * cross2, den, out=np.zeros_like(den), where=den > 0)
    return kappa, 0.5 * (ab + bc)


def roughness(points: np.ndarray) -> np.ndarray:
    """Of each three consecutive distinct points: 2 A / |ac|^2, the height of b over the chord
    ac relative to the chord (Arena-Rosnav's roughness); triples whose ends coincide are left out."""
    if len(points) < 3:
        return np.zeros(0)
    cross2, _, _, ac = triangles(points)
    ok = ac > 0
    return cross2[ok] / ac[ok] ** 2


def cusps(points: np.ndarray, angle_deg: float) -> int:
    """Direction reversals: consecutive segments of the distinct polyline that turn by more than
    ``angle_deg`` (90: the robot comes back the way it went)."""
    if len(points) < 3:
        return 0
    d = np.diff(points, axis=0)
    dot = (d[:-1] * d[1:]).sum(axis=1)
    norms = np.hypot(*d[:-1].T) * np.hypot(*d[1:].T)
    return int(np.count_nonzero(dot < math.cos(math.radians(angle_deg)) * norms))


def oscillations(w: np.ndarray, threshold: float) -> int:
    """Sign changes of the turn rate among the steps that turn faster than ``threshold``
    (rad/s): left-right-left weaving; a straight stretch between two turns the same way is none."""
    turning_steps = w[np.abs(w) > threshold]
    if len(turning_steps) < 2:
        return 0
    s = np.sign(turning_steps)
    return int(np.count_nonzero(s[1:] != s[:-1]))
