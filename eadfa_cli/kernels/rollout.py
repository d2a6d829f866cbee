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
from .layouts import CANDIDATE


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
def nearby_dynamic(px, py, reach, horizon, dyn, dyn_mode):
    """The moving squares of ``dyn`` (``layouts.OBSTACLE_STATE``) that can come within ``reach``
    of (px, py) over ``horizon`` seconds (mode 2; mode 1: as they stand), compacted into a (k, 5)
    array x, y, vx, vy, half."""
    k_all = dyn.shape[0]
    out = np.empty((k_all, 5))
    m = 0
    for k in range(k_all):
        o = dyn[k]
        h = o.half
        travel = math.hypot(o.vx, o.vy) * horizon if dyn_mode == 2 else 0.0
        d = point_box_dist(px, py, o.x - h, o.y - h, o.x + h, o.y + h)
        if d <= reach + travel * (1.0 + 1e-9) + 1e-9:
            out[m, 0] = o.x
            out[m, 1] = o.y
            out[m, 2] = o.vx
            out[m, 3] = o.vy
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
def _rounding_slack(j, x, step_abs):
    """A bound on the rounding error of a coordinate after the j updates ``x += step*c``
    (|c| <= 1, |step| <= step_abs): each update adds at most 2^-53 * (|x_k| + |step|), and
    |x_k| <= |x| + j*step_abs + 1; 1e-15 is nine times 2^-53."""
    return 1e-15 * j * (abs(x) + (j + 2) * step_abs + 1.0)


@njit
def _pose_box(px, py, nw, i_lo, i_hi, slack_x, slack_y):
    """A box (xlo, xhi, ylo, yhi) holding pose j of every candidate, from 2*nw of them.

    Candidates with the same w share their headings, so the exact position of candidate (v, w) is
    linear in its step v*dt, and the computed one is within the rounding slack of it: the rows of
    the smallest (start index ``i_lo``) and largest (``i_hi``) step, widened by twice the slack
    (passed in), hold every row.
    """
    xlo = px[i_lo]
    xhi = xlo
    ylo = py[i_lo]
    yhi = ylo
    for iw in range(nw):
        for i in (i_lo + iw, i_hi + iw):
            xlo = min(xlo, px[i])
            xhi = max(xhi, px[i])
            ylo = min(ylo, py[i])
            yhi = max(yhi, py[i])
    return xlo - slack_x, xhi + slack_x, ylo - slack_y, yhi + slack_y


@njit
def _prune(sq, m, xlo, xhi, ylo, yhi, cap, out):
    """The boxes among sq[:m] (rows x0, y0, x1, y1) that can be the nearest one, at a distance
    below ``cap``, to some point of the box [xlo, xhi] x [ylo, yhi]: their indices in
    ``out[:count]``; returns count.

    Every point of the box lies within ``r`` (half its diagonal) of its centre c, so its nearest
    square is closer than ``u = min(cap, dist(c, the square nearest to c) + r)``; a square farther
    than ``u`` from the whole box is never the minimum (nor below ``cap``). The margin ``tol``, far
    above any rounding error (a computed squared distance is within 4 * 2^-53 of the exact one,
    relatively), keeps every square whose computed distance could tie or win, so the minimum over
    the kept squares is bit-identical to the minimum over all of them.
    """
    cx = 0.5 * (xlo + xhi)
    cy = 0.5 * (ylo + yhi)
    r = 0.5 * math.hypot(xhi - xlo, yhi - ylo)
    best2 = math.inf
    for k in range(m):
        dx = max(sq[k, 0] - cx, 0.0, cx - sq[k, 2])
        dy = max(sq[k, 1] - cy, 0.0, cy - sq[k, 3])
        d2 = dx * dx + dy * dy
        if d2 < best2:
            best2 = d2
    tol = 1e-6 + 1e-9 * (abs(cx) + abs(cy) + r)
    u = min(cap, math.sqrt(best2) + r) + tol
    u2 = u * u
    count = 0
    for k in range(m):
        dx = max(sq[k, 0] - xhi, 0.0, xlo - sq[k, 2])
        dy = max(sq[k, 1] - yhi, 0.0, ylo - sq[k, 3])
        if dx * dx + dy * dy <= u2:
            out[count] = k
            count += 1
    return count


@njit
def _min_box_d2(px, py, x0, y0, x1, y1, b2):
    """``b2[i] = min(b2[i], squared distance from (px[i], py[i]) to the box)`` for every i.

    Element-wise (no reduction across i), so the loop vectorises without reordering any float
    operation; the squared distance is computed as in ``squares_clearance``, and a minimum does
    not depend on the order it is taken in.
    """
    for i in range(px.shape[0]):
        dx = max(x0 - px[i], 0.0, px[i] - x1)
        dy = max(y0 - py[i], 0.0, py[i] - y1)
        d2 = dx * dx + dy * dy
        b2[i] = d2 if d2 < b2[i] else b2[i]


@njit
def sqrt_le_bound(r):
    """The largest float z >= 0 with ``sqrt(z) <= r``, so that ``sqrt(z) <= r`` exactly when
    ``z <= sqrt_le_bound(r)`` for every float z >= 0 (sqrt is correctly rounded, hence monotone).
    -1 when no z qualifies (r < 0); NaN for NaN (no comparison is true)."""
    if not r >= 0.0:
        return -1.0 if r < 0.0 else r
    if r == math.inf:
        return r
    z = r * r
    while z > 0.0 and math.sqrt(z) > r:
        z = np.nextafter(z, 0.0)
    while math.sqrt(np.nextafter(z, math.inf)) <= r:
        z = np.nextafter(z, math.inf)
    return z


@njit
def dwa_rollouts(occ, res, ox, oy, window, x, y, theta, v_c, w_c, dyn, dyn_mode, want_traj):
    """Sample the dynamic window at state (x, y, theta, v_c, w_c) and roll out every (v, w).

    Inputs: map ``occ, res, ox, oy`` (m); ``window`` a one-element ``layouts.WINDOW`` array (the
    limits, accelerations, resolutions, dt, predict_time, the robot's radius and the clearance
    ``cap``: clearances are exact below it and saturate at it, and no static scan looks further;
    the turn window is symmetric, ``[-w_max, w_max]``); state in m, m, rad, m/s, rad/s; ``dyn``
    the moving squares (``layouts.OBSTACLE_STATE``, may be empty) at the current time;
    ``dyn_mode`` 0 = ignore them, 1 = at their current centres for every pose, 2 = predictive
    (centre + velocity * t_j at pose j). ``want_traj``: also fill the trajectories; otherwise
    ``traj`` has 0 rows.

    Returns ``(cands, traj)``: ``cands`` one ``layouts.CANDIDATE`` per (v, w) (order: v outer, w
    inner, both ascending), ``traj (nc or 0, n+1, 3)`` poses 0..n, so
    ``traj[i, cands[i].first_contact]`` is the contact pose. A gap is ``cap - radius`` when nothing
    is within cap.

    Speed (no result depends on it, to the last bit; ``tests/test_rollout.py`` holds it to the
    plain per-pose loop over ``squares_clearance`` / ``static_clearance`` /
    ``dynamic_clearance``):

    - Pose j of every candidate is computed before pose j+1 of any, and each step is a loop over
      the candidates with no float reduction across them, so it compiles to SIMD code without
      reordering a float operation (``fastmath`` stays off). Candidates with the same w share
      their headings, so cos/sin are taken once per (w, pose).
    - Static squares: those any pose can see below ``cap`` are gathered once per call
      (``local_squares``) and cut to those that can be nearest to a pose at all (``_prune`` on
      the square the whole call's poses lie in); at each pose j, ``_prune`` on a box around pose
      j of every candidate keeps the few that can be nearest there (1-3 on the paper maps). Where
      the list would be too long (fine, dense maps) each pose runs the capped cell scan
      ``static_clearance`` instead, capped before the end pose at the rollout's running minimum
      (only a smaller value can change an output) and at the 1-Lipschitz bound
      ``d0 + |p_j - p_0|`` from the clearance ``d0`` of the current pose.
    - Moving squares that cannot come within ``cap`` of any pose are dropped once per call;
      at each pose the same ``_prune`` keeps those that can be nearest.
    - No square root per pose: the minima over the poses are kept on squared distances (min
      commutes with the monotone sqrt) and the contact test compares with
      ``sqrt_le_bound(radius)``; the square roots are taken once per candidate at the end.
    """
    p = window[0]
    v_min = p.v_min
    v_max = p.v_max
    w_max = p.w_max
    a_v = p.a_v
    a_w = p.a_w
    dt = p.dt
    radius = p.radius
    cap = p.cap
    vs = window_samples(v_c, v_min, v_max, a_v, dt, p.v_res)
    ws = window_samples(w_c, -w_max, w_max, a_w, dt, p.w_res)
    n = n_poses(p.predict_time, dt)
    nv = vs.shape[0]
    nw = ws.shape[0]
    nc = nv * nw
    cands = np.empty(nc, CANDIDATE)
    first_contact = np.full(nc, -1, np.int64)
    traj = np.empty((nc if want_traj else 0, n + 1, 3))
    tol = 1e-9
    rows, cols = occ.shape
    wx = cols * res
    wy = rows * res
    v_abs = 0.0
    for iv in range(nv):
        v_abs = max(v_abs, abs(vs[iv]))
    near, m, reach = local_squares(occ, res, ox, oy, x, y, v_abs, n, dt, cap)
    use_list = m >= 0
    # d0 == cap means "cap or more"; the bound d0 + |p - p0| is then >= cap and never binds
    d0 = cap if use_list else static_clearance(occ, res, ox, oy, x, y, cap)
    near_dyn = nearby_dynamic(x, y, reach, n * dt, dyn, dyn_mode)
    use_dyn = dyn_mode != 0 and near_dyn.shape[0] > 0
    k_dyn = near_dyn.shape[0] if use_dyn else 0

    # headings per w, steps per v; the rows of the smallest and largest step bound every pose
    th_w = np.full(nw, theta)
    cos_w = np.empty(nw)
    sin_w = np.empty(nw)
    step_v = np.empty(nv)
    for iv in range(nv):
        step_v[iv] = vs[iv] * dt
    iv_lo = 0
    iv_hi = 0
    for iv in range(nv):
        if step_v[iv] < step_v[iv_lo]:
            iv_lo = iv
        if step_v[iv] > step_v[iv_hi]:
            iv_hi = iv
    s_abs = max(abs(step_v[iv_lo]), abs(step_v[iv_hi]))
    if use_list and m > 0:
        # every pose lies within v_abs*dt*n of (x, y) (as in local_squares), plus rounding
        half = v_abs * dt * n * (1.0 + 1e-9) + 1e-9 + 2.0 * _rounding_slack(n, abs(x) + abs(y), s_abs)
        keep = np.empty(m, np.int64)
        m = _prune(near, m, x - half, x + half, y - half, y + half, cap, keep)
        for c in range(m):  # compact in place (keep is ascending)
            for e in range(4):
                near[c, e] = near[keep[c], e]

    # Per candidate at pose j: static clearance ds_j = sqrt(b2) if b2 < q*q ("found") else q,
    # with q = min(cap, border) and b2 the least squared distance to a square (this is
    # squares_clearance(near, p, q)); dynamic dd_j = sqrt(b2d) if b2d < cap^2 else cap
    # (dynamic_clearance). Over the poses: min_j ds_j = min(min_q, sqrt(min_b2)), min_q over
    # the poses not found and min_b2 over those found; min_j dd_j from min_b2d likewise; and
    # ds_j <= radius is b2 <= zr (found) or q <= radius (not found).
    px = np.full(nc, x)
    py = np.full(nc, y)
    q = np.empty(nc)
    b2 = np.empty(nc)
    cap2 = cap * cap
    b2d = np.full(nc, cap2)
    min_q = np.full(nc, cap)
    min_b2 = np.full(nc, math.inf)
    min_b2d = np.full(nc, cap2)
    zr = sqrt_le_bound(radius)
    cap_hit = cap <= radius
    cand = np.empty(max(m, 0), np.int64)
    box = np.empty((k_dyn, 4))  # the dynamic squares at the pose's time: x0, y0, x1, y1
    cand_dyn = np.empty(k_dyn, np.int64)
    if want_traj:
        for i in range(nc):
            traj[i, 0, 0] = x
            traj[i, 0, 1] = y
            traj[i, 0, 2] = theta
    for j in range(1, n + 1):
        for iw in range(nw):
            cos_w[iw] = math.cos(th_w[iw])
            sin_w[iw] = math.sin(th_w[iw])
            th_w[iw] += ws[iw] * dt
        for iv in range(nv):
            step = step_v[iv]
            i0 = iv * nw
            for iw in range(nw):
                px[i0 + iw] += step * cos_w[iw]
                py[i0 + iw] += step * sin_w[iw]
        if want_traj:
            for iv in range(nv):
                for iw in range(nw):
                    i = iv * nw + iw
                    traj[i, j, 0] = px[i]
                    traj[i, j, 1] = py[i]
                    traj[i, j, 2] = th_w[iw]
        if use_list or use_dyn:
            xlo, xhi, ylo, yhi = _pose_box(px, py, nw, iv_lo * nw, iv_hi * nw,
                                           2.0 * _rounding_slack(j, x, s_abs),
                                           2.0 * _rounding_slack(j, y, s_abs))
        if use_list:
            for i in range(nc):
                qi = min(cap, border_dist(px[i], py[i], ox, oy, wx, wy))
                q[i] = qi
                b2[i] = qi * qi
            nk = _prune(near, m, xlo, xhi, ylo, yhi, cap, cand)
            for kk in range(nk):
                k = cand[kk]
                _min_box_d2(px, py, near[k, 0], near[k, 1], near[k, 2], near[k, 3], b2)
        else:
            for i in range(nc):
                qi = cap if j == n else min(min_q[i], math.sqrt(min_b2[i]))  # the running minimum
                ub = d0 + math.hypot(px[i] - x, py[i] - y) + tol
                if ub < qi:
                    qi = ub
                q[i] = static_clearance(occ, res, ox, oy, px[i], py[i], qi)  # = min(d_j, qi)
                b2[i] = math.inf  # "not found": ds_j = q
        if use_dyn:
            t = j * dt if dyn_mode == 2 else 0.0
            for k in range(k_dyn):
                cx = near_dyn[k, 0] + near_dyn[k, 2] * t
                cy = near_dyn[k, 1] + near_dyn[k, 3] * t
                h = near_dyn[k, 4]
                box[k, 0] = cx - h
                box[k, 1] = cy - h
                box[k, 2] = cx + h
                box[k, 3] = cy + h
            for i in range(nc):
                b2d[i] = cap2
            nk = _prune(box, k_dyn, xlo, xhi, ylo, yhi, cap, cand_dyn)
            for kk in range(nk):
                k = cand_dyn[kk]
                _min_box_d2(px, py, box[k, 0], box[k, 1], box[k, 2], box[k, 3], b2d)
        for i in range(nc):
            qi = q[i]
            z = b2[i]
            zd = b2d[i]
            found = z < qi * qi
            zf = z if found else math.inf
            qf = math.inf if found else qi
            min_b2[i] = zf if zf < min_b2[i] else min_b2[i]
            min_q[i] = qf if qf < min_q[i] else min_q[i]
            min_b2d[i] = zd if zd < min_b2d[i] else min_b2d[i]
            # ds_j <= radius, dd_j <= radius; no and/or (branch-free, so the loop vectorises)
            hit_s = (z <= zr) if found else (qi <= radius)
            hit_d = (zd <= zr) if zd < cap2 else cap_hit
            fc = first_contact[i]
            first_contact[i] = j if (fc < 0) & (hit_s | hit_d) else fc
    for iv in range(nv):
        for iw in range(nw):
            i = iv * nw + iw
            c = cands[i]
            c.v = vs[iv]
            c.w = ws[iw]
            c.end_x = px[i]
            c.end_y = py[i]
            c.end_theta = th_w[iw]
            ds = math.sqrt(b2[i]) if b2[i] < q[i] * q[i] else q[i]
            dd = math.sqrt(b2d[i]) if b2d[i] < cap2 else cap
            s_min = min(min_q[i], math.sqrt(min_b2[i]))
            d_min = math.sqrt(min_b2d[i]) if min_b2d[i] < cap2 else cap
            c.end_gap = min(ds, dd, cap) - radius
            c.static_gap = s_min - radius
            c.dynamic_gap = d_min - radius
            c.min_gap = min(s_min, d_min) - radius
            c.first_contact = first_contact[i]
    return cands, traj


@njit
def combine_footprints(cands, present):
    """The union of two footprints of the moving squares, in place on ``cands``: the per-pose
    minimum of two rollouts' dynamic clearances is the minimum of their minima (they share the
    static part), and the earlier first contact wins. ``present``: the same window rolled out
    against the squares where they stand now (mode 1)."""
    for i in range(cands.shape[0]):
        c = cands[i]
        o = present[i]
        a = c.first_contact
        b = o.first_contact
        if a >= 0 and b >= 0:
            c.first_contact = a if a < b else b
        else:
            c.first_contact = a if a > b else b
        c.end_gap = min(c.end_gap, o.end_gap)
        c.min_gap = min(c.min_gap, o.min_gap)
        c.dynamic_gap = min(c.dynamic_gap, o.dynamic_gap)
