"""The DWA rollout kernel (SPEC §4, §6) against its brute-force twin, and its behaviour."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference_dwa as ref
from conftest import random_occ

from eadfa_cli.kernels import clearance as cl
from eadfa_cli.kernels import rollout as ro
from eadfa_cli.kernels.layouts import OBSTACLE_STATE, WINDOW, one
from eadfa_cli.maps import clearance_field
from eadfa_cli.types import Grid

DEG = math.pi / 180.0
PAPER = dict(v_min=0.0, v_max=0.8, w_max=40 * DEG, a_v=0.2, a_w=50 * DEG, v_res=0.01, w_res=1 * DEG)
FIELDS = ("v", "w", "end", "end_gap", "min_gap", "static_gap", "dynamic_gap", "first_contact", "traj")


def squares(obstacles):
    """(x, y, vx, vy, half[, disc]) tuples as the kernels' OBSTACLE_STATE array (fields by name)."""
    out = np.zeros(len(obstacles), OBSTACLE_STATE)
    for i, o in enumerate(obstacles):
        for name, value in zip(("x", "y", "vx", "vy", "half", "disc"), o):
            out[i][name] = value
    return out


def circles_of(radius, circles):
    """The cover circles: the given ones, or a disc of ``radius`` at the origin."""
    return np.array(circles if circles is not None else [(0.0, 0.0, radius)], dtype=np.float64).reshape(-1, 3)


def field_of(occ, res, ox, oy):
    return clearance_field(Grid(occ=occ, res=res, origin=(ox, oy)))


def run(occ, res, ox, oy, state, limits, dt, predict_time, radius, cap, obstacles=(), mode=0,
        want_traj=True, circles=None):
    """The kernel on a disc of ``radius`` (or ``circles``) whose clearances saturate at ``cap``
    (the disc's; the gap saturates at cap - radius)."""
    lim = {"v_samples": 0, "w_samples": 0, "max_turn": 0.0, "max_squares": 64, **limits}
    window = one(WINDOW, **lim, dt=dt, predict_time=predict_time, gap_cap=cap - radius)
    cands, traj = ro.dwa_rollouts(occ, field_of(occ, res, ox, oy), res, ox, oy, window, circles_of(radius, circles),
                                  *state, squares(obstacles), mode, want_traj, np.zeros((0, 1, 2)))
    out = {k: np.ascontiguousarray(cands[k]) for k in FIELDS if k in cands.dtype.names}
    out["end"] = np.column_stack([cands["end_x"], cands["end_y"], cands["end_theta"]])
    out["traj"] = traj
    return out


def twin(occ, res, ox, oy, state, limits, dt, predict_time, radius, cap, obstacles=(), mode=0, circles=None,
         use_field=False):
    field = field_of(occ, res, ox, oy).tolist() if use_field else None
    rows = ref.rollouts(occ.tolist(), res, ox, oy, state, limits, dt, predict_time,
                        [tuple(c) for c in circles_of(radius, circles)], cap - radius,
                        [tuple(o) for o in obstacles], mode, field)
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


def gathered(occ, res, ox, oy, x, y, v_abs, n, dt, circ, gap_cap, max_squares):
    """The kernel's static squares for a rollout from (x, y): ``local_squares`` out to the
    kernel's ``gather_limit`` (the robot's cover circles ``circ``, their gaps capped at gap_cap)."""
    caps = [r + gap_cap for _, _, r in circ]
    offsets = np.array([math.hypot(cx, cy) for cx, cy, _ in circ])
    ext = max(off + c for off, c in zip(offsets, caps))
    half = cl.poses_half_side(x, y, v_abs, dt, n, offsets, v_abs * dt)
    limit = cl.gather_limit(x, y, half, cl.field_upper(field_of(occ, res, ox, oy), res, ox, oy, x, y), max(caps))
    return cl.local_squares(occ, res, ox, oy, x, y, v_abs, n, dt, ext, max_squares, limit)


def scan_path_used(case):
    """True when the kernel reads the clearance field for this case instead of its local square list."""
    vs = ro.window_samples(case["state"][3], case["limits"]["v_min"], case["limits"]["v_max"],
                           case["limits"]["a_v"], case["dt"], case["limits"]["v_res"])
    v_abs = float(np.max(np.abs(vs)))
    n = ro.n_poses(case["predict_time"], case["dt"])
    _near, m, _reach = gathered(case["occ"], case["res"], case["ox"], case["oy"], case["state"][0], case["state"][1],
                                v_abs, n, case["dt"], circles_of(case["radius"], case.get("circles")),
                                case["cap"] - case["radius"], 64)
    return m < 0


@pytest.mark.parametrize("seed", range(36))
def test_kernel_matches_twin_on_random_cases(seed):
    case = random_case(seed)
    assert_same(run(**case), twin(**case))


@pytest.mark.parametrize("seed", range(6))
def test_kernel_matches_twin_when_reading_the_field(seed):
    # fine, dense maps: too many squares nearby for the list, so each pose reads the field
    case = random_case(1000 + seed)
    rng = np.random.default_rng(seed)
    case.update(res=0.1, occ=random_occ(rng, 30, 30, 0.35), ox=0.0, oy=0.0, cap=case["radius"] + 0.3)
    case["limits"].update(v_max=0.8, v_res=0.05, w_res=10 * DEG)  # few candidates: slow twin
    case.update(dt=0.1, predict_time=2.0)
    case["state"] = (1.4 + float(rng.uniform(0, 0.2)), 1.5, *case["state"][2:])
    case["obstacles"] = [(1.0, 1.5, 0.3, -0.2, 0.2)]
    assert scan_path_used(case)
    assert_same(run(**case), twin(**case, use_field=True))


def with_discs(case, seed):
    """The case with every other moving obstacle a disc (radius = its half side), and at least two."""
    rng = np.random.default_rng(seed)
    sx, sy = case["state"][:2]
    extra = [(sx + float(rng.uniform(-2, 2)), sy + float(rng.uniform(-2, 2)), float(rng.uniform(-0.8, 0.8)),
              float(rng.uniform(-0.8, 0.8)), float(rng.uniform(0.1, 0.5))) for _ in range(2)]
    case["obstacles"] = [(*o[:5], k % 2 == 0) for k, o in enumerate(list(case["obstacles"]) + extra)]
    case["mode"] = 1 + seed % 2
    return case


@pytest.mark.parametrize("seed", range(6))
def test_kernel_matches_twin_with_discs(seed):
    case = with_discs(random_case(5000 + seed), seed)
    assert_same(run(**case), twin(**case))
    assert_bitwise(run(**case), scalar_loop(**case))


def test_field_clearance_is_a_lower_bound_exact_at_cell_centres():
    rng = np.random.default_rng(7)
    for _ in range(100):
        rows, cols = int(rng.integers(2, 12)), int(rng.integers(2, 12))
        res = float(rng.choice([1.0, 0.3, 0.05]))
        occ = random_occ(rng, rows, cols, 0.3)
        field = field_of(occ, res, 0.0, 0.0)
        for _ in range(20):
            px, py = rng.uniform(-0.2, cols * res + 0.2), rng.uniform(-0.2, rows * res + 0.2)
            exact = ref.static_clearance(occ.tolist(), res, 0.0, 0.0, px, py)
            low = cl.field_clearance(field, res, 0.0, 0.0, px, py, 1e9)
            assert low == pytest.approx(ref.field_clearance(field.tolist(), res, 0.0, 0.0, px, py), abs=1e-12)
            assert low <= exact + 1e-12 and low >= exact - math.sqrt(2) * res - 1e-12
        c, r = int(rng.integers(cols)), int(rng.integers(rows))
        centre = ((c + 0.5) * res, (r + 0.5) * res)
        assert cl.field_clearance(field, res, 0.0, 0.0, *centre, 1e9) == pytest.approx(
            ref.static_clearance(occ.tolist(), res, 0.0, 0.0, *centre), abs=1e-12)


def scalar_loop(occ, res, ox, oy, state, limits, dt, predict_time, radius, cap, obstacles=(), mode=0, circles=None):
    """The kernel's outputs from the plain per-candidate, per-pose, per-circle loop over its
    per-point helpers (the kernel before it was vectorised): the vectorised kernel must match it
    to the last bit."""
    from eadfa_cli.kernels.geometry import border_dist

    circ = circles_of(radius, circles)
    gap_cap = cap - radius
    x, y, theta, v_c, w_c = state
    vs = ro.window_samples(v_c, limits["v_min"], limits["v_max"], limits["a_v"], dt, limits["v_res"])
    ws = ro.window_samples(w_c, -limits["w_max"], limits["w_max"], limits["a_w"], dt, limits["w_res"])
    n = ro.n_poses(predict_time, dt)
    max_turn = limits.get("max_turn", 0.0)
    rows, cols = occ.shape
    field = field_of(occ, res, ox, oy)
    v_abs = float(np.max(np.abs(vs)))
    caps = [r + gap_cap for _, _, r in circ]
    near, m, reach = gathered(occ, res, ox, oy, x, y, v_abs, n, dt, circ, gap_cap, limits.get("max_squares", 64))
    dyn = cl.nearby_dynamic(x, y, reach, n * dt, squares(obstacles), mode, np.zeros((0, 1, 2)))
    use_dyn = mode != 0 and dyn.shape[0] > 0
    out = {k: [] for k in FIELDS}
    for v in vs:
        for w in ws:
            px, py, th = x, y, theta
            traj = [(px, py, th)]
            s_min = [c for c in caps]
            d_min = [c for c in caps]
            ds = list(caps)
            dd = list(caps)
            first = -1
            n_w = ro.turn_poses(w, dt, n, max_turn)
            for j in range(1, n + 1):
                if j > n_w:  # stopped: it stays at its last pose
                    traj.append((px, py, th))
                    continue
                px += v * dt * math.cos(th)
                py += v * dt * math.sin(th)
                th += w * dt
                traj.append((px, py, th))
                hit = False
                for k, (ccx, ccy, r) in enumerate(circ):
                    if ccx == 0.0 and ccy == 0.0:
                        qx, qy = px, py
                    else:
                        qx = px + (ccx * math.cos(th) - ccy * math.sin(th))
                        qy = py + (ccx * math.sin(th) + ccy * math.cos(th))
                    if m >= 0:
                        q = min(caps[k], border_dist(qx, qy, ox, oy, cols * res, rows * res))
                        ds[k] = cl.squares_clearance(near, qx, qy, q)
                    else:
                        ds[k] = cl.field_clearance(field, res, ox, oy, qx, qy, caps[k])
                    s_min[k] = min(s_min[k], ds[k])
                    if use_dyn:
                        dd[k] = cl.dynamic_clearance(qx, qy, j * dt if mode == 2 else 0.0, dyn, caps[k])
                        d_min[k] = min(d_min[k], dd[k])
                    hit = hit or min(ds[k], dd[k]) <= r
                if first < 0 and hit:
                    first = j
            rs = [r for _, _, r in circ]
            vals = (v, w, (px, py, th), min(min(a, b, c) - r for a, b, c, r in zip(ds, dd, caps, rs)),
                    min(min(a, b) - r for a, b, r in zip(s_min, d_min, rs)), min(a - r for a, r in zip(s_min, rs)),
                    min(b - r for b, r in zip(d_min, rs)), first, traj)
            for key, val in zip(FIELDS, vals):
                out[key].append(val)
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
        z = cl.sqrt_le_bound(float(r))
        assert math.sqrt(z) <= r < math.sqrt(np.nextafter(z, math.inf))
    assert cl.sqrt_le_bound(-0.1) < 0.0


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
        k = cl._prune(sq, m, xlo, xhi, ylo, yhi, cap, keep, math.inf, np.empty(m))
        px, py = rng.uniform(xlo, xhi, 50), rng.uniform(ylo, yhi, 50)
        px[:4], py[:4] = [xlo, xhi, xlo, xhi], [ylo, ylo, yhi, yhi]  # the corners too
        for a, b in zip(px, py):
            q = min(cap, 2.0 * cap * rng.random())
            assert cl.squares_clearance(sq[keep[:k]], a, b, q) == cl.squares_clearance(sq, a, b, q)


def _cell_boxes(occ, res, ox, oy):
    r, c = np.nonzero(occ)
    return np.stack([ox + c * res, oy + r * res, ox + (c + 1) * res, oy + (r + 1) * res], axis=1)


def test_field_upper_bounds_the_clearance_from_above_by_at_most_a_cell_diagonal():
    rng = np.random.default_rng(12)
    for res, ox, oy in ((0.05, -1.3, 2.0), (1.0, 0.0, 0.0)):
        occ = random_occ(rng, 23, 31, 0.15)
        field, sq = field_of(occ, res, ox, oy), _cell_boxes(occ, res, ox, oy)
        w, h = 31 * res, 23 * res
        for px, py in zip(rng.uniform(ox, ox + w, 400), rng.uniform(oy, oy + h, 400)):
            exact = min(cl.squares_clearance(sq, px, py, math.inf), px - ox, ox + w - px, py - oy, oy + h - py)
            ub = cl.field_upper(field, res, ox, oy, px, py)
            assert exact - 1e-12 <= ub <= exact + math.sqrt(2.0) * res + 1e-12
    assert cl.field_upper(field, res, ox, oy, ox - 0.01, oy + 0.5) == math.inf  # off the map


def test_prune_with_the_field_bound_keeps_every_square_that_can_be_nearest():
    """The rollouts' per-pose search: squares kept by ``_prune`` with ``field_upper`` at the pose
    box's centre give the same clearance, to the bit, as all the map's squares and its border."""
    rng = np.random.default_rng(13)
    res, ox, oy = 0.05, 0.4, -0.7
    occ = random_occ(rng, 60, 60, 0.08)
    field, sq = field_of(occ, res, ox, oy), _cell_boxes(occ, res, ox, oy)
    side = 60 * res
    keep, d2s = np.empty(len(sq), np.int64), np.empty(len(sq))
    for _ in range(300):
        xlo, ylo = ox + rng.uniform(0, side - 0.5, 2) + [0, oy - ox]
        xhi, yhi = xlo + rng.uniform(0, 0.5), ylo + rng.uniform(0, 0.5)
        cap = float(rng.uniform(0.05, 1.5))
        ub = cl.field_upper(field, res, ox, oy, 0.5 * (xlo + xhi), 0.5 * (ylo + yhi))
        k = cl._prune(sq, len(sq), xlo, xhi, ylo, yhi, cap, keep, ub, d2s)
        for a, b in zip(rng.uniform(xlo, xhi, 30), rng.uniform(ylo, yhi, 30)):
            q = min(cap, a - ox, ox + side - a, b - oy, oy + side - b)
            assert cl.squares_clearance(sq[keep[:k]], a, b, q) == cl.squares_clearance(sq, a, b, q)


def test_pose_box_holds_every_pose():
    for seed in range(20):
        case = random_case(5000 + seed)
        out = run(**case)
        lim = case["limits"]
        vs = ro.window_samples(case["state"][3], lim["v_min"], lim["v_max"], lim["a_v"], case["dt"], lim["v_res"])
        nv = vs.size
        nw = out["v"].size // nv
        steps = vs * case["dt"]
        iv_lo, iv_hi = int(np.argmin(steps)), int(np.argmax(steps))
        for j in range(1, out["traj"].shape[1]):
            # the kernel's working order is w-major (k = iw*nv + iv); traj rows are v-major
            px = np.ascontiguousarray(out["traj"][:, j, 0].reshape(nv, nw).T.ravel())
            py = np.ascontiguousarray(out["traj"][:, j, 1].reshape(nv, nw).T.ravel())
            xlo, xhi, ylo, yhi = cl._pose_box(px, py, nv, iv_lo, iv_hi, 0.0, 0.0, 0, nw)
            slack = 1e-12 * (1 + abs(px).max() + abs(py).max())  # far below the kernel's margins
            assert px.min() >= xlo - slack and px.max() <= xhi + slack
            assert py.min() >= ylo - slack and py.max() <= yhi + slack


@pytest.mark.parametrize("seed", range(6))
def test_gathering_the_squares_no_farther_than_the_nearest_obstacle_allows_changes_no_clearance(seed):
    """With a large gap cap (a baseline DWA's 5 m) the kernel gathers the static squares out to
    ``gather_limit`` (its nearest obstacle and the poses' box), not out to the cap: the gaps must
    still be those of the exact twin, which measures every cell, and of the cap where nothing is
    nearer. The cases are built so that the bound binds (it is well inside the rollouts' reach)."""
    rng = np.random.default_rng(100 + seed)
    rows = cols = 48
    res = 0.25
    occ = random_occ(rng, rows, cols, 0.04)
    occ[20:28, 26] = 1  # a wall 0.5-1 m from the start, so the nearest obstacle is close
    limits = dict(v_min=0.0, v_max=0.5, w_max=40 * DEG, a_v=0.5, a_w=60 * DEG, v_res=0.05, w_res=8 * DEG)
    state = (6.1 + float(rng.uniform(-0.1, 0.1)), 6.0 + float(rng.uniform(-0.3, 0.3)),
             float(rng.uniform(-math.pi, math.pi)), 0.3, 0.0)
    radius = 0.2
    case = dict(occ=occ, res=res, ox=0.0, oy=0.0, state=state, limits=limits, dt=0.1, predict_time=1.0,
                radius=radius, cap=radius + 5.0, mode=0)
    v_abs = 0.35
    n = ro.n_poses(1.0, 0.1)
    half = cl.poses_half_side(state[0], state[1], v_abs, 0.1, n, np.zeros(1), v_abs * 0.1)
    limit = cl.gather_limit(state[0], state[1], half, cl.field_upper(field_of(occ, res, 0.0, 0.0), res, 0.0, 0.0,
                                                                     state[0], state[1]), radius + 5.0)
    reach = v_abs * 0.1 * n + radius + 5.0
    assert limit < 0.6 * reach  # the bound is what limits the gather here
    near_all, m_all, _ = cl.local_squares(occ, res, 0.0, 0.0, state[0], state[1], v_abs, n, 0.1, radius + 5.0, 4096,
                                          math.inf)
    near_lim, m_lim, _ = cl.local_squares(occ, res, 0.0, 0.0, state[0], state[1], v_abs, n, 0.1, radius + 5.0, 4096,
                                          limit)
    assert 0 < m_lim < m_all  # fewer squares gathered...
    assert_same(run(**case), twin(**case))  # ...and the same gaps as measuring every cell
