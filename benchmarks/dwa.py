"""Benchmark 3: one DWA control step (the whole dynamic window rolled out and its clearances).

eadfa: ``eadfa_cli.kernels.rollout.dwa_rollouts`` (one call = every candidate, no trajectories, as
the simulator calls it). References, measured in the same run:

- ``numpy``: our vectorised-numpy twin of the kernel (``benchmarks/dwa_numpy.py``, written for the
  benchmark), same sampling and the same outputs (checked against the kernel in every setting);
- ``python-motion-planning`` (PyPI) ``controller.path_tracker.dwa.DWA._evaluate_trajectories``: one
  evaluation of its window (sampling, forward simulation with its ``DiffDriveRobot`` kinematic model,
  heading/velocity/ESDF-clearance scores, best pick). It knows only the static grid (no moving
  obstacles), so its figure is the same for every obstacle count.
"""

from __future__ import annotations

import gc
import math
import time

import numpy as np

from .common import COMPILE_COLUMNS, Table, Timing, compile_rows, compile_times

# 30 x 30 map at 1 m per cell, row 0 at the bottom: some blocks around the robot's start
BLOCKS = [(12, 9, 14, 16), (5, 3, 9, 5), (16, 18, 24, 20), (3, 15, 6, 22), (20, 5, 22, 12), (9, 22, 12, 26),
          (25, 24, 27, 28), (14, 1, 17, 3)]  # (col0, row0, col1, row1), inclusive-exclusive
STATE = (9.5, 11.5, 0.3, 0.4, 0.0)  # x, y, theta, v_c, w_c

COMPILE_CODE = """
import json, time
t0 = time.perf_counter()
import numpy as np
from eadfa_cli.kernels.layouts import OBSTACLE_STATE, WINDOW, one
from eadfa_cli.kernels.rollout import dwa_rollouts
occ = np.zeros((30, 30), np.uint8); occ[9:16, 12:14] = 1
window = one(WINDOW, v_min=0.0, v_max=0.8, w_max=0.698, a_v=0.2, a_w=0.873, v_res=0.01, w_res=0.01745,
             v_samples=21, w_samples=41, dt=0.1, predict_time=3.0, max_turn=0.0, gap_cap=5.0, max_squares=4096)
field = np.full(occ.shape, 1.0)
circles = np.array([[0.0, 0.0, 0.4]])
args = (occ, field, 1.0, 0.0, 0.0, window, circles, 9.5, 11.5, 0.3, 0.4, 0.0, np.zeros(0, OBSTACLE_STATE), 2, False,
        np.zeros((0, 1, 2)))
t1 = time.perf_counter()
dwa_rollouts(*args)
t2 = time.perf_counter()
dwa_rollouts(*args)
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_s": t2 - t1, "second_s": t3 - t2}))
"""


def make_map() -> np.ndarray:
    occ = np.zeros((30, 30), np.uint8)
    for c0, r0, c1, r1 in BLOCKS:
        occ[r0:r1, c0:c1] = 1
    return occ


def make_obstacles(k: int, occ: np.ndarray, seed: int = 5):
    """k moving 0.8 m squares at 0.2-0.4 m/s in random directions, centred in free cells 1.5-8 m from
    the robot (inside the rollouts' reach, so every one of them is checked)."""
    rng = np.random.default_rng(seed)
    x0, y0 = STATE[0], STATE[1]
    out = []
    while len(out) < k:
        r, a = rng.uniform(1.5, 8.0), rng.uniform(-math.pi, math.pi)
        x, y = x0 + r * math.cos(a), y0 + r * math.sin(a)
        if not (0.5 < x < 29.5 and 0.5 < y < 29.5) or occ[int(y), int(x)]:
            continue
        s, b = rng.uniform(0.2, 0.4), rng.uniform(-math.pi, math.pi)
        out.append((x, y, s * math.cos(b), s * math.sin(b), 0.4))
    from eadfa_cli.kernels.layouts import OBSTACLE_STATE

    squares = np.zeros(k, OBSTACLE_STATE)
    for i, o in enumerate(out):
        squares[i] = o
    return squares


def settings(robot, lp):
    """(label, params) for the paper's sampling and a 20 x 20 window (resolutions lowered to give
    exactly 20 samples per axis across the same accelerations)."""
    a_w = math.radians(robot.a_w_deg)
    paper = dict(v_min=robot.v_min, v_max=robot.v_max, w_max=math.radians(robot.w_max_deg), a_v=robot.a_v,
                 a_w=a_w, v_res=lp.v_res, w_res=math.radians(lp.w_res_deg), dt=lp.dt, predict_time=lp.predict_time)
    win = dict(paper, v_res=2 * robot.a_v * lp.dt / 19, w_res=2 * a_w * lp.dt / 19)
    return [("paper sampling", paper), ("20×20 window", win)]


def timed_batches(fn, runs: int, target_s: float = 0.03) -> Timing:
    """Per-call times: each of ``runs`` timed samples is a batch of calls lasting >= ``target_s``
    (sub-millisecond calls), after a warm-up that also sizes the batch."""
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-7)
    reps = max(1, int(target_s / one))
    for _ in range(reps):  # warm-up batch
        fn()
    times = []
    for _ in range(runs):
        gc.collect()
        t0 = time.perf_counter()
        for _ in range(reps):
            fn()
        times.append((time.perf_counter() - t0) / reps)
    return Timing(times)


def call_floor(kargs, nc: int, n: int, runs: int) -> dict:
    """What a call costs before any rollout work, at the kernel's own arguments: numba's dispatch
    of the 16 arguments (a kernel returning one float), and that plus allocating and returning
    outputs shaped like ``dwa_rollouts``' (the candidates, no trajectories)."""
    from numba import njit

    from eadfa_cli.kernels.layouts import CANDIDATE

    @njit(cache=False)
    def dispatch_only(occ, field, res, ox, oy, window, circles, x, y, theta, v_c, w_c, dyn, dyn_mode, want_traj,
                      future):
        return x

    @njit(cache=False)
    def with_outputs(occ, field, res, ox, oy, window, circles, x, y, theta, v_c, w_c, dyn, dyn_mode, want_traj,
                    future):
        return np.empty(nc, CANDIDATE), np.empty((0, n + 1, 3))

    dispatch_only(*kargs)
    with_outputs(*kargs)
    return {"dispatch_s": timed_batches(lambda: dispatch_only(*kargs), runs).median,
            "dispatch_and_outputs_s": timed_batches(lambda: with_outputs(*kargs), runs).median}


def pmp_setup(occ, p, radius):
    """python-motion-planning's DWA on the same map, robot and window. Returns (evaluate, count) or
    raises with the reason."""
    from gymnasium import spaces
    from python_motion_planning.common.env.map.grid import Grid as PGrid
    from python_motion_planning.common.env.robot.diff_drive_robot import DiffDriveRobot
    from python_motion_planning.common.env.types import TYPES
    from python_motion_planning.controller.path_tracker.dwa import DWA

    rows, cols = occ.shape
    type_map = np.where(occ.T != 0, TYPES.OBSTACLE, TYPES.FREE).astype(np.int8)  # pmp indexes [x, y]
    grid = PGrid(bounds=[[0, cols], [0, rows]], resolution=1.0, type_map=type_map)
    robot = DiffDriveRobot(radius=radius, max_lin_speed=p["v_max"], max_ang_speed=p["w_max"],
                           action_min=np.array([-p["a_v"], 0.0, -p["a_w"]]),
                           action_max=np.array([p["a_v"], 0.0, p["a_w"]]))
    obs_space = spaces.Box(-np.inf, np.inf, shape=(6,), dtype=float)
    act_space = spaces.Box(robot.action_min, robot.action_max, dtype=float)
    x, y, th, v, w = STATE
    path = [(x, y), (x + 6 * math.cos(th), y + 6 * math.sin(th)), (27.5, 27.5)]
    ctl = DWA(obs_space, act_space, dt=p["dt"], path=path, max_lin_speed=p["v_max"], max_ang_speed=p["w_max"],
              robot_model=robot, obstacle_grid=grid, vel_reso=np.array([p["v_res"], 0.1, p["w_res"]]),
              predict_time=p["predict_time"])
    pose = np.array([x, y, th])
    vel = np.array([v * math.cos(th), v * math.sin(th), w])  # world frame
    target = ctl._get_lookahead_pose(pose[:2])
    _ = grid.esdf  # its ESDF is built lazily on first use: build it outside the timing

    # count its candidates and poses in an untimed call
    n_roll, n_pose = [0], [0]
    orig = ctl._forward_sim

    def counting(pose_, vel_):
        traj = orig(pose_, vel_)
        n_roll[0] += 1
        n_pose[0] = len(traj)
        return traj

    ctl._forward_sim = counting
    best_vel, best_traj = ctl._evaluate_trajectories(pose, vel, target)
    ctl._forward_sim = orig
    return (lambda: ctl._evaluate_trajectories(pose, vel, target)), n_roll[0], n_pose[0], best_vel


def run(quick: bool, out: dict) -> list[Table]:
    from eadfa_cli.kernels.layouts import WINDOW, one
    from eadfa_cli.kernels.rollout import dwa_rollouts
    from eadfa_cli.loading import load_scenario
    from eadfa_cli.local_planner import MAX_SQUARES
    from eadfa_cli.maps import clearance_field
    from eadfa_cli.types import Grid

    from .dwa_numpy import blocked_squares, dwa_rollouts_numpy

    runs = 5 if quick else 7
    default = load_scenario()[0]
    robot, lp = default.robot, default.local_planner
    radius = robot.radius
    cap = radius + max(lp.clearance_cap, robot.v_max ** 2 / (2.0 * robot.a_v) + 1e-6)  # as LocalPlanner
    occ = make_map()
    field = clearance_field(Grid(occ=occ))
    circles = np.array([[0.0, 0.0, radius]])
    squares = blocked_squares(occ, 1.0, 0.0, 0.0)
    x, y, th, v_c, w_c = STATE
    counts = (0, 10, 100)
    cols = [("window", "window", "s"), ("impl", "implementation", "s"), ("obstacles", "moving obst.", "s"),
            ("candidates", "rollouts", "d"), ("poses", "poses each", "d"), ("median_s", "median ms", "ms"),
            ("median_us", "median µs", "f1"), ("range", "min–max ms", "range_ms"), ("rps", "rollouts/s", "rate"), ("vs_numpy", "eadfa speed-up vs numpy", "x"),
            ("vs_pmp", "eadfa speed-up vs pmp", "x")]
    table = Table("DWA control step: one evaluation of the whole window (speed-up = rollouts/s of eadfa / "
                  "rollouts/s of the reference, same run)", cols)
    checks = []
    pmp_reason = None
    for label, p in settings(robot, lp):
        pmp_rps = None
        try:
            ev, n_roll, n_pose, best = pmp_setup(occ, p, radius)
            tm = timed_batches(ev, runs)
            pmp_rps = n_roll / tm.median
            table.rows.append({"window": label, "impl": "python-motion-planning DWA", "obstacles": "static only",
                               "candidates": n_roll, "poses": n_pose, "median_s": tm.median, "median_us": 1e6 * tm.median, "range": (tm.lo, tm.hi),
                               "rps": pmp_rps, "timing": tm.as_dict(), "best_vel": list(map(float, best))})
        except Exception as exc:  # noqa: BLE001 - report and skip the peer
            pmp_reason = f"{type(exc).__name__}: {exc}"
            print(f"python-motion-planning DWA skipped: {pmp_reason}")
        for k in counts:
            dyn = make_obstacles(k, occ)
            # no turn limit and always the exact list of squares: the numpy twin computes exact clearances
            window = one(WINDOW, **p, v_samples=0, w_samples=0, max_turn=0.0, gap_cap=cap - radius,
                         max_squares=MAX_SQUARES)
            kargs = (occ, field, 1.0, 0.0, 0.0, window, circles, x, y, th, v_c, w_c, dyn, 2, False, np.zeros((0, 1, 2)))
            cols5 = [np.ascontiguousarray(dyn[f]) for f in ("x", "y", "vx", "vy", "half")]
            nargs = (squares, occ.shape, 1.0, 0.0, 0.0, x, y, th, v_c, w_c, p["v_min"], p["v_max"], p["w_max"],
                     p["a_v"], p["a_w"], p["v_res"], p["w_res"], p["dt"], p["predict_time"], radius, cap, *cols5, 2)
            cands, _ = dwa_rollouts(*kargs)
            no = dwa_rollouts_numpy(*nargs)
            ko = (cands["v"], cands["w"], np.column_stack([cands["end_x"], cands["end_y"], cands["end_theta"]]),
                  cands["end_gap"], cands["min_gap"], cands["static_gap"], cands["dynamic_gap"], cands["first_contact"])
            nc = len(cands)
            n = max(1, int(math.floor(p["predict_time"] / p["dt"] + 0.5)))
            diff = max(float(np.abs(a - b).max()) for a, b in zip(ko[:7], no[:7]))
            same_first = bool(np.array_equal(ko[7], no[7]))
            checks.append({"window": label, "obstacles": k, "candidates": nc, "max_abs_diff": diff,
                           "first_contact_equal": same_first, "contact_rollouts": int((ko[7] >= 0).sum())})
            if diff > 1e-6 or not same_first:
                raise AssertionError(f"numpy reference disagrees with the kernel ({label}, {k}): {diff}, {same_first}")
            tk = timed_batches(lambda a=kargs: dwa_rollouts(*a), runs)
            tn = timed_batches(lambda a=nargs: dwa_rollouts_numpy(*a), runs)
            rk, rn = nc / tk.median, nc / tn.median
            table.rows.append({"window": label, "impl": "numpy (ours, vectorised)", "obstacles": str(k),
                               "candidates": nc, "poses": n, "median_s": tn.median, "median_us": 1e6 * tn.median, "range": (tn.lo, tn.hi),
                               "rps": rn, "timing": tn.as_dict()})
            table.rows.append({"window": label, "impl": "eadfa dwa_rollouts", "obstacles": str(k), "candidates": nc,
                               "poses": n, "median_s": tk.median, "median_us": 1e6 * tk.median, "range": (tk.lo, tk.hi), "rps": rk,
                               "vs_numpy": rk / rn, "vs_pmp": rk / pmp_rps if pmp_rps else None,
                               "timing": tk.as_dict()})
    floor = call_floor(kargs, nc, n, runs)  # the last setting's arguments (20x20 window, 100 squares)
    out["call_floor"] = floor
    out["numpy_vs_kernel_checks"] = checks
    out["python_motion_planning_skipped"] = pmp_reason
    table.notes += [
        f"30×30 map at 1 m, {int(occ.sum())} blocked cells in {len(BLOCKS)} blocks; state x {x}, y {y}, θ {th} rad, "
        f"v_c {v_c} m/s, w_c {w_c}; robot radius {radius} m, clearance cap {cap:.2f} m (as LocalPlanner); "
        f"v ∈ [{robot.v_min}, {robot.v_max}] m/s, w_max {robot.w_max_deg}°/s, a_v {robot.a_v} m/s², "
        f"a_w {robot.a_w_deg}°/s², dt {lp.dt} s, predict {lp.predict_time} s.",
        f"Paper sampling: v_res {lp.v_res} m/s, w_res {lp.w_res_deg}°/s; 20×20 window: same accelerations, "
        "resolutions = window width / 19.",
        "Moving obstacles: 0.8 m squares at 0.2–0.4 m/s, 1.5–8 m from the robot (all within reach), predictive "
        "(centre + velocity·t per pose, dyn_mode 2).",
        f"Per-call times: {runs} timed batches (each ≥ 30 ms of back-to-back calls) after a warm-up batch.",
        f"Call floor (no rollout work, same 15 arguments): numba's dispatch {floor['dispatch_s'] * 1e6:.2f} µs; "
        f"with the kernel's outputs allocated and returned {floor['dispatch_and_outputs_s'] * 1e6:.2f} µs.",
        "numpy reference checked against the kernel in every setting: all gaps and end poses agree to "
        f"{max(c['max_abs_diff'] for c in checks):.1e} m, first-contact indices identical.",
        "python-motion-planning: DWA._evaluate_trajectories (its DiffDriveRobot model, ESDF clearance, scoring "
        "and best pick included); it has no moving obstacles, so one static figure per window, compared with "
        "eadfa at each obstacle count. Its own sampling (np.arange + both ends + 0 when the window spans it) "
        "gives 21 turn rates in the 20×20 window (420 rollouts); it checks poses 0..30, we check 1..30."
        + (f" SKIPPED: {pmp_reason}" if pmp_reason else ""),
    ]
    tables = [table]
    if quick:  # keeps --quick under 3 minutes overall; the full run measures it
        table.notes.append("--quick: dwa_rollouts compile time not measured (full run: cold / warm cache, 3 runs).")
        return tables
    ct = compile_times(COMPILE_CODE, 3)
    out["compile_dwa_rollouts"] = ct
    tables.append(Table("dwa_rollouts: first call in a fresh process (cold = empty NUMBA_CACHE_DIR)",
                        COMPILE_COLUMNS, compile_rows("dwa_rollouts", ct)))
    return tables
