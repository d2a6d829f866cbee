"""Named layouts of the control step's kernel inputs and outputs, declared once.

Each is a numpy structured dtype: a kernel reads and writes fields by name (``cands[i].end_gap``,
``window[0].a_v``), and Python code reads whole columns the same way (``cands["v"]``). A
configuration passed to a kernel is a one-element array of its dtype (one pointer to unbox, where
a tuple of twenty floats costs twenty).

Codes that kernels compare against (admissibility reasons, term kinds, safety forms, motion kinds)
are listed here with their names; kernels use the literal numbers with the name in a comment,
since a kernel must not read module globals.
"""

from __future__ import annotations

import numpy as np

F8, I8, B1 = np.float64, np.int64, np.bool_

#: The dynamic window and its sampling: what ``dwa_rollouts`` needs besides the map, the state,
#: the robot's cover circles and the moving obstacles. Units: m, s, rad (``w_max``, ``a_w``,
#: ``w_res``); ``v_samples`` / ``w_samples`` bound the samples per axis (<= 0: no bound).
WINDOW = np.dtype([
    ("v_min", F8), ("v_max", F8), ("w_max", F8), ("a_v", F8), ("a_w", F8),
    ("v_res", F8), ("w_res", F8), ("v_samples", I8), ("w_samples", I8), ("dt", F8), ("predict_time", F8),
    ("max_turn", F8),  # rad, a rollout stops once its heading has turned this much (<= 0: no limit)
    ("gap_cap", F8),  # m, gaps are exact below this and saturate at it
    # past this many row runs of blocked cells near the robot, static clearances come from the
    # clearance field (a lower bound) instead of the exact list
    ("max_squares", I8),
])

#: One candidate (v, w) of a control step and what its rollout met. Gaps are clearance minus the
#: robot's radius (m): ``end_gap`` at the last pose, ``min_gap`` over poses 1..n (static and
#: moving obstacles together), ``static_gap`` / ``dynamic_gap`` the same minimum against each kind
#: alone; ``first_contact`` the first pose 1..n with gap <= 0, else -1.
CANDIDATE = np.dtype([
    ("v", F8), ("w", F8), ("end_x", F8), ("end_y", F8), ("end_theta", F8),
    ("end_gap", F8), ("min_gap", F8), ("static_gap", F8), ("dynamic_gap", F8), ("first_contact", I8),
])

#: A moving obstacle's state at one time: centre (m), velocity (m/s), half of the square's side (m);
#: ``disc``: a round obstacle, ``half`` its radius (then ``half`` bounds it as a square does);
#: ``grow`` (m/s): how fast the half side (a disc's radius) grows with the rollout time in a
#: prediction (a predictor's uncertainty; 0 for the obstacle as it is).
OBSTACLE_STATE = np.dtype([("x", F8), ("y", F8), ("vx", F8), ("vy", F8), ("half", F8), ("disc", B1),
                           ("grow", F8)])

#: A moving obstacle's motion (SPEC §6). ``kind`` 0 linear, 1 pingpong, 2 waypoints. Its polyline
#: is ``n_points`` rows of ``LEG`` from row ``first_leg`` (pingpong: a, b, a; looping waypoints:
#: the points and the first again); ``total`` is the polyline's length. Linear: the start point
#: and ``direction`` (unit), frozen after ``stop_time``. ``half``: half the square's side, or the
#: radius of a ``disc``.
MOTION = np.dtype([
    ("kind", I8), ("speed", F8), ("dir_x", F8), ("dir_y", F8), ("stop_time", F8), ("start_time", F8),
    ("loop", B1), ("total", F8), ("half", F8), ("first_leg", I8), ("n_points", I8), ("disc", B1),
])
#: One polyline point and the length of the leg that starts there (0 for the last).
LEG = np.dtype([("x", F8), ("y", F8), ("length", F8)])
MOTION_KINDS = ("linear", "pingpong", "waypoints")

#: The scorer's configuration (SPEC §4), fixed for a run.
SCORING = np.dtype([
    ("safety_form", I8),  # index into SAFETY_FORMS
    ("d_sat", F8),  # m, the safety term saturates here (inf: no saturation)
    ("a_v", F8), ("a_w", F8), ("dt", F8),  # braking check and the brake-to-stop fallback
    ("w_max", F8),  # rad/s, the goal-approach cap's turn limit
    ("goal_speed_cap", B1),  # v <= sqrt(2 a_v d_goal) and the robot can turn onto the goal
    ("turn_in_place", B1), ("turn_limit", F8), ("turn_speed", F8),  # ea-dfa+'s slow turn (rad, m/s)
    ("rho_per_candidate", B1),  # occupancy at each candidate's end, not once per step
    ("least_bad_fallback", B1),  # predictive obstacles: the least-bad rollout when none is admissible
    ("reach", F8),  # m, v_max * predict_time: how far a rollout can go (the progress term's offset)
    ("walls_only_oncoming", B1),  # ea-dfa+: with only oncoming squares near, the braking check measures the walls
    ("face_radius", F8), ("face_limit", F8),  # m, rad; ea-dfa+'s turn onto the goal in place near the Target (0: off)
    ("face_horizon", F8),  # s, the predict_time: that turn faces the local goal within it
])
SAFETY_FORMS = ("endpoint", "guarded", "trajectory")

#: Why a candidate is not admissible (0: it is). Written by ``scoring.assess``.
REASONS = ("", "contact along the rollout", "cannot brake before the obstacle",
           "above the goal-approach speed cap", "local goal behind: turning slowly",
           "near the Target: turning onto it in place")

#: What computes a term's column: the scorer's built-in kernels, or Python (a third-party
#: evaluator plugin's ``raw``, handed to the scorer as a column).
TERM_KINDS = ("heading", "safety", "velocity", "progress", "python")

#: One control step of a run record (SPEC §7): the state the planner saw (t, x, y, theta), the
#: command it chose (v, w), the local goal and its index k, the safety weight and occupancy in
#: force, the candidate counts and the chosen index (-1: none admissible, braking), the gaps after
#: the move, the point the occupancy was taken at, the chosen candidate's normalised built-in
#: terms and score G, and the step's wall time.
STEP = np.dtype([
    ("t", F8), ("x", F8), ("y", F8), ("theta", F8), ("v", F8), ("w", F8), ("goal_x", F8), ("goal_y", F8),
    ("k", I8), ("beta", F8), ("rho", F8), ("n_cand", I8), ("n_adm", I8), ("chosen", I8),
    ("gap_static", F8), ("gap_dynamic", F8), ("rho_x", F8), ("rho_y", F8),
    ("heading", F8), ("safety", F8), ("velocity", F8), ("G", F8), ("step_ms", F8),
])


def one(dtype: np.dtype, **values) -> np.ndarray:
    """A one-element array of ``dtype`` with every field set by name (all fields required)."""
    missing = set(dtype.names) - set(values)
    extra = set(values) - set(dtype.names)
    if missing or extra:
        raise ValueError(f"fields missing {sorted(missing)} / unknown {sorted(extra)}")
    out = np.zeros(1, dtype)
    for name, value in values.items():
        out[0][name] = value
    return out
