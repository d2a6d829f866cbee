"""The DWA rollout kernel (SPEC §4, §6) against its brute-force twin, and its behaviour."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference_dwa as ref
from conftest import random_occ

from eadfa_cli.kernels import rollout as ro
from eadfa_cli.kernels.layouts import OBSTACLE_STATE, WINDOW, one

DEG = math.pi / 180.0
PAPER = dict(v_min=0.0, v_max=0.8, w_max=40 * DEG, a_v=0.2, a_w=50 * DEG, v_res=0.01, w_res=1 * DEG)
FIELDS = ("v", "w", "end", "end_gap", "min_gap", "static_gap", "dynamic_gap", "first_contact", "traj")


def squares(obstacles):
    """(x, y, vx, vy, half) tuples as the kernels' OBSTACLE_STATE array."""
    out = np.zeros(len(obstacles), OBSTACLE_STATE)
    for i, o in enumerate(obstacles):
        out[i] = tuple(o)
    return out


def run(occ, res, ox, oy, state, limits, dt, predict_time, radius, cap, obstacles=(), mode=0,
        want_traj=True):
    window = one(WINDOW, **limits, dt=dt, predict_time=predict_time, radius=radius, cap=cap)
    cands, traj = ro.dwa_rollouts(occ, res, ox, oy, window, *state, squares(obstacles), mode, want_traj)
    out = {k: np.ascontiguousarray(cands[k]) for k in FIELDS if k in cands.dtype.names}
    out["end"] = np.column_stack([cands["end_x"], cands["end_y"], cands["end_theta"]])
    out["traj"] = traj
    return out


def twin(occ, res, ox, oy, state, limits, dt, predict_time, radius, cap, obstacles=(), mode=0):
    rows = ref.rollouts(occ.tolist(), res, ox, oy, state, limits, dt, predict_time, radius, cap,
                        [tuple(o) for o in obstacles], mode)
    return {k: np.array([r[k] for r in rows]) for k in FIELDS}


def random_case(seed):
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(5, 15)), int(rng.integers(5, 15))
    res = float(rng.choice([1.0, 0.5, 0.25]))
    ox, oy = float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3))
    occ = random_occ(rng, rows, cols, float(rng.uniform(0.03, 0.25)))
    v_max = float(rng.uniform(0.3, 1.0))
    v_min = float(rng.choice([0.0, -0.2]))
    w_max = float(rng.uniform(10, 60)) * DEG
    dt = float(rng.choice([0.1, 0.2]))
    limits = dict(v_min=v_min, v_max=v_max, w_max=w_max,
                  a_v=float(rng.uniform(0.05, 0.5)), a_w=float(rng.uniform(10, 80)) * DEG,
                  v_res=float(rng.uniform(0.01, 0.05)), w_res=float(rng.uniform(2, 8)) * DEG)
    # states sometimes at a limit, so the window clips on one side
    v_c = float(rng.choice([v_min, v_max, rng.uniform(v_min, v_max)]))
    w_c = float(rng.choice([-w_max, w_max, rng.uniform(-w_max, w_max)]))
    # mostly from inside a free cell, sometimes from anywhere (in a wall, off the map)
    free = np.argwhere(occ == 0)
    if free.size and rng.random() < 0.85:
        r, c = free[rng.integers(len(free))]
        px, py = ox + (c + rng.uniform(0.2, 0.8)) * res, oy + (r + rng.uniform(0.2, 0.8)) * res
    else:
        px, py = ox + rng.uniform(-0.5, cols * res + 0.5), oy + rng.uniform(-0.5, rows * res + 0.5)
    state = (float(px), float(py), float(rng.uniform(-math.pi, math.pi)), v_c, w_c)
    k = int(rng.integers(0, 5))
    obstacles = [(state[0] + float(rng.uniform(-3, 3)), state[1] + float(rng.uniform(-3, 3)),
                  float(rng.uniform(-0.8, 0.8)), float(rng.uniform(-0.8, 0.8)),
                  float(rng.uniform(0.1, 0.5))) for _ in range(k)]
    radius = float(rng.uniform(0.05, 0.3)) * res
    cap = radius + float(rng.uniform(0.2, 3.0))
    return dict(occ=occ, res=res, ox=ox, oy=oy, state=state, limits=limits, dt=dt,
                predict_time=float(rng.uniform(0.5, 2.0)), radius=radius, cap=cap,
                obstacles=obstacles, mode=int(rng.integers(0, 3)))


def assert_same(got, want):
    assert got["v"].shape == want["v"].shape  # same candidates, same order
    assert got["traj"].shape == want["traj"].shape
    for k in FIELDS:
        if k == "first_contact":
            np.testing.assert_array_equal(got[k], want[k])
        else:
            np.testing.assert_allclose(got[k], want[k], rtol=0, atol=1e-9, err_msg=k)


def scan_path_used(case):
    """True when the kernel scans cells for this case instead of using its local square list."""
    vs = ro.window_samples(case["state"][3], case["limits"]["v_min"], case["limits"]["v_max"],
                           case["limits"]["a_v"], case["dt"], case["limits"]["v_res"])
    v_abs = float(np.max(np.abs(vs)))
    n = ro.n_poses(case["predict_time"], case["dt"])
    _near, m, _reach = ro.local_squares(case["occ"], case["res"], case["ox"], case["oy"],
                                        case["state"][0], case["state"][1], v_abs, n,
                                        case["dt"], case["cap"])
    return m < 0


@pytest.mark.parametrize("seed", range(36))
def test_kernel_matches_twin_on_random_cases(seed):
    case = random_case(seed)
    assert_same(run(**case), twin(**case))


@pytest.mark.parametrize("seed", range(6))
def test_kernel_matches_twin_when_scanning_cells(seed):
    # fine, dense maps: too many squares nearby for the list, so each pose scans cells
    case = random_case(1000 + seed)
    rng = np.random.default_rng(seed)
    case.update(res=0.1, occ=random_occ(rng, 30, 30, 0.35), ox=0.0, oy=0.0, cap=case["radius"] + 0.3)
    case["limits"].update(v_max=0.8, v_res=0.05, w_res=10 * DEG)  # few candidates: slow twin
    case.update(dt=0.1, predict_time=2.0)
    case["state"] = (1.4 + float(rng.uniform(0, 0.2)), 1.5, *case["state"][2:])
    case["obstacles"] = [(1.0, 1.5, 0.3, -0.2, 0.2)]
    assert scan_path_used(case)
    assert_same(run(**case), twin(**case))


def test_static_clearance_scan_matches_brute_force():
    rng = np.random.default_rng(7)
    for _ in range(200):
        rows, cols = int(rng.integers(2, 12)), int(rng.integers(2, 12))
        res = float(rng.choice([1.0, 0.3]))
        occ = random_occ(rng, rows, cols, 0.3)
        px, py = rng.uniform(-0.5, cols * res + 0.5), rng.uniform(-0.5, rows * res + 0.5)
        cap = float(rng.uniform(0.1, 4.0))
        want = min(cap, ref.static_clearance(occ.tolist(), res, 0.0, 0.0, px, py))
        assert ro.static_clearance(occ, res, 0.0, 0.0, px, py, cap) == pytest.approx(want, abs=1e-12)


def scalar_loop(occ, res, ox, oy, state, limits, dt, predict_time, radius, cap, obstacles=(), mode=0):
    """The kernel's outputs from the plain per-candidate, per-pose loop over its per-pose helpers
    (the kernel before it was vectorised): the vectorised kernel must match it to the last bit."""
    from eadfa_cli.kernels.geometry import border_dist

    x, y, theta, v_c, w_c = state
    vs = ro.window_samples(v_c, limits["v_min"], limits["v_max"], limits["a_v"], dt, limits["v_res"])
    ws = ro.window_samples(w_c, -limits["w_max"], limits["w_max"], limits["a_w"], dt, limits["w_res"])
    n = ro.n_poses(predict_time, dt)
    rows, cols = occ.shape
    d0 = ro.static_clearance(occ, res, ox, oy, x, y, cap)
    v_abs = float(np.max(np.abs(vs)))
    near, m, reach = ro.local_squares(occ, res, ox, oy, x, y, v_abs, n, dt, cap)
    dyn = ro.nearby_dynamic(x, y, reach, n * dt, squares(obstacles), mode)
    use_dyn = mode != 0 and dyn.shape[0] > 0
    out = {k: [] for k in FIELDS}
    for v in vs:
        for w in ws:
            px, py, th = x, y, theta
            traj = [(px, py, th)]
            s_min = d_min = ds = dd = cap
            first = -1
            for j in range(1, n + 1):
                px += v * dt * math.cos(th)
                py += v * dt * math.sin(th)
                th += w * dt
                traj.append((px, py, th))
                q = cap if j == n else s_min
                if m >= 0:
                    q = min(q, border_dist(px, py, ox, oy, cols * res, rows * res))
                    ds = ro.squares_clearance(near, px, py, q)
                else:
                    q = min(q, d0 + math.hypot(px - x, py - y) + 1e-9)
                    ds = ro.static_clearance(occ, res, ox, oy, px, py, q)
                s_min = min(s_min, ds)
                if use_dyn:
                    dd = ro.dynamic_clearance(px, py, j * dt if mode == 2 else 0.0, dyn, cap)
                    d_min = min(d_min, dd)
                if first < 0 and min(ds, dd) <= radius:
                    first = j
            for k, val in zip(FIELDS, (v, w, (px, py, th), min(ds, dd, cap) - radius, min(s_min, d_min) - radius,
                                       s_min - radius, d_min - radius, first, traj)):
                out[k].append(val)
    return {k: np.array(val, np.int64 if k == "first_contact" else float) for k, val in out.items()}


def assert_bitwise(got, want):
    for k in FIELDS:
        assert got[k].shape == want[k].shape, k
        np.testing.assert_array_equal(got[k].view(np.uint8) if got[k].size else got[k],
                                      want[k].view(np.uint8) if want[k].size else want[k], err_msg=k)


@pytest.mark.parametrize("seed", range(24))
def test_kernel_is_bit_identical_to_the_per_pose_loop(seed):
    # the vectorised loop, the pruned square lists and the square-root-free minima change no bit
    case = random_case(3000 + seed)
    rng = np.random.default_rng(seed)
    if seed % 4 == 1:  # far from the origin: rounding margins at large coordinates
        off = float(rng.choice([1e4, -2e5]))
        case.update(ox=case["ox"] + off, oy=case["oy"] + off)
        case["state"] = (case["state"][0] + off, case["state"][1] + off, *case["state"][2:])
        case["obstacles"] = [(o[0] + off, o[1] + off, *o[2:]) for o in case["obstacles"]]
    elif seed % 4 == 2:  # many moving squares, some of them repeated
        sx, sy = case["state"][:2]
        case["obstacles"] = [(sx + float(rng.uniform(-3, 3)), sy + float(rng.uniform(-3, 3)),
                              float(rng.uniform(-0.8, 0.8)), float(rng.uniform(-0.8, 0.8)), 0.3)
                             for _ in range(30)] * 2
        case["mode"] = 1 + seed % 2
    elif seed % 4 == 3:  # a fine, dense map: the cell scan instead of the list
        case.update(res=0.1, occ=random_occ(rng, 30, 30, 0.35), ox=0.0, oy=0.0, cap=case["radius"] + 0.3,
                    dt=0.1, predict_time=2.0)
        case["limits"].update(v_max=0.8, v_res=0.05, w_res=10 * DEG)
        case["state"] = (1.4 + float(rng.uniform(0, 0.2)), 1.5, *case["state"][2:])
        assert scan_path_used(case)
    assert_bitwise(run(**case), scalar_loop(**case))


def test_sqrt_le_bound_is_the_exact_threshold():
    rng = np.random.default_rng(3)
    rs = np.concatenate([rng.uniform(0, 3, 2000), 10.0 ** rng.uniform(-300, 150, 500), [0.0, 0.4, 1.0, 5e-324]])
    for r in rs:
        z = ro.sqrt_le_bound(float(r))
        assert math.sqrt(z) <= r < math.sqrt(np.nextafter(z, math.inf))
    assert ro.sqrt_le_bound(-0.1) < 0.0


def test_prune_keeps_every_square_that_can_be_nearest():
    rng = np.random.default_rng(11)
    for _ in range(300):
        m = int(rng.integers(0, 40))
        x0, y0 = rng.uniform(-5, 5, m), rng.uniform(-5, 5, m)
        sq = np.stack([x0, y0, x0 + rng.uniform(0, 2, m), y0 + rng.uniform(0, 2, m)], axis=1)
        xlo, ylo = rng.uniform(-3, 3, 2)
        xhi, yhi = xlo + rng.uniform(0, 2), ylo + rng.uniform(0, 2)
        cap = float(rng.uniform(0.2, 6.0))
        keep = np.empty(m, np.int64)
        k = ro._prune(sq, m, xlo, xhi, ylo, yhi, cap, keep)
        px, py = rng.uniform(xlo, xhi, 50), rng.uniform(ylo, yhi, 50)
        px[:4], py[:4] = [xlo, xhi, xlo, xhi], [ylo, ylo, yhi, yhi]  # the corners too
        for a, b in zip(px, py):
            q = min(cap, 2.0 * cap * rng.random())
            assert ro.squares_clearance(sq[keep[:k]], a, b, q) == ro.squares_clearance(sq, a, b, q)


def test_pose_box_holds_every_pose():
    for seed in range(20):
        case = random_case(5000 + seed)
        out = run(**case)
        lim = case["limits"]
        vs = ro.window_samples(case["state"][3], lim["v_min"], lim["v_max"], lim["a_v"], case["dt"], lim["v_res"])
        nw = out["v"].size // vs.size
        steps = vs * case["dt"]
        i_lo, i_hi = int(np.argmin(steps)) * nw, int(np.argmax(steps)) * nw
        for j in range(1, out["traj"].shape[1]):
            px, py = np.ascontiguousarray(out["traj"][:, j, 0]), np.ascontiguousarray(out["traj"][:, j, 1])
            xlo, xhi, ylo, yhi = ro._pose_box(px, py, nw, i_lo, i_hi, 0.0, 0.0)
            slack = 1e-12 * (1 + abs(px).max() + abs(py).max())  # far below the kernel's margins
            assert px.min() >= xlo - slack and px.max() <= xhi + slack
            assert py.min() >= ylo - slack and py.max() <= yhi + slack


# --- the window -------------------------------------------------------------------------------


def test_window_at_v_max_stays_below_it_and_includes_both_ends():
    vs = ro.window_samples(0.8, 0.0, 0.8, 0.2, 0.1, 0.01)
    assert vs.max() == 0.8 and vs.min() == pytest.approx(0.78)
    np.testing.assert_allclose(vs, [0.78, 0.79, 0.8], atol=1e-12)
    assert np.all(vs <= 0.8)


def test_window_clipped_at_v_min_starts_exactly_there():
    vs = ro.window_samples(0.01, 0.0, 0.8, 0.2, 0.1, 0.01)  # v_c - a_v*dt = -0.01 < v_min
    assert vs[0] == 0.0 and vs[-1] == pytest.approx(0.03)
    np.testing.assert_allclose(vs, [0.0, 0.01, 0.02, 0.03], atol=1e-12)


def test_window_appends_the_upper_end_when_the_step_does_not_divide_it():
    vs = ro.window_samples(0.0125, 0.0, 0.8, 0.125, 0.1, 0.01)  # [0, 0.025]
    np.testing.assert_allclose(vs, [0.0, 0.01, 0.02, 0.025], atol=1e-12)
    assert vs[-1] == 0.025


def test_turn_window_is_symmetric_at_the_paper_sampling():
    ws = ro.window_samples(0.0, -PAPER["w_max"], PAPER["w_max"], PAPER["a_w"], 0.1, PAPER["w_res"])
    assert ws.size == 11  # +-5 deg/s at 1 deg/s
    assert ws[5] == 0.0  # an exactly straight candidate, not -5 deg + 5 * 1 deg
    np.testing.assert_allclose(ws, -ws[::-1], atol=1e-12)
    assert ws[0] == pytest.approx(-5 * DEG) and ws[-1] == pytest.approx(5 * DEG)
    assert np.all(np.diff(ws) > 0)


def test_turn_window_clipped_at_w_max():
    w_max = PAPER["w_max"]
    ws = ro.window_samples(w_max, -w_max, w_max, PAPER["a_w"], 0.1, PAPER["w_res"])
    assert ws[-1] == w_max and np.all(ws <= w_max) and ws[0] == pytest.approx(w_max - 5 * DEG)


def test_state_outside_the_limits_gives_the_nearest_reachable_value():
    np.testing.assert_allclose(ro.window_samples(1.0, 0.0, 0.8, 0.2, 0.1, 0.01), [0.98])
    np.testing.assert_allclose(ro.window_samples(-0.5, 0.0, 0.8, 0.2, 0.1, 0.01), [-0.48])


def test_candidates_are_the_window_product_v_outer_w_inner():
    occ = np.zeros((10, 10), np.uint8)
    out = run(occ, 1.0, 0.0, 0.0, (5.0, 5.0, 0.0, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 1.5)
    vs = ro.window_samples(0.4, 0.0, 0.8, 0.2, 0.1, 0.01)
    ws = ro.window_samples(0.0, -PAPER["w_max"], PAPER["w_max"], PAPER["a_w"], 0.1, PAPER["w_res"])
    assert out["v"].size == vs.size * ws.size == 5 * 11
    np.testing.assert_array_equal(out["v"], np.repeat(vs, ws.size))
    np.testing.assert_array_equal(out["w"], np.tile(ws, vs.size))


# --- rollouts ---------------------------------------------------------------------------------


def test_pose_count_and_trajectory_layout():
    occ = np.zeros((10, 10), np.uint8)
    out = run(occ, 1.0, 0.0, 0.0, (5.0, 5.0, 0.3, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 1.5)
    assert ro.n_poses(3.0, 0.1) == 30
    assert out["traj"].shape == (55, 31, 3)
    np.testing.assert_array_equal(out["traj"][:, 0], np.tile([5.0, 5.0, 0.3], (55, 1)))
    np.testing.assert_array_equal(out["traj"][:, -1], out["end"])
    lean = run(occ, 1.0, 0.0, 0.0, (5.0, 5.0, 0.3, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 1.5, want_traj=False)
    assert lean["traj"].shape == (0, 31, 3)
    np.testing.assert_array_equal(lean["end"], out["end"])


def test_straight_rollout_end_point():
    occ = np.zeros((20, 20), np.uint8)
    th = 0.7
    out = run(occ, 1.0, 0.0, 0.0, (5.0, 6.0, th, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 1.5)
    i = int(np.flatnonzero((out["w"] == 0.0) & np.isclose(out["v"], 0.4))[0])
    np.testing.assert_allclose(out["end"][i], [5.0 + 1.2 * math.cos(th), 6.0 + 1.2 * math.sin(th), th],
                               atol=1e-12)


def test_update_moves_along_the_old_heading_then_turns():
    occ = np.zeros((20, 20), np.uint8)
    lim = dict(PAPER, v_min=0.5, v_max=0.5, w_max=1.0, a_w=0.0)
    out = run(occ, 1.0, 0.0, 0.0, (5.0, 5.0, 0.0, 0.5, 1.0), lim, 0.1, 0.1, 0.4, 1.5)
    np.testing.assert_allclose(out["end"][0], [5.05, 5.0, 0.1], atol=1e-15)  # x, y, then theta


def wall_case(v=0.5):
    occ = np.zeros((20, 20), np.uint8)
    occ[:, 12] = 1  # wall square x in [12, 13)
    lim = dict(PAPER, v_min=v, v_max=v, w_max=0.0)
    return occ, lim


def test_pose_inside_a_wall_gives_contact_at_the_right_pose():
    occ, lim = wall_case()
    out = run(occ, 1.0, 0.0, 0.0, (10.02, 10.5, 0.0, 0.5, 0.0), lim, 0.1, 4.0, 0.4, 1.5)
    assert out["v"].size == 1
    # x_j = 10.02 + 0.05 j: gap = 12 - x_j - 0.4 <= 0 first at j = 32; inside the wall from j = 40
    assert out["first_contact"][0] == 32
    assert out["traj"][0, 32, 0] - 10.02 == pytest.approx(1.6)
    assert out["end_gap"][0] == pytest.approx(-0.4) and out["min_gap"][0] == pytest.approx(-0.4)
    assert out["static_gap"][0] == pytest.approx(-0.4)
    assert out["dynamic_gap"][0] == pytest.approx(1.5 - 0.4)  # mode 0: nothing dynamic
    short = run(occ, 1.0, 0.0, 0.0, (10.02, 10.5, 0.0, 0.5, 0.0), lim, 0.1, 3.0, 0.4, 1.5)
    assert short["first_contact"][0] == -1  # ends at x = 11.52, 0.08 m clear
    assert short["min_gap"][0] == pytest.approx(12 - 11.52 - 0.4)


def test_current_pose_is_not_part_of_the_minimum():
    occ, lim = wall_case(v=-0.5)
    lim = dict(lim, v_min=-0.5)
    # start touching the wall, back away from it
    out = run(occ, 1.0, 0.0, 0.0, (11.7, 10.5, 0.0, -0.5, 0.0), lim, 0.1, 1.0, 0.4, 1.5)
    assert out["first_contact"][0] == 1  # 12 - 11.65 = 0.35 <= 0.4
    out = run(occ, 1.0, 0.0, 0.0, (11.55, 10.5, 0.0, -0.5, 0.0), lim, 0.1, 1.0, 0.4, 1.5)
    assert out["first_contact"][0] == -1  # pose 0 at 0.45 - 0.4 would count; pose 1 is at 0.5
    assert out["min_gap"][0] == pytest.approx(12 - 11.5 - 0.4)


def test_leaving_the_map_is_a_contact():
    occ = np.zeros((10, 10), np.uint8)
    lim = dict(PAPER, v_min=0.8, v_max=0.8, w_max=0.0)
    out = run(occ, 1.0, 0.0, 0.0, (8.5, 5.0, 0.0, 0.8, 0.0), lim, 0.1, 3.0, 0.4, 1.5)
    assert out["end_gap"][0] == pytest.approx(-0.4)
    assert out["first_contact"][0] == 14  # the border x = 10 is a wall: 8.5 + 0.08 j >= 9.6
    assert out["static_gap"][0] == pytest.approx(-0.4)


def test_saturation_at_the_cap_in_the_open():
    occ = np.zeros((30, 30), np.uint8)
    out = run(occ, 1.0, 0.0, 0.0, (15.0, 15.0, 0.0, 0.4, 0.0), PAPER, 0.1, 3.0, 0.4, 2.0)
    np.testing.assert_array_equal(out["end_gap"], np.full(55, 2.0 - 0.4))
    np.testing.assert_array_equal(out["min_gap"], np.full(55, 2.0 - 0.4))
    assert np.all(out["first_contact"] == -1)


# --- dynamic obstacles ------------------------------------------------------------------------


def crossing(vy):
    """A robot driving +x along y = 10 and a square ahead of it, moving at (0, vy)."""
    occ = np.zeros((20, 20), np.uint8)
    lim = dict(PAPER, v_min=0.5, v_max=0.5, w_max=0.0)
    obstacle = [(11.0, 12.0, 0.0, vy, 0.4)]  # x in [10.6, 11.4]; the robot passes x = 11 at 2 s
    return lambda mode: run(occ, 1.0, 0.0, 0.0, (10.0, 10.0, 0.0, 0.5, 0.0), lim, 0.1, 3.0, 0.4,
                            2.0, obstacle, mode)


def test_predictive_and_current_differ_for_a_moving_obstacle():
    cross = crossing(-1.0)
    now, pred, off = cross(1), cross(2), cross(0)
    # current: the square stays at y in [11.6, 12.4]; predictive: it drives through y = 10
    assert now["dynamic_gap"][0] == pytest.approx(1.6 - 0.4)
    assert pred["dynamic_gap"][0] == pytest.approx(-0.4)
    assert pred["first_contact"][0] > 0 and now["first_contact"][0] == -1
    assert pred["static_gap"][0] == now["static_gap"][0] > 0  # the contact is dynamic only
    assert off["dynamic_gap"][0] == pytest.approx(2.0 - 0.4)  # mode 0 ignores it
    np.testing.assert_array_equal(off["min_gap"], off["static_gap"])


def test_predictive_and_current_agree_for_a_standing_obstacle():
    cross = crossing(0.0)
    now, pred = cross(1), cross(2)
    for k in FIELDS:
        np.testing.assert_array_equal(now[k], pred[k])
    assert now["dynamic_gap"][0] == pytest.approx(1.6 - 0.4)


def test_dynamic_first_contact_pose():
    occ = np.zeros((20, 20), np.uint8)
    lim = dict(PAPER, v_min=0.0, v_max=0.0, w_max=0.0)
    # a standing robot, a square approaching at 1 m/s; its edge is 1.65 - t from the robot
    ob = [(12.05, 10.0, -1.0, 0.0, 0.4)]
    out = run(occ, 1.0, 0.0, 0.0, (10.0, 10.0, 0.0, 0.0, 0.0), lim, 0.1, 3.0, 0.4, 2.0, ob, 2)
    assert out["first_contact"][0] == 13  # 1.65 - t <= 0.4 from t = 1.25 s: pose 13
    assert out["dynamic_gap"][0] == pytest.approx(-0.4)
    assert out["end_gap"][0] == pytest.approx(10.0 - (12.05 - 3.0 + 0.4) - 0.4)  # it has passed
