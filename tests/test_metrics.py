"""The metrics on analytic trajectories: values worked out by hand, never by the code under test."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eadfa_cli.metrics import RunData
from eadfa_cli.metrics.catalogue import compute_metrics
from eadfa_cli.metrics.efficiency import spl, time_score
from eadfa_cli.metrics.safety import danger, time_to_collision

DT = 0.1


def unicycle(v, w, theta0=0.0, x0=0.0, y0=0.0, dt=DT):
    """Poses of the simulator's unicycle (x, y along the old heading, then the turn) under the
    commands v, w: the n step-start poses and the final pose."""
    x, y, th = x0, y0, theta0
    xs, ys, ths = [], [], []
    for vi, wi in zip(v, w):
        xs.append(x)
        ys.append(y)
        ths.append(th)
        x, y, th = x + vi * dt * math.cos(th), y + vi * dt * math.sin(th), th + wi * dt
    return np.array(xs), np.array(ys), np.array(ths), (x, y, th)


def run_data(v, w, theta0=0.0, *, reference=None, outcome="reached", target=None, obstacles=None, sizes=(),
             gaps=None, dt=DT, **kw):
    v, w = np.asarray(v, float), np.asarray(w, float)
    x, y, th, final = unicycle(v, w, theta0, dt=dt, **kw)
    n = len(v)
    track = np.zeros((n + 1, 0, 2)) if obstacles is None else obstacles
    gaps = np.full(n, np.nan) if gaps is None else np.asarray(gaps, float)
    return RunData(dt=dt, x=x, y=y, theta=th, v=v, w=w, gap_static=np.full(n, 1.0), gap_dynamic=gaps,
                   final_pose=final, obstacles=track, obstacle_sizes=np.asarray(sizes, float), radius=0.4,
                   d_safe=0.75, v_max=0.8, moving_threshold=0.05, target=target or final[:2],
                   reference_length=reference, outcome=outcome)


def test_a_straight_line_at_constant_speed_is_perfectly_smooth_and_efficient_against_itself():
    data = run_data([0.5] * 60, [0.0] * 60, reference=60 * 0.5 * DT)
    m, _ = compute_metrics(data)
    for name in ("accel_mean", "accel_max", "jerk_mean", "jerk_max", "angular_accel_max", "angular_jerk_max",
                 "curvature_mean", "curvature_integral", "roughness", "path_irregularity"):
        assert m[name] == pytest.approx(0.0, abs=1e-12), name
    assert m["cusps"] == 0 and m["oscillations"] == 0 and m["stalled_time"] == 0.0
    assert m["path_efficiency"] == pytest.approx(1.0, rel=1e-12) and m["spl"] == pytest.approx(1.0, rel=1e-12)
    assert m["distance_to_goal"] == 0.0
    assert m["optimal_time"] == pytest.approx(3.0 / 0.8)  # the robot's v_max is the reference speed


def test_a_circle_of_radius_r_has_curvature_one_over_r():
    r, step = 2.5, 0.04  # rad turned per step
    chord = 2 * r * math.sin(step / 2)
    n = 120
    # v = chord / dt, w = step / dt and a start heading of step / 2 put every position on the circle
    data = run_data([chord / DT] * n, [step / DT] * n, theta0=step / 2, reference=n * chord)
    m, _ = compute_metrics(data)
    assert m["curvature_mean"] == pytest.approx(1 / r, rel=1e-9)
    assert m["curvature_integral"] == pytest.approx((n - 1) * chord / r, rel=1e-9)  # n - 1 inner vertices
    # the middle point stands r (1 - cos step) above the chord 2 r sin step: roughness tan(step / 2) / 2
    assert m["roughness"] == pytest.approx(math.tan(step / 2) / 2, rel=1e-9)
    assert m["path_irregularity"] == pytest.approx(step / chord, rel=1e-9)  # n turns over n chords
    assert m["jerk_max"] == pytest.approx(0.0, abs=1e-9) and m["angular_jerk_max"] == pytest.approx(0.0, abs=1e-9)
    assert m["oscillations"] == 0 and m["cusps"] == 0


def test_a_stop_and_go_profile_has_the_stalled_time_it_was_built_with():
    # 20 steps at 0.4 m/s, 15 standing, 10 at 0.4, 5 creeping at 0.02 (below 0.05), 10 at 0.4
    v = [0.4] * 20 + [0.0] * 15 + [0.4] * 10 + [0.02] * 5 + [0.4] * 10
    m, params = compute_metrics(run_data(v, [0.0] * len(v), reference=1.0))
    assert params["efficiency"]["stall_speed"] == 0.05  # the run's sim.moving_threshold
    assert m["stalled_time"] == pytest.approx(20 * DT)
    # the largest speed step is 0.4 m/s in one step: 4 m/s^2; stopping then starting: jerk 40 m/s^3
    assert m["accel_max"] == pytest.approx(4.0) and m["jerk_max"] == pytest.approx(40.0)
    m, _ = compute_metrics(run_data(v, [0.0] * len(v), reference=1.0), {"efficiency": {"stall_speed": 0.01}})
    assert m["stalled_time"] == pytest.approx(15 * DT)


@pytest.mark.parametrize("steps,expected", [
    (30, 0.5),   # 15 s, below 2 x T_opt = 20 s: the score's ceiling 1 / 2
    (50, 0.4),   # 25 s: 10 / 25
    (160, 0.125),  # 80 s = 8 x T_opt
    (400, 0.125),  # 200 s, above 8 x: the floor 1 / 8
])
def test_the_time_normalised_score_at_and_between_its_edges(steps, expected):
    # a 10 m reference path at 1 m/s: T_opt = 10 s; dt = 0.5 s
    data = run_data([0.0] * steps, [0.0] * steps, reference=10.0, dt=0.5)
    m, params = compute_metrics(data, {"efficiency": {"reference_speed": 1.0}})
    assert params["efficiency"]["reference_speed"] == 1.0 and m["optimal_time"] == 10.0
    assert m["time_score"] == pytest.approx(expected)
    failed = run_data([0.0] * steps, [0.0] * steps, reference=10.0, dt=0.5, outcome="timeout")
    m, _ = compute_metrics(failed, {"efficiency": {"reference_speed": 1.0}})
    assert m["time_score"] == 0.0 and m["spl"] == 0.0 and m["path_efficiency"] is None


def test_time_score_and_spl_formulas():
    assert time_score(True, 35.0, 10.0, 3.0, 5.0) == pytest.approx(10 / 35)
    assert time_score(True, 20.0, 10.0, 3.0, 5.0) == pytest.approx(1 / 3)
    assert time_score(True, 90.0, 10.0, 3.0, 5.0) == pytest.approx(1 / 5)
    assert time_score(True, 5.0, 0.0, 2.0, 8.0) is None  # started at the Target: no optimal time
    assert spl(True, 10.0, 12.5) == pytest.approx(0.8) and spl(True, 10.0, 9.0) == 1.0 and spl(False, 1, 1) == 0.0


def test_time_to_collision_head_on_is_exact():
    # robot at the origin heading +x at 1 m/s, a 0.8 m square 10 m ahead coming at 0.5 m/s:
    # bodies 10 - 0.4 - 0.4 = 9.2 m apart closing at 1.5 m/s
    n = 20
    centres = np.array([[[10.0 - 0.5 * DT * i, 0.0]] for i in range(n + 1)])
    data = run_data([1.0] * n, [0.0] * n, obstacles=centres, sizes=[0.8], reference=2.0)
    m, _ = compute_metrics(data)
    # at the last step's start the gap is 9.2 - 1.5 * 0.1 * 19 m
    assert m["ttc_min"] == pytest.approx((9.2 - 1.5 * DT * (n - 1)) / 1.5, rel=1e-12)
    assert time_to_collision([[10.0, 0.0]], [[1.5, 0.0]], [0.4], 0.4)[0] == math.inf  # moving apart
    assert time_to_collision([[-10.0, 0.0]], [[1.5, 0.0]], [0.4], 0.4)[0] == pytest.approx(9.2 / 1.5)


def test_time_to_collision_at_a_corner_on_a_pass_and_in_contact():
    h, r = 0.5, 0.3
    # along the diagonal toward the corner (h, h): first contact when the centre is r from the corner
    a = 2.0
    t = time_to_collision([[h + a, h + a]], [[-1.0, -1.0]], [h], r)[0]
    assert t == pytest.approx(a - r / math.sqrt(2), rel=1e-12)
    # passing the square's side 1 cm too wide: never; 1 cm too close: when its front reaches the side
    assert time_to_collision([[-5.0, h + r + 0.01]], [[2.0, 0.0]], [h], r)[0] == math.inf
    assert time_to_collision([[-5.0, h + r - 0.01]], [[2.0, 0.0]], [h], r)[0] == pytest.approx(
        (5.0 - h - math.sqrt(r * r - (r - 0.01) ** 2)) / 2.0, rel=1e-9)
    assert time_to_collision([[h + 0.1, 0.0]], [[0.0, 0.0]], [h], r)[0] == 0.0  # touching now
    assert time_to_collision([[h + r + 1, 0.0]], [[0.0, 0.0]], [h], r)[0] == math.inf  # both standing apart


def test_ttc_is_capped_at_its_horizon_and_needs_a_moving_obstacle():
    n = 10
    far = np.array([[[100.0, 0.0]]] * (n + 1))
    m, p = compute_metrics(run_data([0.5] * n, [0.0] * n, obstacles=far, sizes=[0.8], reference=0.5))
    assert m["ttc_min"] == 10.0  # a square 100 m ahead, standing: about 200 s away
    assert p["safety"]["ttc_horizon"] == 10.0
    m, _ = compute_metrics(run_data([0.5] * n, [0.0] * n, reference=0.5))  # no moving obstacle
    assert m["ttc_min"] == 10.0 and m["clearance_dynamic_min"] is None and m["time_in_danger"] == 0.0


def test_near_misses_and_time_in_danger():
    gaps = [1.0, 0.5, 0.3, 0.6, 1.0, 0.4, -0.1, 0.2, 1.0, 0.7, 0.69]
    # below 0.7: [0.5, 0.3, 0.6] (no contact: a near miss), [0.4, -0.1, 0.2] (a contact), [0.69] (a near miss)
    assert danger(np.array(gaps), 0.7) == (2, 7)
    assert danger(np.array([np.nan, np.nan]), 0.7) == (0, 0)
    n = len(gaps)
    m, _ = compute_metrics(run_data([0.1] * n, [0.0] * n, gaps=gaps, reference=0.1),
                           {"safety": {"d_safe": 0.7}})
    assert m["near_misses"] == 2 and m["time_in_danger"] == pytest.approx(7 * DT)
    assert m["clearance_dynamic_min"] == -0.1 and m["clearance_dynamic_mean"] == pytest.approx(np.mean(gaps))


def test_cusps_and_oscillations():
    # 10 steps forward at 0.5 m/s, a half turn in place (pi in 10 steps), 5 steps on: one reversal
    v = [0.5] * 10 + [0.0] * 10 + [0.5] * 5
    w = [0.0] * 10 + [math.pi / (10 * DT)] * 10 + [0.0] * 5
    m, _ = compute_metrics(run_data(v, w, reference=1.0))
    assert m["cusps"] == 1 and m["oscillations"] == 0
    # turning faster than 0.05 rad/s: +, -, (0.02 is straight), +, -, -: three changes of side
    w = [0.1, -0.1, 0.02, 0.1, -0.2, 0.0, -0.3]
    m, _ = compute_metrics(run_data([0.3] * len(w), w, reference=1.0))
    assert m["oscillations"] == 3 and m["cusps"] == 0
    m, _ = compute_metrics(run_data([0.3] * len(w), w, reference=1.0), {"smoothness": {"oscillation_threshold": 0.15}})
    assert m["oscillations"] == 0  # only -0.2 and -0.3 turn faster than 0.15 rad/s: one side


def test_what_a_record_lacks_is_named():
    from dataclasses import replace

    from eadfa_cli.metrics import MissingRunData

    full = run_data([0.5] * 5, [0.0] * 5, reference=0.5)
    lacking = replace(full, w=None)
    with pytest.raises(MissingRunData, match=r"lacks steps\.w, which the 'smoothness' metrics need"):
        compute_metrics(lacking)
    values, _ = compute_metrics(lacking, names=["spl", "ttc_min"])  # these need no w
    assert set(values) >= {"spl", "ttc_min"} and "jerk_max" not in values
    no_goal = replace(full, target=None)
    with pytest.raises(MissingRunData, match=r"lacks config\.goal"):
        compute_metrics(no_goal, names=["spl"])


def test_the_ttc_horizon_prunes_only_pairs_that_cannot_touch_within_it():
    rng = np.random.default_rng(1)
    d, u, h = rng.uniform(-8, 8, (5000, 2)), rng.uniform(-2, 2, (5000, 2)), rng.uniform(0.1, 1.0, 5000)
    full, pruned = time_to_collision(d, u, h, 0.4), time_to_collision(d, u, h, 0.4, horizon=3.0)
    assert (full < 3.0).sum() > 100  # the sample has pairs within the horizon
    assert np.array_equal(np.minimum(full, 3.0), np.minimum(pruned, 3.0))
