"""The DWA objective of one control step (SPEC §4), after the rollouts: admissibility, the terms,
the occupancy, normalisation, the weighted sum, the choice and its fallbacks.

This is the only implementation of those rules. ``LocalPlanner`` (``local_planner.py``) calls
``assess``, hands the occupancy to the weighting plugin for the safety weight, adds any
third-party term columns, and calls ``choose``; ``eadfa render --step`` explains a step from the
very arrays these two return. The readable twin the tests compare against is
``tests/reference_step.py``.

Inputs use the layouts of ``layouts.py``: ``cands`` (``CANDIDATE``), ``scoring`` (a one-element
``SCORING``), ``dyn`` (``OBSTACLE_STATE``). Term rows follow the configured term order; ``kinds``
gives each row's ``TERM_KINDS`` code (0 heading, 1 safety, 2 velocity, 3 progress, 4 a column
computed in Python and filled in between the two calls).
"""

import math

import numpy as np

from ._jit import inner, njit, twin
from .world import wrap_angle


@njit
def heading_term(cands, gx, gy, out):
    """``pi - |bearing from the rollout's end to the goal (gx, gy) - its end heading|`` (rad):
    pi when the rollout ends facing the goal, 0 when it ends facing away."""
    for i in range(cands.shape[0]):
        c = cands[i]
        bearing = math.atan2(gy - c.end_y, gx - c.end_x)
        out[i] = math.pi - abs(wrap_angle(bearing - c.end_theta))


@njit
def safety_term(cands, safety_form, d_sat, out):
    """The gap the rollout keeps (m): at its end (safety forms 0 endpoint, 1 guarded) or its
    minimum (2 trajectory), floored at 0 and saturated at ``d_sat``."""
    for i in range(cands.shape[0]):
        c = cands[i]
        dist = c.min_gap if safety_form == 2 else c.end_gap
        out[i] = min(max(dist, 0.0), d_sat)


@njit
def velocity_term(cands, out):
    """The candidate's linear speed (m/s)."""
    for i in range(cands.shape[0]):
        out[i] = cands[i].v


@inner
def progress_term(cands, x, y, gx, gy, reach, out):
    """How much closer to the goal (gx, gy) the rollout ends than the robot at (x, y) stands,
    offset by ``reach`` (the farthest a rollout can go, so the term is never negative; m)."""
    d_now = math.hypot(gx - x, gy - y)
    for i in range(cands.shape[0]):
        c = cands[i]
        out[i] = reach + d_now - math.hypot(gx - c.end_x, gy - c.end_y)


@njit
def occupancy(occ, res, ox, oy, x, y, dyn):
    """rho (SPEC §4.4): blocked cells among the 8 neighbours of the cell holding (x, y), over 8.
    Outside the map counts as blocked; a cell that a moving square overlaps counts as blocked."""
    rows, cols = occ.shape
    c = int(math.floor((x - ox) / res))
    r = int(math.floor((y - oy) / res))
    count = 0
    for dr in range(-1, 2):
        for dc in range(-1, 2):
            if dr == 0 and dc == 0:
                continue
            cc = c + dc
            rr = r + dr
            if not (0 <= rr < rows and 0 <= cc < cols) or occ[rr, cc] != 0:
                count += 1
                continue
            centre_x = ox + (cc + 0.5) * res
            centre_y = oy + (rr + 0.5) * res
            for k in range(dyn.shape[0]):
                o = dyn[k]
                if abs(o.x - centre_x) < o.half + 0.5 * res and abs(o.y - centre_y) < o.half + 0.5 * res:
                    count += 1
                    break
    return count / 8.0


@inner
def _cap_speed(cands, reason, cap, why):
    """Candidates faster than ``cap`` (but never below the window's slowest speed) that are
    still admissible get the reason code ``why``."""
    v_lo = cands[0].v
    for i in range(1, cands.shape[0]):
        v_lo = min(v_lo, cands[i].v)
    lim = max(cap, v_lo) + 1e-12
    for i in range(cands.shape[0]):
        if reason[i] == 0 and cands[i].v > lim:
            reason[i] = why


@twin
def _face_goal(cands, reason, err, horizon):
    """Near the Target with the local goal ``err`` (rad, signed) off the heading: of the admissible
    candidates, only those at the window's slowest speed that turn toward the local goal at least
    at ``|err| / horizon`` (so that they face it within the rollout horizon, s), or as fast as
    the window turns toward it when it cannot turn that fast, stay admissible (reason 5 for the
    others). When no admissible candidate turns that fast, nothing changes: a turn that would
    touch (a polygon footprint's corner) must not freeze the robot."""
    v_lo = cands[0].v
    for i in range(1, cands.shape[0]):
        v_lo = min(v_lo, cands[i].v)
    sign = 1.0 if err > 0.0 else -1.0
    fastest = 0.0  # the window's fastest turn toward the local goal, admissible or not
    for i in range(cands.shape[0]):
        if cands[i].v <= v_lo + 1e-12:
            fastest = max(fastest, cands[i].w * sign)
    if fastest <= 0.0:
        return
    need = min(abs(err) / horizon, fastest) - 1e-12
    keep = 0
    for i in range(cands.shape[0]):
        if reason[i] == 0 and cands[i].v <= v_lo + 1e-12 and cands[i].w * sign >= need:
            keep += 1
    if keep == 0:
        return
    for i in range(cands.shape[0]):
        if reason[i] == 0 and not (cands[i].v <= v_lo + 1e-12 and cands[i].w * sign >= need):
            reason[i] = 5


@njit
def assess(occ, res, ox, oy, scoring, kinds, cands, x, y, theta, gx, gy, d_goal, rho_x, rho_y, dyn):
    """Admissibility, the built-in terms and the occupancy of one step.

    (x, y, theta): the robot's pose; (gx, gy): the local goal; ``d_goal``: its distance to the
    Target (m); (rho_x, rho_y): the end of the trajectory chosen at the previous step (the
    occupancy point, SPEC §4.4).

    Returns ``(reason, raw, rho)``: ``reason (nc,)`` a ``layouts.REASONS`` code per candidate
    (0 admissible; 1 contact along the rollout (guarded and trajectory forms); 2 cannot brake
    within its braking gap, v^2 / (2 a_v) >= gap at the end (endpoint) or the minimum gap (with
    ``walls_only_oncoming``, while every moving square within ``reach`` of the robot is moving
    toward it, the minimum gap to the walls, provided the rollout touches no square);
    3 above the goal-approach speed cap, min(sqrt(2 a_v d_goal), w_max d_goal / (2 |sin e|)) with e
    the bearing error to the local goal (|sin e| = 1 behind the robot); 4 above ``turn_speed`` while the
    local goal lies more than ``turn_limit`` off the heading; 5 while the Target is nearer than
    ``face_radius`` and the local goal lies more than ``face_limit`` off the heading, a candidate
    faster than the window's slowest speed or turning toward the local goal slower than
    ``|error| / face_horizon`` (or than the window's fastest turn toward it), when such a turn is
    admissible: the robot stops and turns onto it in place); ``raw (n_terms, nc)`` the built-in
    terms' rows (rows of Python terms left 0); ``rho`` the occupancy, one value per candidate
    (at its end) or one for the step.
    """
    p = scoring[0]
    nc = cands.shape[0]
    reason = np.zeros(nc, np.int64)
    two_a_v = 2.0 * p.a_v
    walls_only = False
    if p.walls_only_oncoming:
        # ea-dfa+: every moving square within reach comes at the robot, so stopping short of one
        # keeps none off; the braking check then measures the walls (no square may be touched)
        n_near = 0
        n_coming = 0
        for k in range(dyn.shape[0]):
            o = dyn[k]
            dx = x - o.x
            dy = y - o.y
            if math.hypot(dx, dy) < p.reach + o.half:
                n_near += 1
                if o.vx * dx + o.vy * dy > 0.0:
                    n_coming += 1
        walls_only = n_near > 0 and n_coming == n_near
    for i in range(nc):
        c = cands[i]
        brake_gap = c.end_gap if p.safety_form == 0 else c.min_gap
        if walls_only and p.safety_form != 0 and c.min_gap > 0.0:
            brake_gap = c.static_gap
        if not c.v * c.v / two_a_v < brake_gap:
            reason[i] = 1 if p.safety_form != 0 and c.min_gap <= 0.0 else 2
    if p.goal_speed_cap:
        # stop within the Target's tolerance, and turn onto it: the arc from the pose through the
        # goal tangent to the heading has radius d / (2 |sin e|), so v <= w_max d / (2 |sin e|)
        # (a robot that cannot turn that tightly orbits the Target)
        e = wrap_angle(math.atan2(gy - y, gx - x) - theta)
        s = abs(math.sin(e)) if abs(e) <= 0.5 * math.pi else 1.0
        cap = math.sqrt(two_a_v * d_goal)
        if s > 0.0:
            cap = min(cap, p.w_max * d_goal / (2.0 * s))
        _cap_speed(cands, reason, cap, 3)
    if p.turn_in_place:
        off = abs(wrap_angle(math.atan2(gy - y, gx - x) - theta))
        if off > p.turn_limit:
            _cap_speed(cands, reason, p.turn_speed, 4)
    if p.face_radius > 0.0 and d_goal < p.face_radius:
        err = wrap_angle(math.atan2(gy - y, gx - x) - theta)
        if abs(err) > p.face_limit:
            _face_goal(cands, reason, err, p.face_horizon)
    raw = np.zeros((kinds.shape[0], nc))
    for e in range(kinds.shape[0]):
        if kinds[e] == 0:
            heading_term(cands, gx, gy, raw[e])
        elif kinds[e] == 1:
            safety_term(cands, p.safety_form, p.d_sat, raw[e])
        elif kinds[e] == 2:
            velocity_term(cands, raw[e])
        elif kinds[e] == 3:
            progress_term(cands, x, y, gx, gy, p.reach, raw[e])
    if p.rho_per_candidate:
        rho = np.empty(nc)
        for i in range(nc):
            rho[i] = occupancy(occ, res, ox, oy, cands[i].end_x, cands[i].end_y, dyn)
    else:
        rho = np.empty(1)
        rho[0] = occupancy(occ, res, ox, oy, rho_x, rho_y, dyn)
    return reason, raw, rho


@inner
def _least_bad(cands):
    """When a moving obstacle leaves no admissible candidate (predictive obstacles only): the
    candidate to take instead, or -1 (brake). A robot already touching (every rollout in contact
    at its first pose) takes the rollout ending farthest clear, then the straighter; otherwise,
    when a rollout meets a moving square, the latest first contact, then the largest minimum gap,
    then the slower, then the straighter. Why: braking in place parks the robot in a square's
    path, and a scripted square drives into a stopped robot."""
    nc = cands.shape[0]
    any_dynamic = False
    all_touch = True
    for i in range(nc):
        if cands[i].dynamic_gap <= 0.0:
            any_dynamic = True
        if cands[i].first_contact != 1:
            all_touch = False
    if not (any_dynamic or all_touch):
        return -1
    best = 0
    if all_touch:
        for i in range(1, nc):
            c = cands[i]
            b = cands[best]
            if c.end_gap > b.end_gap or (c.end_gap == b.end_gap and abs(c.w) < abs(b.w)):
                best = i
        return best
    never = np.iinfo(np.int64).max
    best_contact = cands[0].first_contact if cands[0].first_contact >= 0 else never
    for i in range(1, nc):
        c = cands[i]
        b = cands[best]
        contact = c.first_contact if c.first_contact >= 0 else never
        if contact != best_contact:
            better = contact > best_contact
        elif c.min_gap != b.min_gap:
            better = c.min_gap > b.min_gap
        elif c.v != b.v:
            better = c.v < b.v
        else:
            better = abs(c.w) < abs(b.w)
        if better:
            best = i
            best_contact = contact
    return best


@njit
def choose(scoring, cands, reason, raw, weights, safety_row, beta, v_c, w_c):
    """Normalise, weight, sum and choose (SPEC §4).

    Each term row is divided by its sum over the admissible candidates (0 where that sum is 0),
    times its weight (``weights[e]``; the safety row ``safety_row`` takes ``beta``, one value or
    one per candidate), and summed into G. The highest G among the admissible candidates wins;
    ties go to the smaller |w|, then the larger v, then the lower index. With none admissible:
    the least-bad rollout when ``least_bad_fallback`` applies (``_least_bad``), else a brake
    toward (0, 0) within the acceleration limits from the current command (v_c, w_c).

    Returns ``(chosen, n_admissible, v, w, end, norm, score)``: ``chosen`` -1 when braking;
    ``end`` the chosen rollout's end pose (x, y, theta), NaN when braking; ``norm`` the normalised
    term rows.
    """
    p = scoring[0]
    n_terms, nc = raw.shape
    n_adm = 0
    for i in range(nc):
        if reason[i] == 0:
            n_adm += 1
    norm = np.zeros((n_terms, nc))
    score = np.zeros(nc)
    for e in range(n_terms):
        total = 0.0
        for i in range(nc):
            if reason[i] == 0:
                total += raw[e, i]
        for i in range(nc):
            value = raw[e, i] / total if total != 0.0 else 0.0
            norm[e, i] = value
            if e == safety_row:
                weight = beta[i] if beta.shape[0] > 1 else beta[0]
            else:
                weight = weights[e]
            score[i] += weight * value
    chosen = -1
    for i in range(nc):
        if reason[i] != 0:
            continue
        if chosen < 0 or score[i] > score[chosen]:
            chosen = i
        elif score[i] == score[chosen]:
            wi = abs(cands[i].w)
            wc = abs(cands[chosen].w)
            if wi < wc or (wi == wc and cands[i].v > cands[chosen].v):
                chosen = i
    if chosen < 0 and p.least_bad_fallback:
        chosen = _least_bad(cands)
    if chosen >= 0:
        c = cands[chosen]
        return chosen, n_adm, c.v, c.w, (c.end_x, c.end_y, c.end_theta), norm, score
    v = max(0.0, v_c - p.a_v * p.dt)
    w = math.copysign(max(0.0, abs(w_c) - p.a_w * p.dt), w_c)
    return chosen, n_adm, v, w, (math.nan, math.nan, math.nan), norm, score
