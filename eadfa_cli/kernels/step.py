"""The fast path of one fusion-loop control step (SPEC §4-5): scoring, choice, record, move,
moving obstacles and contact gaps in one call, after ``rollout.dwa_rollouts``.

Its Python twin is the reference path itself: ``LocalPlanner.evaluate`` with the built-in
evaluator and weighting plugins (``plugins/evaluators/terms.py``, ``plugins/weighting/strategies.py``),
``MovingObstacle.position``/``state_arrays`` and the move/gap code of ``sim.simulate``. Every float
operation here is the one the Python path performs, in the same order, so the two agree to the
last bit (``tests/test_fast_path.py`` runs both over every bundled scenario). In particular:

- The normalising sums use numpy's pairwise summation (``pairwise_sum``), over the admissible
  candidates in index order, as ``r[admissible].sum()`` does.
- Python's ``min``/``max``/``%`` semantics are spelled out (``b if b < a else a``, ``_pymod``).
- Nothing calls ``atan2`` on candidate arrays: numpy's ``arctan2`` (SIMD, SVML on AVX-512) and
  libm's differ in the last bit for a few per cent of inputs, so the caller computes the
  bearings ``phi = np.arctan2(dy, dx)`` with numpy (``goal_offsets`` gives dx, dy).
- The rollouts come from the caller, which calls ``dwa_rollouts`` through its own dispatcher:
  a kernel calling it would carry a compiled copy in its cache, and numba does not invalidate a
  cache when a callee in another file changes (the copy would go stale while rollout.py evolves).
  The same holds for the two ``geometry.py`` functions used here (as for every kernel that uses
  them): after editing geometry.py, touch this file (or clear ``__pycache__``) to recompile.
- ``math.hypot`` (CPython's own algorithm, not libm's) is never reproduced: the one comparison
  with it that lives here (``near``) answers "undecided" within 1e-12 of the threshold and the
  caller then decides with ``math.hypot``.

Layouts (no module globals may be read inside a kernel, so indices are literals; the Python
side builds the arrays from ``FP_NAMES`` / ``IP_NAMES`` / ``REC_F`` / ``REC_I`` below):

- ``fp`` float64, ``FP_NAMES``; ``ip`` int64, ``IP_NAMES`` (evaluator codes: 0 heading,
  1 safety, 2 velocity, in the order of ``local_planner.weights``; their weights in ``fp[14:17]``).
- ``of`` (K, 11) float64 per moving obstacle: kind (0 linear, 1 pingpong, 2 waypoints), speed,
  direction x, y, stop_time, start_time, loop, total leg length, half side, first row in
  ``legs``, number of leg points; ``legs`` (L, 3): the leg points x, y and the length of the leg
  that starts there (``MovingObstacle._leg_pts`` / ``_leg_lens`` / ``_total``).
- ``st`` float64: x, y, theta, v, w (the command of the last step), rho_x, rho_y.
- ``tests/test_fast_path.py`` pins these layouts to the literal indices used below.
- ``v, w, end, end_gap, min_gap, d_gap, first``: what ``dwa_rollouts`` returns (after
  ``combine_footprints`` with the predictive footprints' second call, mode 1, when there is one);
  ``phi`` (>= nc,) the bearings from the rollout ends to the goal.
- ``dyn`` (5, K): x, y, vx, vy, half of the moving squares at the current time.
- ``rec_f`` (len(REC_F), capacity), ``rec_i`` (len(REC_I), capacity): the per-step record;
  ``obs`` (capacity + 1, K, 2) the obstacle centres per step.
"""

import math

import numpy as np

from ._jit import njit
from .geometry import point_box_dist, point_clearance

FP_NAMES = ("res", "ox", "oy", "a_v", "a_w", "dt", "radius", "d_sat", "beta0", "k", "rho_th", "turn_limit",
            "turn_speed", "pause_radius", "weight_0", "weight_1", "weight_2")
IP_NAMES = ("safety_form", "goal_speed_cap", "turn_in_place", "weighting", "predictive_fallback", "n_eval",
            "eval_0", "eval_1", "eval_2", "heading", "rho_per_candidate")
REC_F = ("t", "x", "y", "theta", "v", "w", "goal_x", "goal_y", "beta", "rho", "gap_static", "gap_dynamic",
         "rho_x", "rho_y", "heading", "safety", "velocity", "G", "step_ms")
REC_I = ("k", "n_cand", "n_adm", "chosen")


@njit
def _pymod(a, b):
    """Python's (and numpy's) float ``a % b``: fmod, then the sign of the divisor."""
    m = np.fmod(a, b)
    if m != 0.0:
        if (b < 0.0) != (m < 0.0):
            m += b
    else:
        m = math.copysign(0.0, b)
    return m


@njit
def _pairwise_block(a, lo, n):
    """numpy's pairwise_sum for n <= 128: sequential below 8, else 8 accumulators."""
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0 = a[lo]
    r1 = a[lo + 1]
    r2 = a[lo + 2]
    r3 = a[lo + 3]
    r4 = a[lo + 4]
    r5 = a[lo + 5]
    r6 = a[lo + 6]
    r7 = a[lo + 7]
    i = 8
    top = n - n % 8
    while i < top:
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit
def pairwise_sum(a, lo, n):
    """``np.add.reduce(a[lo:lo+n])`` to the last bit: numpy's pairwise summation (blocks of up
    to 128 summed with 8 accumulators, larger ranges split in two at a multiple of 8, left part
    + right part). Iterative, with an explicit stack: numba segfaults loading a cached kernel that
    calls a cached recursive one."""
    if n <= 128:
        return _pairwise_block(a, lo, n)
    s_lo = np.empty(64, np.int64)
    s_n = np.empty(64, np.int64)
    s_stage = np.empty(64, np.int64)
    s_left = np.empty(64)
    top = 0
    s_lo[0] = lo
    s_n[0] = n
    s_stage[0] = 0
    ret = 0.0
    while top >= 0:
        m = s_n[top]
        if m <= 128:
            ret = _pairwise_block(a, s_lo[top], m)
            top -= 1
            continue
        n2 = m // 2
        n2 -= n2 % 8
        stage = s_stage[top]
        if stage == 0:  # the left half first
            s_stage[top] = 1
            s_lo[top + 1] = s_lo[top]
            s_n[top + 1] = n2
            s_stage[top + 1] = 0
            top += 1
        elif stage == 1:  # left done (in ret): the right half
            s_left[top] = ret
            s_stage[top] = 2
            s_lo[top + 1] = s_lo[top] + n2
            s_n[top + 1] = m - n2
            s_stage[top + 1] = 0
            top += 1
        else:  # both done
            ret = s_left[top] + ret
            top -= 1
    return ret


@njit
def obstacle_position(of, legs, i, t):
    """Centre of moving obstacle ``i`` at time t: ``MovingObstacle.position``."""
    speed = of[i, 1]
    tt = t - of[i, 5]
    if not tt > 0.0:  # max(0.0, t - start_time)
        tt = 0.0
    off = int(of[i, 9])
    npts = int(of[i, 10])
    if of[i, 0] == 0.0:  # linear
        stop = of[i, 4]
        if stop < tt:  # min(t, stop_time)
            tt = stop
        d = speed * tt
        return legs[off, 0] + of[i, 2] * d, legs[off, 1] + of[i, 3] * d
    total = of[i, 7]
    last = off + npts - 1
    if total == 0.0 or speed == 0.0:
        return legs[off, 0], legs[off, 1]
    s = speed * tt
    if of[i, 0] == 1.0 or of[i, 6] != 0.0:  # pingpong, or looping waypoints
        s = np.fmod(s, total)
    elif s >= total:
        return legs[last, 0], legs[last, 1]
    nl = npts - 1
    for kk in range(nl):
        ln = legs[off + kk, 2]
        if s <= ln or kk == nl - 1:
            f = 0.0
            if ln != 0.0:
                q = s / ln
                f = q if q < 1.0 else 1.0  # min(1.0, s / ln)
            ax = legs[off + kk, 0]
            ay = legs[off + kk, 1]
            bx = legs[off + kk + 1, 0]
            by = legs[off + kk + 1, 1]
            return ax + f * (bx - ax), ay + f * (by - ay)
        s -= ln
    return legs[last, 0], legs[last, 1]


@njit
def obstacle_states(of, legs, t, dyn):
    """``dyn[:, i] = x, y, vx, vy, half`` at time t (``obstacles.state_arrays``)."""
    eps = 1e-3
    for i in range(of.shape[0]):
        ax, ay = obstacle_position(of, legs, i, t)
        bx, by = obstacle_position(of, legs, i, t + eps)
        dyn[0, i] = ax
        dyn[1, i] = ay
        dyn[2, i] = (bx - ax) / eps
        dyn[3, i] = (by - ay) / eps
        dyn[4, i] = of[i, 8]


@njit
def occupancy(occ, res, ox, oy, x, y, dyn):
    """``local_planner.occupancy``: blocked cells among the 8 neighbours of (x, y)'s cell / 8."""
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
            x0 = ox + cc * res
            y0 = oy + rr * res
            for k in range(dyn.shape[1]):
                if (abs(dyn[0, k] - (x0 + 0.5 * res)) < dyn[4, k] + 0.5 * res
                        and abs(dyn[1, k] - (y0 + 0.5 * res)) < dyn[4, k] + 0.5 * res):
                    count += 1
                    break
    return count / 8.0


@njit
def combine_footprints(out, cur):
    """``LocalPlanner.rollouts``' union of the predicted and the present footprints, in place on
    ``out``'s arrays: per-pose minima of the gaps, the earlier first contact."""
    end_gap = out[3]
    min_gap = out[4]
    d_gap = out[6]
    first = out[7]
    c_end_gap = cur[3]
    c_min_gap = cur[4]
    c_d_gap = cur[6]
    c_first = cur[7]
    for i in range(first.shape[0]):
        a = first[i]
        b = c_first[i]
        if a >= 0 and b >= 0:
            first[i] = a if a < b else b  # np.minimum
        else:
            first[i] = a if a > b else b  # np.maximum
        end_gap[i] = c_end_gap[i] if c_end_gap[i] < end_gap[i] else end_gap[i]
        min_gap[i] = c_min_gap[i] if c_min_gap[i] < min_gap[i] else min_gap[i]
        d_gap[i] = c_d_gap[i] if c_d_gap[i] < d_gap[i] else d_gap[i]


@njit
def goal_offsets(end, gx, gy, dx, dy):
    """``dx, dy = gx - end[:, 0], gy - end[:, 1]`` into the first nc entries of the buffers."""
    for i in range(end.shape[0]):
        dx[i] = gx - end[i, 0]
        dy[i] = gy - end[i, 1]


@njit
def _beta(kind, beta0, k_gain, rho_th, rho):
    """The weighting plugins' beta: 0 fixed, 1 adaptive-1/2/3, 2 no safety weight (0)."""
    if kind == 0:
        return beta0
    if kind == 1:
        return beta0 * (1.0 + k_gain * rho) if rho > rho_th else beta0
    return 0.0


@njit
def score_step(occ, fp, ip, v, w, end, end_gap, min_gap, d_gap, first, phi, x, y, th, v_c, w_c, gx, gy, d_goal,
               rho_x, rho_y, dyn, terms):
    """``LocalPlanner.evaluate`` after the rollouts, for the built-in plugins: admissibility, the
    terms, normalisation, weighting, the choice and its fallbacks, from the rollouts' arrays
    (``dwa_rollouts``' outputs) and ``phi``, the bearings to the goal (heading).

    Returns (chosen, n_admissible, beta, rho, v, w, end_x, end_y) as the Decision has them;
    ``terms`` receives the chosen candidate's normalised heading, safety, velocity (0 for a term
    not in use) and G.
    """
    nc = v.shape[0]
    res = fp[0]
    ox = fp[1]
    oy = fp[2]
    a_v = fp[3]
    a_w = fp[4]
    dt = fp[5]
    d_sat = fp[7]
    beta0 = fp[8]
    k_gain = fp[9]
    rho_th = fp[10]
    safety_form = ip[0]
    kind = ip[3]
    n_eval = ip[5]
    per_cand = ip[10] != 0
    adm = np.empty(nc, np.bool_)
    two_av = 2.0 * a_v
    for i in range(nc):
        braking = v[i] * v[i] / two_av
        brake_gap = end_gap[i] if safety_form == 0 else min_gap[i]
        adm[i] = braking < brake_gap
    v_lo = v[0]
    for i in range(1, nc):
        if v[i] < v_lo:
            v_lo = v[i]
    if ip[1] != 0:  # goal-approach speed cap
        cap_v = math.sqrt(2.0 * a_v * d_goal)
        if v_lo > cap_v:  # max(cap_v, v.min())
            cap_v = v_lo
        lim = cap_v + 1e-12
        for i in range(nc):
            if v[i] > lim:
                adm[i] = False
    if ip[2] != 0:  # turn slowly toward a local goal behind
        err = abs(_pymod(math.atan2(gy - y, gx - x) - th + math.pi, 2.0 * math.pi) - math.pi)
        if err > fp[11]:
            cap_t = fp[12]
            if v_lo > cap_t:
                cap_t = v_lo
            lim = cap_t + 1e-12
            for i in range(nc):
                if v[i] > lim:
                    adm[i] = False
    # the safety weight: once per step (rho at the current trajectory's end), or per candidate
    rho_i = np.empty(nc if per_cand else 0)
    beta_i = np.empty(nc if per_cand else 0)
    if per_cand:
        for i in range(nc):
            rho_i[i] = occupancy(occ, res, ox, oy, end[i, 0], end[i, 1], dyn)
            beta_i[i] = _beta(kind, beta0, k_gain, rho_th, rho_i[i]) if kind != 2 else 0.0
        rho = 0.0
        beta = 0.0
    else:
        rho = occupancy(occ, res, ox, oy, rho_x, rho_y, dyn)
        beta = _beta(kind, beta0, k_gain, rho_th, rho)
    n_adm = 0
    for i in range(nc):
        if adm[i]:
            n_adm += 1
    score = np.zeros(nc)
    norm = np.zeros((3, nc))
    raw = np.empty(nc)
    packed = np.empty(nc)
    used = np.zeros(3, np.bool_)
    for e in range(n_eval):
        code = ip[6 + e]
        used[code] = True
        for i in range(nc):
            if code == 0:
                diff = _pymod(phi[i] - end[i, 2] + np.pi, 2.0 * np.pi) - np.pi
                raw[i] = np.pi - abs(diff)
            elif code == 1:
                dist = min_gap[i] if safety_form == 2 else end_gap[i]
                dist = dist if dist > 0.0 else 0.0  # np.maximum(dist, 0.0)
                raw[i] = dist if dist < d_sat else d_sat  # np.minimum(., d_sat)
            else:
                raw[i] = v[i]
        m = 0
        for i in range(nc):
            if adm[i]:
                packed[m] = raw[i]
                m += 1
        total = pairwise_sum(packed, 0, m)
        for i in range(nc):
            ni = raw[i] / total if total != 0.0 else 0.0
            norm[code, i] = ni
            if code != 1:
                wgt = fp[14 + e]
            elif per_cand and kind != 2:
                wgt = beta_i[i]
            else:
                wgt = beta
            score[i] += wgt * ni
    chosen = -1
    if n_adm > 0:
        # highest G; ties: smaller |w|, then larger v; then the lower index (a stable lexsort)
        for i in range(nc):
            if not adm[i]:
                continue
            if chosen < 0:
                chosen = i
                continue
            si = score[i]
            sc = score[chosen]
            if si > sc:
                chosen = i
            elif si == sc:
                ai = abs(w[i])
                ac = abs(w[chosen])
                if ai < ac or (ai == ac and v[i] > v[chosen]):
                    chosen = i
    elif ip[4] != 0:  # predictive: the least-bad rollout when a moving obstacle blocks every one
        any_dyn = False
        all_touch = True
        for i in range(nc):
            if d_gap[i] <= 0.0:
                any_dyn = True
            if first[i] != 1:
                all_touch = False
        if any_dyn or all_touch:
            chosen = 0
            if all_touch:  # the rollout ending farthest clear, then the straighter
                for i in range(1, nc):
                    if end_gap[i] > end_gap[chosen] or (end_gap[i] == end_gap[chosen]
                                                       and abs(w[i]) < abs(w[chosen])):
                        chosen = i
            else:  # latest first contact, largest minimum gap, slower, straighter
                big = np.iinfo(np.int64).max
                tc_c = first[0] if first[0] >= 0 else big
                for i in range(1, nc):
                    tc = first[i] if first[i] >= 0 else big
                    if tc != tc_c:
                        better = tc > tc_c
                    elif min_gap[i] != min_gap[chosen]:
                        better = min_gap[i] > min_gap[chosen]
                    elif v[i] != v[chosen]:
                        better = v[i] < v[chosen]
                    else:
                        better = abs(w[i]) < abs(w[chosen])
                    if better:
                        chosen = i
                        tc_c = tc
    if per_cand:  # float(beta[chosen]) if chosen >= 0 else float(np.mean(beta)); rho alike
        if chosen >= 0:
            rho = rho_i[chosen]
            beta = beta_i[chosen] if kind != 2 else 0.0
        else:
            rho = pairwise_sum(rho_i, 0, nc) / nc
            beta = pairwise_sum(beta_i, 0, nc) / nc if kind != 2 else 0.0
    if chosen >= 0:
        cv = v[chosen]
        cw = w[chosen]
        cex = end[chosen, 0]
        cey = end[chosen, 1]
        for c in range(3):
            terms[c] = norm[c, chosen] if used[c] else 0.0
        terms[3] = score[chosen]
    else:  # brake toward (0, 0) within the acceleration limits
        cv = v_c - a_v * dt
        if not cv > 0.0:
            cv = 0.0
        mag = abs(w_c) - a_w * dt
        if not mag > 0.0:
            mag = 0.0
        cw = math.copysign(mag, w_c)
        cex = x
        cey = y
        for c in range(4):
            terms[c] = 0.0
    return chosen, n_adm, beta, rho, cv, cw, cex, cey


@njit
def point_gaps(occ, res, ox, oy, radius, x, y, dyn):
    """``sim._point_gaps``: gap of the robot at (x, y) to static cells/border and to the squares."""
    s = point_clearance(occ, res, ox, oy, x, y, radius + 1.0) - radius
    d = math.inf
    for k in range(dyn.shape[1]):
        h = dyn[4, k]
        g = point_box_dist(x, y, dyn[0, k] - h, dyn[1, k] - h, dyn[0, k] + h, dyn[1, k] + h) - radius
        if g < d:
            d = g
    return s, d


@njit
def near_code(x, y, dyn, pause_radius):
    """The clocks' pause test ``any(math.hypot(x_i - x, y_i - y) < pause_radius + half_i)``:
    1 yes, 0 no, 2 undecided here (a centre within 1e-12 relative of its threshold, where
    CPython's hypot and ``sqrt(dx*dx + dy*dy)`` may round apart): the caller then decides."""
    undecided = False
    for i in range(dyn.shape[1]):
        dx = dyn[0, i] - x
        dy = dyn[1, i] - y
        lim = pause_radius + dyn[4, i]
        d = math.sqrt(dx * dx + dy * dy)
        if not lim > 1e-200 or abs(d - lim) <= 1e-12 * lim:
            undecided = True
        elif d < lim:
            return 1
    return 2 if undecided else 0


@njit
def start_obstacles(of, legs, dyn, obs):
    """The squares at t = 0 into ``dyn`` and ``obs[0]``."""
    obstacle_states(of, legs, 0.0, dyn)
    for i in range(dyn.shape[1]):
        obs[0, i, 0] = dyn[0, i]
        obs[0, i, 1] = dyn[1, i]


@njit
def fused_step(occ, fp, ip, of, legs, st, dyn, rec_f, rec_i, obs, v, w, end, end_gap, min_gap, d_gap, first, phi,
               step, k, gx, gy, d_goal):
    """Control step ``step`` toward the local goal (gx, gy) from the rollouts (``v`` ... ``first``)
    of the state ``st`` (``d_goal``: the distance to the Target as the loop computed it): choose
    (v, w), record row ``step``, move one dt, move the squares to t = (step + 1) * dt (``dyn``,
    ``obs[step + 1]``) and measure the gaps; ``st`` becomes the new state.

    Returns (x, y, theta, v, w, gap_static, gap_dynamic, near) after the move (near: ``near_code``).
    """
    res = fp[0]
    ox = fp[1]
    oy = fp[2]
    dt = fp[5]
    radius = fp[6]
    x = st[0]
    y = st[1]
    th = st[2]
    rho_x = st[5]
    rho_y = st[6]
    terms = np.empty(4)
    chosen, n_adm, beta, rho, cv, cw, cex, cey = score_step(occ, fp, ip, v, w, end, end_gap, min_gap, d_gap, first,
                                                            phi, x, y, th, st[3], st[4], gx, gy, d_goal, rho_x,
                                                            rho_y, dyn, terms)
    rec_f[0, step] = step * dt
    rec_f[1, step] = x
    rec_f[2, step] = y
    rec_f[3, step] = th
    rec_f[4, step] = cv
    rec_f[5, step] = cw
    rec_f[6, step] = gx
    rec_f[7, step] = gy
    rec_f[8, step] = beta
    rec_f[9, step] = rho
    rec_f[12, step] = rho_x
    rec_f[13, step] = rho_y
    for c in range(4):
        rec_f[14 + c, step] = terms[c]
    rec_i[0, step] = k
    rec_i[1, step] = v.shape[0]
    rec_i[2, step] = n_adm
    rec_i[3, step] = chosen
    # move one cycle (the rollout's first step)
    x += cv * dt * math.cos(th)
    y += cv * dt * math.sin(th)
    th += cw * dt
    th = _pymod(th + math.pi, 2.0 * math.pi) - math.pi
    if chosen >= 0:
        rho_x = cex
        rho_y = cey
    else:
        rho_x = x
        rho_y = y
    obstacle_states(of, legs, (step + 1) * dt, dyn)
    for i in range(dyn.shape[1]):
        obs[step + 1, i, 0] = dyn[0, i]
        obs[step + 1, i, 1] = dyn[1, i]
    gs, gd = point_gaps(occ, res, ox, oy, radius, x, y, dyn)
    rec_f[10, step] = gs
    rec_f[11, step] = gd if math.isfinite(gd) else np.nan
    st[0] = x
    st[1] = y
    st[2] = th
    st[3] = cv
    st[4] = cw
    st[5] = rho_x
    st[6] = rho_y
    return x, y, th, cv, cw, gs, gd, near_code(x, y, dyn, fp[13])
