"""DWA rollouts (SPEC §4, §6): one call samples the dynamic window and rolls out every candidate.

Units: metres, seconds, radians (m/s, rad/s, m/s^2, rad/s^2). Map conventions as in
``geometry.py``: ``occ`` uint8 (rows, cols), row 0 at the bottom, 1 = blocked, origin (ox, oy),
outside the map counts as blocked.

Conventions fixed here (the Python twin is ``tests/reference_dwa.py``):

- Window axis: ``lo = max(lim_lo, cur - acc*dt)``, ``hi = min(lim_hi, cur + acc*dt)``; samples
  ``lo + i*step`` for the integer ``i = 0 .. floor((hi - lo + 1e-9) / step)``, a sample within
  1e-9 of ``hi`` snapped to ``hi``, and ``hi`` appended when the last sample is more than 1e-9
  below it, so both ends are always included and no sample leaves ``[lo, hi]``; a sample within
  1e-9 of 0 is set to 0 (so a symmetric turn window has an exactly straight candidate). ``step <= 0``
  gives just ``lo`` and ``hi``. A state outside the limits (``lo > hi``: the window misses the
  limit interval) gives the one reachable value nearest the limits: ``cur - acc*dt`` when too
  fast, ``cur + acc*dt`` when too slow.
- Candidate order: v ascending (outer), w ascending (inner); candidate ``i = iv*n_w + iw``.
- Poses: ``n = max(1, floor(predict_time/dt + 0.5))``. Pose 0 is the current state; pose j
  (1..n) lies at time ``t_j = j*dt`` and is reached by the update, in this order,
  ``x += v*dt*cos(th); y += v*dt*sin(th); th += w*dt`` (x and y use the old heading).
- Clearance of a pose = distance to the nearest blocked cell square or the border (static) and to
  the nearest dynamic square (dynamic), each capped at ``cap``; gap = clearance - radius. The
  per-rollout minima run over poses 1..n: pose 0 is excluded, so a robot already in contact can
  still pick a way out.
"""

import math

import numpy as np

from ._jit import njit
from .geometry import border_dist, point_box_dist


@njit
def window_samples(cur, lim_lo, lim_hi, acc, dt, step):
    """Samples of one window axis (speed or turn rate), ascending; see the module docstring."""
    tol = 1e-9
    lo = max(lim_lo, cur - acc * dt)
    hi = min(lim_hi, cur + acc * dt)
    if lo > hi:
        out = np.empty(1)
        out[0] = cur - acc * dt if cur - acc * dt > lim_hi else cur + acc * dt
        return out
    count = 0
    if step > 0.0:
        count = int(math.floor((hi - lo + tol) / step))
    last = lo + count * step
    extra = 1 if hi - last > tol else 0
    out = np.empty(count + 1 + extra)
    for i in range(count + 1):
        out[i] = lo + i * step
    if extra == 1:
        out[count + 1] = hi
    else:
        out[count] = hi  # within tol of hi (or hi == lo): snap, never above the limit
    for i in range(out.shape[0]):
        if abs(out[i]) <= tol:
            out[i] = 0.0  # an exact straight / standing candidate
    return out


@njit
def n_poses(predict_time, dt):
    """Rollout poses after the current one: ``round(predict_time/dt)``, at least 1."""
    return max(1, int(math.floor(predict_time / dt + 0.5)))


@njit
def static_clearance(occ, res, ox, oy, px, py, cap):
    """``min(cap, distance to the nearest blocked square or the border)``, exact below ``cap``.

    The point case of ``geometry.point_clearance`` on squared distances (one square root per
    query, not per cell), visiting rows outward from the point and narrowing each row's column
    span to the best distance found so far.
    """
    rows, cols = occ.shape
    best = min(cap, border_dist(px, py, ox, oy, cols * res, rows * res))
    if best <= 0.0:
        return best
    best2 = best * best
    found = False
    pr = int(math.floor((py - oy) / res))
    r0 = max(0, int(math.floor((py - best - oy) / res)))
    r1 = min(rows - 1, int(math.floor((py + best - oy) / res)))
    # rows pr, pr+1, pr-1, pr+2, ... : near rows first so the span shrinks early
    span = max(r1 - pr, pr - r0)
    for k in range(2 * span + 1):
        r = pr + (k + 1) // 2 if k % 2 == 1 else pr - k // 2
        if r < r0 or r > r1:
            continue
        dy = max(oy + r * res - py, 0.0, py - (oy + (r + 1) * res))
        dy2 = dy * dy
        if dy2 >= best2:
            continue
        reach = math.sqrt(best2 - dy2)
        c0 = max(0, int(math.floor((px - reach - ox) / res)))
        c1 = min(cols - 1, int(math.floor((px + reach - ox) / res)))
        for c in range(c0, c1 + 1):
            if occ[r, c] != 0:
                dx = max(ox + c * res - px, 0.0, px - (ox + (c + 1) * res))
                d2 = dx * dx + dy2
                if d2 < best2:
                    best2 = d2
                    found = True
    return math.sqrt(best2) if found else best


@njit
def nearby_blocked_squares(occ, res, ox, oy, px, py, reach, max_count):
    """Blocked cell squares within ``reach`` of (px, py) as rows (x0, y0, x1, y1).

    Returns (squares, count); ``count = -1`` (and no rows) when there are more than ``max_count``.
    """
    rows, cols = occ.shape
    c0 = max(0, int(math.floor((px - reach - ox) / res)))
    c1 = min(cols - 1, int(math.floor((px + reach - ox) / res)))
    r0 = max(0, int(math.floor((py - reach - oy) / res)))
    r1 = min(rows - 1, int(math.floor((py + reach - oy) / res)))
    out = np.empty((max_count, 4))
    m = 0
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            if occ[r, c] != 0:
                x0 = ox + c * res
                y0 = oy + r * res
                x1 = ox + (c + 1) * res
                y1 = oy + (r + 1) * res
                if point_box_dist(px, py, x0, y0, x1, y1) <= reach:
                    if m == max_count:
                        return out[:0], -1
                    out[m, 0] = x0
                    out[m, 1] = y0
                    out[m, 2] = x1
                    out[m, 3] = y1
                    m += 1
    return out[:m], m


@njit
def local_squares(occ, res, ox, oy, x, y, v_abs, n, dt, cap):
    """The static squares a rollout from (x, y) at speeds up to ``v_abs`` can meet below ``cap``.

    Every pose lies within ``v_abs*dt*n`` of (x, y), so only squares within
    ``reach = v_abs*dt*n + cap`` of it matter. Returns (squares, count, reach); when the count
    would exceed what a capped cell scan costs, count = -1 and the caller scans instead (both
    give the same exact value; this is only a speed choice).
    """
    reach = v_abs * dt * n * (1.0 + 1e-9) + cap + 1e-9
    span = 2.0 * cap / res + 2.0
    max_list = 16 + int(0.5 * span * span)
    near, m = nearby_blocked_squares(occ, res, ox, oy, x, y, reach, max_list)
    return near, m, reach


@njit
def squares_clearance(sq, px, py, best):
    """``min(best, distance to the nearest square of sq)`` on squared distances."""
    best2 = best * best
    found = False
    for k in range(sq.shape[0]):
        dx = max(sq[k, 0] - px, 0.0, px - sq[k, 2])
        dy = max(sq[k, 1] - py, 0.0, py - sq[k, 3])
        d2 = dx * dx + dy * dy
        if d2 < best2:
            best2 = d2
            found = True
    return math.sqrt(best2) if found else best


@njit
def nearby_dynamic(px, py, reach, horizon, dyn_x, dyn_y, dyn_vx, dyn_vy, dyn_h, dyn_mode):
    """The dynamic squares that can come within ``reach`` of (px, py) over ``horizon`` seconds
    (mode 2; mode 1: as they stand), compacted into a (k, 5) array x, y, vx, vy, h."""
    k_all = dyn_x.shape[0]
    out = np.empty((k_all, 5))
    m = 0
    for k in range(k_all):
        h = dyn_h[k]
        travel = math.hypot(dyn_vx[k], dyn_vy[k]) * horizon if dyn_mode == 2 else 0.0
        d = point_box_dist(px, py, dyn_x[k] - h, dyn_y[k] - h, dyn_x[k] + h, dyn_y[k] + h)
        if d <= reach + travel * (1.0 + 1e-9) + 1e-9:
            out[m, 0] = dyn_x[k]
            out[m, 1] = dyn_y[k]
            out[m, 2] = dyn_vx[k]
            out[m, 3] = dyn_vy[k]
            out[m, 4] = h
            m += 1
    return out[:m]


@njit
def dynamic_clearance(px, py, t, dyn, cap):
    """``min(cap, distance to the nearest square of dyn)`` (rows x, y, vx, vy, half side), each
    centre moved by velocity * t."""
    best2 = cap * cap
    found = False
    for k in range(dyn.shape[0]):
        cx = dyn[k, 0] + dyn[k, 2] * t
        cy = dyn[k, 1] + dyn[k, 3] * t
        h = dyn[k, 4]
        dx = max(cx - h - px, 0.0, px - (cx + h))
        dy = max(cy - h - py, 0.0, py - (cy + h))
        d2 = dx * dx + dy * dy
        if d2 < best2:
            best2 = d2
            found = True
    return math.sqrt(best2) if found else cap


@njit
def dwa_rollouts(occ, res, ox, oy,
                 x, y, theta, v_c, w_c,
                 v_min, v_max, w_max, a_v, a_w, v_res, w_res, dt, predict_time,
                 radius, cap,
                 dyn_x, dyn_y, dyn_vx, dyn_vy, dyn_h, dyn_mode,
                 want_traj):
    """Sample the dynamic window at state (x, y, theta, v_c, w_c) and roll out every (v, w).

    Inputs: map ``occ, res, ox, oy`` (m); state in m, m, rad, m/s, rad/s; limits ``v_min, v_max``
    (m/s), ``w_max`` (rad/s, the window is symmetric ``[-w_max, w_max]``), ``a_v`` (m/s^2),
    ``a_w`` (rad/s^2), resolutions ``v_res`` (m/s), ``w_res`` (rad/s); ``dt``, ``predict_time``
    (s); robot ``radius`` (m); ``cap`` (m, > radius): clearances are exact below it and saturate
    at it, and no static scan looks further. Dynamic obstacles: float64 arrays (K may be 0) of
    centres ``dyn_x, dyn_y`` at the current time (m), velocities ``dyn_vx, dyn_vy`` (m/s) and half
    sides ``dyn_h`` (m) of axis-aligned squares; ``dyn_mode`` 0 = ignore them, 1 = at their current
    centres for every pose, 2 = predictive (centre + velocity * t_j at pose j).
    ``want_traj``: also fill the trajectories; otherwise ``traj`` has 0 rows.

    Returns, per candidate i (order: v outer, w inner, both ascending):
    ``v (nc,), w (nc,), end (nc, 3)`` pose n as x, y, theta; ``end_gap (nc,)`` gap at pose n
    (static and dynamic together); ``min_gap (nc,)`` minimum gap over poses 1..n;
    ``static_gap, dynamic_gap (nc,)`` the same minimum against static cells + border only and
    against dynamic squares only (``cap - radius`` when none within cap); ``first_contact
    (nc,) int64`` the first pose j in 1..n with gap <= 0, else -1; ``traj (nc or 0, n+1, 3)``
    poses 0..n, so ``traj[i, first_contact[i]]`` is the contact pose.

    Speed (no result depends on it): the blocked squares any pose can see below ``cap`` are
    gathered once per call (``local_squares``) and each pose loops over that short list; where
    there are too many (fine, dense maps) each pose runs the capped cell scan
    ``static_clearance`` instead. Before the end pose a query is capped at the rollout's running
    minimum (only a smaller value can change an output), and the scan also at the 1-Lipschitz
    bound ``d0 + |p_j - p_0|`` from the clearance ``d0`` of the current pose. Dynamic squares
    that cannot come within ``cap`` of any pose are dropped once per call.
    """
    vs = window_samples(v_c, v_min, v_max, a_v, dt, v_res)
    ws = window_samples(w_c, -w_max, w_max, a_w, dt, w_res)
    n = n_poses(predict_time, dt)
    nv = vs.shape[0]
    nw = ws.shape[0]
    nc = nv * nw
    out_v = np.empty(nc)
    out_w = np.empty(nc)
    end = np.empty((nc, 3))
    end_gap = np.empty(nc)
    min_gap = np.empty(nc)
    static_gap = np.empty(nc)
    dynamic_gap = np.empty(nc)
    first_contact = np.full(nc, -1, np.int64)
    traj = np.empty((nc if want_traj else 0, n + 1, 3))
    tol = 1e-9
    rows, cols = occ.shape
    wx = cols * res
    wy = rows * res
    # d0 == cap means "cap or more"; the bound d0 + |p - p0| is then >= cap and never binds
    d0 = static_clearance(occ, res, ox, oy, x, y, cap)
    v_abs = 0.0
    for iv in range(nv):
        v_abs = max(v_abs, abs(vs[iv]))
    near, m, reach = local_squares(occ, res, ox, oy, x, y, v_abs, n, dt, cap)
    use_list = m >= 0
    dyn = nearby_dynamic(x, y, reach, n * dt, dyn_x, dyn_y, dyn_vx, dyn_vy, dyn_h, dyn_mode)
    use_dyn = dyn_mode != 0 and dyn.shape[0] > 0
    for iv in range(nv):
        v = vs[iv]
        step = v * dt
        for iw in range(nw):
            w = ws[iw]
            i = iv * nw + iw
            px = x
            py = y
            th = theta
            if want_traj:
                traj[i, 0, 0] = px
                traj[i, 0, 1] = py
                traj[i, 0, 2] = th
            s_min = cap
            d_min = cap
            ds = cap
            dd = cap
            first = -1
            for j in range(1, n + 1):
                px += step * math.cos(th)
                py += step * math.sin(th)
                th += w * dt
                if want_traj:
                    traj[i, j, 0] = px
                    traj[i, j, 1] = py
                    traj[i, j, 2] = th
                q = cap if j == n else s_min
                if use_list:
                    q = min(q, border_dist(px, py, ox, oy, wx, wy))
                    ds = squares_clearance(near, px, py, q)  # = min(d_j, q)
                else:
                    ub = d0 + math.hypot(px - x, py - y) + tol
                    if ub < q:
                        q = ub
                    ds = static_clearance(occ, res, ox, oy, px, py, q)  # = min(d_j, q)
                if ds < s_min:
                    s_min = ds
                if use_dyn:
                    t = j * dt if dyn_mode == 2 else 0.0
                    dd = dynamic_clearance(px, py, t, dyn, cap)
                    if dd < d_min:
                        d_min = dd
                # ds is exact whenever it is <= the running minimum, so this is exact too
                if first < 0 and min(ds, dd) <= radius:
                    first = j
            out_v[i] = v
            out_w[i] = w
            end[i, 0] = px
            end[i, 1] = py
            end[i, 2] = th
            end_gap[i] = min(ds, dd, cap) - radius
            static_gap[i] = s_min - radius
            dynamic_gap[i] = d_min - radius
            min_gap[i] = min(s_min, d_min) - radius
            first_contact[i] = first
    return out_v, out_w, end, end_gap, min_gap, static_gap, dynamic_gap, first_contact, traj
