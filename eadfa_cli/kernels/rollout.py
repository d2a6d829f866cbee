"""DWA rollouts (SPEC §4, §6): one call samples the dynamic window and rolls out every candidate.

Units: metres, seconds, radians (m/s, rad/s, m/s^2, rad/s^2). Map conventions as in
``geometry.py``: ``occ`` uint8 (rows, cols), row 0 at the bottom, 1 = blocked, origin (ox, oy),
outside the map counts as blocked.

Conventions fixed here (the Python twin is ``tests/reference_dwa.py``):

- Window axis: ``lo = max(lim_lo, cur - acc*dt)``, ``hi = min(lim_hi, cur + acc*dt)``; samples
  ``lo + i*step`` for the integer ``i = 0 .. floor((hi - lo + 1e-9) / step)``, a sample within
  1e-9 of ``hi`` snapped to ``hi``, and ``hi`` appended when the last sample is more than 1e-9
  below it, so both ends are always included and no sample leaves ``[lo, hi]``; a sample within
  1e-9 of 0 is set to 0 (so a symmetric turn window has an exactly straight candidate). The step
  is the resolution, widened to ``(hi - lo) / (max_samples - 1)`` when the resolution would give
  more than ``max_samples``. ``step <= 0`` gives just ``lo`` and ``hi``. A state outside the
  limits (``lo > hi``: the window misses the limit interval) gives the one reachable value
  nearest the limits: ``cur - acc*dt`` when too fast, ``cur + acc*dt`` when too slow.
- Candidate order: v ascending (outer), w ascending (inner); candidate ``i = iv*n_w + iw``.
- Poses: ``n = max(1, floor(predict_time/dt + 0.5))``. Pose 0 is the current state; pose j
  (1..n) lies at time ``t_j = j*dt`` and is reached by the update, in this order,
  ``x += v*dt*cos(th); y += v*dt*sin(th); th += w*dt`` (x and y use the old heading). A rollout
  whose heading would turn more than ``max_turn`` over the n poses stops at pose
  ``n_w = max(1, floor(max_turn / (|w|*dt)))``: its end pose, end gap and minima are those of
  pose n_w (a rollout that loops round can end facing anywhere, so its end heading means nothing).
- The robot is the union of its cover circles (``footprint.circle_cover``; one circle of the
  radius for a disc), each at ``(cx, cy)`` in the robot frame: at a pose, a circle's centre is
  the pose's point plus its offset turned by the pose's heading. The gap of a circle is the
  clearance of its centre minus its radius; the gap of a pose is the least over the circles.
- Clearance of a point = distance to the nearest blocked cell square or the border (static) and
  to the nearest moving square or disc (dynamic; a disc: centre distance minus its radius), each capped at ``gap_cap`` + the circle's radius.
  Static clearances are exact (a list of the squares near the robot) unless that list would be
  long (fine, dense maps): then each is the clearance field's lower bound at the point
  (``clearance.field_clearance``, O(1), exact at cell centres). The per-rollout minima run over
  poses 1..n: pose 0 is excluded, so a robot already in contact can still pick a way out.
"""

import math

import numpy as np

from ._jit import inner, njit, twin
from .clearance import (
    _pose_box,
    _prune,
    _rounding_slack,
    field_clearance,
    field_upper,
    gather_limit,
    local_squares,
    nearby_dynamic,
    nearest_boxes_group,
    poses_half_side,
    sqrt_le_bound,
)
from .geometry import border_dist
from .layouts import CANDIDATE


@twin
def window_samples(cur, lim_lo, lim_hi, acc, dt, step, max_samples=0):
    """Samples of one window axis (speed or turn rate), ascending; see the module docstring.
    ``max_samples`` <= 0: no bound."""
    tol = 1e-9
    lo = max(lim_lo, cur - acc * dt)
    hi = min(lim_hi, cur + acc * dt)
    if lo > hi:
        out = np.empty(1)
        out[0] = cur - acc * dt if cur - acc * dt > lim_hi else cur + acc * dt
        return out
    if max_samples > 1 and step > 0.0 and (hi - lo) / step + 1.0 > max_samples + tol:
        step = (hi - lo) / (max_samples - 1)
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


@twin
def turn_poses(w, dt, n, max_turn):
    """The poses a rollout turning at ``w`` is followed for: n, or fewer when it would turn more
    than ``max_turn`` (rad; <= 0: no limit) over them."""
    if max_turn <= 0.0 or abs(w) * dt * n <= max_turn * (1.0 + 1e-12):
        return n
    return max(1, int(math.floor(max_turn / (abs(w) * dt) * (1.0 + 1e-12))))


@inner
def _circle_points(px, py, cos_h, sin_h, nv, nw, off_x, off_y, cx, cy):
    """``cx, cy`` = the centres of a cover circle at offset (off_x, off_y) for every candidate
    (w-major: ``k = iw*nv + iv``), given the poses ``px, py`` and the cos/sin of each w's heading
    at them."""
    for iw in range(nw):
        dx = off_x * cos_h[iw] - off_y * sin_h[iw]
        dy = off_x * sin_h[iw] + off_y * cos_h[iw]
        k0 = iw * nv
        for k in range(np.uint64(k0), np.uint64(k0 + nv)):  # unsigned: it vectorises
            cx[k] = px[k] + dx
            cy[k] = py[k] + dy


@inner
def _group_radius(min_q, min_b2, with_q, k0, k1, r_floor, cap):
    """The search radius for the candidates k0..k1-1: the largest of their least clearances so far,
    ``sqrt(min(min_q^2, min_b2))`` (``with_q``) or ``sqrt(min_b2)``, at least ``r_floor`` (just above
    the contact distance, so a contact is always seen) and at most ``cap``."""
    s2 = 0.0
    for k in range(k0, k1):
        s2 = max(s2, min(min_q[k] * min_q[k], min_b2[k]) if with_q else min_b2[k])
    return min(cap, max(r_floor, math.sqrt(s2) * (1.0 + 1e-12)))


@njit
def dwa_rollouts(occ, field, res, ox, oy, window, circles, x, y, theta, v_c, w_c, dyn, dyn_mode, want_traj,
                 future):
    """Sample the dynamic window at state (x, y, theta, v_c, w_c) and roll out every (v, w).

    Inputs: map ``occ, field, res, ox, oy`` (m; ``field`` the clearance field of ``occ``,
    ``maps.clearance_field``); ``window`` a one-element ``layouts.WINDOW`` array (limits,
    accelerations, resolutions, sample counts, dt, predict_time, and ``gap_cap``: gaps are exact
    below it and saturate at it; the turn window is symmetric, ``[-w_max, w_max]``); ``circles``
    (k, 3) the footprint's cover circles x, y, r in the robot frame; state in m, m, rad, m/s,
    rad/s; ``dyn`` the moving squares (``layouts.OBSTACLE_STATE``, may be empty) at the current
    time; ``dyn_mode`` 0 = ignore them, 1 = at their current centres for every pose,
    2 = predictive (centre + velocity * t_j at pose j, the half side + grow * t_j), 3 = a
    trajectory prediction (the centre at pose j is ``future[k, j]`` for ``dyn[k]``, the half side
    as in mode 2). ``future``: (K, n+1, 2) in mode 3, ignored (any shape, e.g. (0, 1, 2)) in the
    others. ``want_traj``: also fill the trajectories (of the robot's origin); otherwise ``traj``
    has 0 rows.

    Returns ``(cands, traj)``: ``cands`` one ``layouts.CANDIDATE`` per (v, w) (order: v outer, w
    inner, both ascending), ``traj (nc or 0, n+1, 3)`` poses 0..n, so
    ``traj[i, cands[i].first_contact]`` is the contact pose. A gap is ``gap_cap`` when nothing is
    within it.

    Speed (no result depends on it, to the last bit; ``tests/test_rollout.py`` holds it to the
    plain per-pose loop over ``squares_clearance`` / ``field_clearance`` / ``dynamic_clearance``):

    - Pose j of every candidate is computed before pose j+1 of any, and each step is a loop over
      the candidates with no float reduction across them, so it compiles to SIMD code without
      reordering a float operation (``fastmath`` stays off). Candidates with the same w share
      their headings, so cos/sin are taken once per (w, pose): the heading reached at pose j
      turns the cover circles there and steps the robot to pose j+1.
    - Static squares: those any circle can see below its cap are gathered once per call
      (``local_squares``), no farther out than the nearest obstacle allows (``gather_limit``: a
      square beyond it is never the nearest to any pose, so a large cap costs no larger scan),
      and cut to those that can be nearest to a pose at all (``_prune`` on the square the whole
      call's circles lie in); at each pose j, ``_prune`` on a box around
      circle c of every candidate keeps the few that can be nearest there (1-3 on the paper
      maps). Where the list would be too long (fine, dense maps) each circle reads the clearance
      field instead (O(1) per pose).
    - The squares are searched per group of turn rates (rollouts fanning out at most 180°),
      the working arrays w-major so that a group is one contiguous run; before a group's last
      pose the search radius is the largest clearance its rollouts have kept so far (a farther
      square can change neither a minimum nor a contact), so it shrinks as the rollouts go.
    - Moving squares that cannot come within reach of any pose are dropped once per call;
      at each pose the same ``_prune`` keeps those that can be nearest.
    - No square root per pose: the minima over the poses are kept on squared distances (min
      commutes with the monotone sqrt) and the contact test compares with
      ``sqrt_le_bound(r)``; the square roots are taken once per candidate at the end.
    """
    p = window[0]
    w_max = p.w_max
    dt = p.dt
    vs = window_samples(v_c, p.v_min, p.v_max, p.a_v, dt, p.v_res, p.v_samples)
    ws = window_samples(w_c, -w_max, w_max, p.a_w, dt, p.w_res, p.w_samples)
    n = n_poses(p.predict_time, dt)
    nv = vs.shape[0]
    nw = ws.shape[0]
    nc = nv * nw
    k_circ = circles.shape[0]
    cands = np.empty(nc, CANDIDATE)
    first_contact = np.full(nc, -1, np.int64)
    n_w = np.empty(nw, np.int64)  # the poses each turn rate is followed for
    for iw in range(nw):
        n_w[iw] = turn_poses(ws[iw], dt, n, p.max_turn)
    n_c = np.empty(nc, np.int64)
    for k in range(nc):
        n_c[k] = n_w[k // nv]
    traj = np.empty((nc if want_traj else 0, n + 1, 3))
    rows, cols = occ.shape
    wx = cols * res
    wy = rows * res
    v_abs = 0.0
    for iv in range(nv):
        v_abs = max(v_abs, abs(vs[iv]))
    # per circle: its clearance cap, the squared cap, the contact bound on squared distances,
    # whether the cap itself is a contact, and its offset from the robot's origin
    cap_c = np.empty(k_circ)
    zr_c = np.empty(k_circ)
    r_c_bound = np.empty(k_circ)
    off_c = np.empty(k_circ)
    reach_ext = 0.0  # the farthest a circle's cap reaches from the robot's origin
    cap_max = 0.0
    offset = False
    for c in range(k_circ):
        cap_c[c] = circles[c, 2] + p.gap_cap
        zr_c[c] = sqrt_le_bound(circles[c, 2])
        r_c_bound[c] = circles[c, 2] * (1.0 + 1e-12) + 1e-12
        off_c[c] = math.hypot(circles[c, 0], circles[c, 1])
        reach_ext = max(reach_ext, off_c[c] + cap_c[c])
        cap_max = max(cap_max, cap_c[c])
        offset = offset or off_c[c] != 0.0
    # steps per v; the rows of the smallest and largest step bound every pose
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
    half = poses_half_side(x, y, v_abs, dt, n, off_c, s_abs)  # a box round (x, y) holding every pose
    near_ub = field_upper(field, res, ox, oy, x, y)
    near, m, reach = local_squares(occ, res, ox, oy, x, y, v_abs, n, dt, reach_ext, p.max_squares,
                                   gather_limit(x, y, half, near_ub, cap_max))
    use_list = m >= 0
    table = dyn_mode == 3
    near_dyn = nearby_dynamic(x, y, reach, n * dt, dyn, dyn_mode, future)
    use_dyn = dyn_mode != 0 and near_dyn.shape[0] > 0
    k_near = near_dyn.shape[0] if use_dyn else 0
    # the squares are searched as boxes (pruned); the discs, few, are measured at every pose
    k_dyn = 0
    for k in range(k_near):
        k_dyn += 1 if near_dyn[k, 5] == 0.0 else 0
    k_disc = k_near - k_dyn
    sq_rows = np.empty(k_dyn, np.int64)
    disc_rows = np.empty(k_disc, np.int64)
    a = 0
    for k in range(k_near):
        if near_dyn[k, 5] == 0.0:
            sq_rows[a] = k
            a += 1
        else:
            disc_rows[k - a] = k

    # headings per w
    th_w = np.full(nw, theta)
    cos_w = np.empty(nw)  # of each w's heading before the pose's update (for the step)
    sin_w = np.empty(nw)
    cos_h = np.full(nw, math.cos(theta))  # of each w's heading at the pose (offsets, next step)
    sin_h = np.full(nw, math.sin(theta))
    # groups of turn rates whose rollouts fan out at most 180 degrees over the horizon: each is
    # pruned against a box of its own (a wide window's one box would hold most of the squares)
    spread = (ws[nw - 1] - ws[0]) * n * dt
    n_groups = min(nw, max(1, int(math.ceil(spread / math.pi - 1e-9))))
    group_edges = np.empty(n_groups + 1, np.int64)
    for g in range(n_groups + 1):
        group_edges[g] = (g * nw) // n_groups
    if use_list and m > 0:
        keep = np.empty(m, np.int64)
        m = _prune(near, m, x - half, x + half, y - half, y + half, cap_max, keep, near_ub, np.empty(m))
        for c in range(m):  # compact in place (keep is ascending)
            for e in range(4):
                near[c, e] = near[keep[c], e]

    # Per candidate, circle c, pose j: static clearance ds = sqrt(b2) if b2 < q*q ("found") else
    # q, with q = min(cap_c, border) and b2 the least squared distance to a square (this is
    # squares_clearance(near, point, q)), or q = field_clearance (not found) off the list;
    # dynamic dd = sqrt(b2d) if b2d < cap_c^2 else cap_c (dynamic_clearance). Over the poses:
    # min ds = min(min_q, sqrt(min_b2)), min_q over the poses not found and min_b2 over those
    # found; min dd from min_b2d likewise; and ds <= r_c is b2 <= zr_c (found) or q <= r_c.
    px = np.full(nc, x)
    py = np.full(nc, y)
    cx = np.empty(nc)
    cy = np.empty(nc)
    q = np.empty((k_circ, nc))
    b2 = np.empty((k_circ, nc))
    b2d = np.empty((k_circ, nc))
    min_q = np.empty((k_circ, nc))
    min_b2 = np.full((k_circ, nc), math.inf)
    min_b2d = np.empty((k_circ, nc))
    end_q = np.empty((k_circ, nc))  # q, b2, b2d at each rollout's last pose
    end_b2 = np.empty((k_circ, nc))
    end_b2d = np.empty((k_circ, nc))
    for c in range(k_circ):
        for i in range(nc):
            b2d[c, i] = cap_c[c] * cap_c[c]
            min_q[c, i] = cap_c[c]
            min_b2d[c, i] = cap_c[c] * cap_c[c]
    cand = np.empty(max(m, 0), np.int64)
    cand_d2 = np.empty(max(m, 0))
    box = np.empty((k_dyn, 4))  # the dynamic squares at the pose's time: x0, y0, x1, y1
    disc = np.empty((k_disc, 3))  # the discs at the pose's time: x, y, radius
    cand_dyn = np.empty(k_dyn, np.int64)
    cand_dyn_d2 = np.empty(k_dyn)
    if want_traj:
        for i in range(nc):
            traj[i, 0, 0] = x
            traj[i, 0, 1] = y
            traj[i, 0, 2] = theta
    for j in range(1, n + 1):
        for iw in range(nw):
            if j <= n_w[iw]:
                cos_w[iw] = cos_h[iw]  # the heading reached at the last pose
                sin_w[iw] = sin_h[iw]
                th_w[iw] += ws[iw] * dt
                if offset or j < n:  # needed for the offsets, or at the next pose
                    cos_h[iw] = math.cos(th_w[iw])
                    sin_h[iw] = math.sin(th_w[iw])
            else:  # stopped: the pose stays where it was (and so do cos_h, sin_h)
                cos_w[iw] = 0.0
                sin_w[iw] = 0.0
        for iw in range(nw):
            cw = cos_w[iw]
            sw = sin_w[iw]
            k0 = iw * nv
            for iv in range(np.uint64(0), np.uint64(nv)):  # unsigned: it vectorises
                px[k0 + iv] += step_v[iv] * cw
                py[k0 + iv] += step_v[iv] * sw
        if want_traj:
            for iv in range(nv):
                for iw in range(nw):
                    i = iv * nw + iw
                    traj[i, j, 0] = px[iw * nv + iv]
                    traj[i, j, 1] = py[iw * nv + iv]
                    traj[i, j, 2] = th_w[iw]
        if use_dyn:
            t = j * dt if dyn_mode >= 2 else 0.0
            for kk in range(k_dyn):
                k = sq_rows[kk]
                h = near_dyn[k, 4] + near_dyn[k, 6] * t  # a predictor's uncertainty grows the square
                if table:
                    fx = future[int(near_dyn[k, 7]), j, 0]
                    fy = future[int(near_dyn[k, 7]), j, 1]
                else:
                    fx = near_dyn[k, 0] + near_dyn[k, 2] * t
                    fy = near_dyn[k, 1] + near_dyn[k, 3] * t
                box[kk, 0] = fx - h
                box[kk, 1] = fy - h
                box[kk, 2] = fx + h
                box[kk, 3] = fy + h
            for kk in range(k_disc):
                k = disc_rows[kk]
                if table:
                    disc[kk, 0] = future[int(near_dyn[k, 7]), j, 0]
                    disc[kk, 1] = future[int(near_dyn[k, 7]), j, 1]
                else:
                    disc[kk, 0] = near_dyn[k, 0] + near_dyn[k, 2] * t
                    disc[kk, 1] = near_dyn[k, 1] + near_dyn[k, 3] * t
                disc[kk, 2] = near_dyn[k, 4] + near_dyn[k, 6] * t  # and the disc
        for c in range(k_circ):
            if off_c[c] == 0.0:
                pcx = px
                pcy = py
            else:  # the circle's centre at this pose, turned by the pose's own heading
                _circle_points(px, py, cos_h, sin_h, nv, nw, circles[c, 0], circles[c, 1], cx, cy)
                pcx = cx
                pcy = cy
            cap = cap_c[c]
            cap2 = cap * cap
            slack_x = 2.0 * _rounding_slack(j, abs(x) + off_c[c], s_abs)
            slack_y = 2.0 * _rounding_slack(j, abs(y) + off_c[c], s_abs)
            qc = q[c]
            bc = b2[c]
            bdc = b2d[c]
            if use_list:
                for i in range(nc):
                    qi = min(cap, border_dist(pcx[i], pcy[i], ox, oy, wx, wy))
                    qc[i] = qi
                    bc[i] = qi * qi
            else:
                for i in range(nc):
                    qc[i] = field_clearance(field, res, ox, oy, pcx[i], pcy[i], cap)
                    bc[i] = math.inf  # "not found": ds = q
            if use_dyn:
                for i in range(nc):
                    bdc[i] = cap2
            if use_list or use_dyn:
                for g in range(n_groups):
                    w0 = group_edges[g]
                    w1 = group_edges[g + 1]
                    k0 = w0 * nv
                    k1 = w1 * nv
                    xlo, xhi, ylo, yhi = _pose_box(pcx, pcy, nv, iv_lo, iv_hi, slack_x, slack_y, w0, w1)
                    # Before a rollout's last pose only a gap below its least so far can change its
                    # minimum or be a contact: the group's search radius shrinks to the largest of
                    # its candidates' minima (values found beyond it are never below them)
                    last_pose = False
                    for iw in range(w0, w1):
                        last_pose = last_pose or n_w[iw] == j
                    cap_s = cap
                    cap_d = cap
                    if not last_pose and j > 1:
                        # (each only for the squares searched: the static ones, the moving ones)
                        if use_list:
                            cap_s = _group_radius(min_q[c], min_b2[c], True, k0, k1, r_c_bound[c], cap)
                        if use_dyn:
                            cap_d = _group_radius(min_b2d[c], min_b2d[c], False, k0, k1, r_c_bound[c], cap)
                    if use_list:
                        ub = field_upper(field, res, ox, oy, 0.5 * (xlo + xhi), 0.5 * (ylo + yhi))
                        nearest_boxes_group(near, m, xlo, xhi, ylo, yhi, cap_s, cand, ub, cand_d2, pcx, pcy, bc,
                                            k0, k1)
                    if use_dyn:
                        nearest_boxes_group(box, k_dyn, xlo, xhi, ylo, yhi, cap_d, cand_dyn, math.inf, cand_dyn_d2,
                                            pcx, pcy, bdc, k0, k1)
            for kk in range(k_disc):  # a disc: (centre distance - radius)^2, 0 inside
                dcx = disc[kk, 0]
                dcy = disc[kk, 1]
                dr = disc[kk, 2]
                for i in range(nc):
                    e = max(math.hypot(pcx[i] - dcx, pcy[i] - dcy) - dr, 0.0)
                    bdc[i] = e * e if e * e < bdc[i] else bdc[i]
            r_c = circles[c, 2]
            zr = zr_c[c]
            cap_hit = cap <= r_c
            mq = min_q[c]
            mb = min_b2[c]
            mbd = min_b2d[c]
            eq = end_q[c]
            eb = end_b2[c]
            ebd = end_b2d[c]
            for i in range(nc):
                qi = qc[i]
                z = bc[i]
                zd = bdc[i]
                live = j <= n_c[i]  # a stopped rollout adds nothing
                found = z < qi * qi
                zf = z if found & live else math.inf
                qf = math.inf if found | (not live) else qi
                zdf = zd if live else cap2
                mb[i] = zf if zf < mb[i] else mb[i]
                mq[i] = qf if qf < mq[i] else mq[i]
                mbd[i] = zdf if zdf < mbd[i] else mbd[i]
                # ds <= r, dd <= r; no and/or (branch-free, so the loop vectorises)
                hit_s = (z <= zr) if found else (qi <= r_c)
                hit_d = (zd <= zr) if zd < cap2 else cap_hit
                fc = first_contact[i]
                first_contact[i] = j if (fc < 0) & (hit_s | hit_d) & live else fc
                last = j == n_c[i]
                eq[i] = qi if last else eq[i]
                eb[i] = z if last else eb[i]
                ebd[i] = zd if last else ebd[i]
    for iv in range(nv):
        for iw in range(nw):
            cd = cands[iv * nw + iw]
            i = iw * nv + iv  # the working arrays are w-major
            cd.v = vs[iv]
            cd.w = ws[iw]
            cd.end_x = px[i]
            cd.end_y = py[i]
            cd.end_theta = th_w[iw]
            end_gap = math.inf
            static_gap = math.inf
            dynamic_gap = math.inf
            min_gap = math.inf
            for c in range(k_circ):
                cap = cap_c[c]
                r_c = circles[c, 2]
                ds = math.sqrt(end_b2[c, i]) if end_b2[c, i] < end_q[c, i] * end_q[c, i] else end_q[c, i]
                dd = math.sqrt(end_b2d[c, i]) if end_b2d[c, i] < cap * cap else cap
                s_min = min(min_q[c, i], math.sqrt(min_b2[c, i]))
                d_min = math.sqrt(min_b2d[c, i]) if min_b2d[c, i] < cap * cap else cap
                end_gap = min(end_gap, min(ds, dd, cap) - r_c)
                static_gap = min(static_gap, s_min - r_c)
                dynamic_gap = min(dynamic_gap, d_min - r_c)
                min_gap = min(min_gap, min(s_min, d_min) - r_c)
            cd.end_gap = end_gap
            cd.static_gap = static_gap
            cd.dynamic_gap = dynamic_gap
            cd.min_gap = min_gap
            cd.first_contact = first_contact[i]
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
