"""Clearance helpers of the rollout kernel (SPEC §1): distances from points to blocked cell
squares, the map border and moving squares, and the exact pruning that keeps the per-pose work
small. Conventions as in ``geometry.py``: ``occ`` uint8 (rows, cols), row 0 at the bottom,
1 = blocked, origin (ox, oy), outside the map counts as blocked.
"""

import math

import numpy as np

from ._jit import inner, twin
from .geometry import point_box_dist


@twin
def field_clearance(field, res, ox, oy, px, py, cap):
    """``min(cap, a lower bound of the distance from (px, py) to the nearest blocked square or
    the border)`` from the clearance field (``maps.clearance_field``, exact at cell centres).

    The distance is 1-Lipschitz, so ``field[c] - |p - centre(c)|`` bounds it from below for
    every cell c; the bound takes the best of the four cell centres around p, floored at 0 (0 off
    the map). It is exact at a cell centre and at most ``sqrt(2) * res`` below the exact value
    anywhere (on dense 0.05 m clutter: 4 mm on average, 1.5 cm at the 95th percentile). O(1): the
    cost does not depend on the map's resolution."""
    rows, cols = field.shape
    if not (ox <= px < ox + cols * res and oy <= py < oy + rows * res):
        return 0.0
    c0 = int(math.floor((px - ox) / res - 0.5))
    r0 = int(math.floor((py - oy) / res - 0.5))
    best = 0.0
    for r in range(max(r0, 0), min(r0 + 2, rows)):
        for c in range(max(c0, 0), min(c0 + 2, cols)):
            d = field[r, c] - math.hypot(px - (ox + (c + 0.5) * res), py - (oy + (r + 0.5) * res))
            if d > best:
                best = d
    return min(cap, best)


@inner
def nearby_blocked_squares(occ, res, ox, oy, px, py, reach, max_count):
    """The blocked cells within ``reach`` of (px, py) as boxes (x0, y0, x1, y1): each run of
    blocked cells along a row is one box. The distance to a run is the distance to its nearest
    cell, computed with that cell's own edges, so it is the same value to the last bit; a map of
    fine cells has far fewer runs than cells.

    Returns (boxes, count); ``count = -1`` (and no rows) when there are more than ``max_count``.
    """
    rows, cols = occ.shape
    c0 = max(0, int(math.floor((px - reach - ox) / res)))
    c1 = min(cols - 1, int(math.floor((px + reach - ox) / res)))
    r0 = max(0, int(math.floor((py - reach - oy) / res)))
    r1 = min(rows - 1, int(math.floor((py + reach - oy) / res)))
    out = np.empty((max_count, 4))
    m = 0
    for r in range(r0, r1 + 1):
        y0 = oy + r * res
        y1 = oy + (r + 1) * res
        c = c0
        while c <= c1:
            if occ[r, c] == 0:
                c += 1
                continue
            start = c
            while c + 1 <= c1 and occ[r, c + 1] != 0:
                c += 1
            x0 = ox + start * res
            x1 = ox + (c + 1) * res
            if point_box_dist(px, py, x0, y0, x1, y1) <= reach:
                if m == max_count:
                    return out[:0], -1
                out[m, 0] = x0
                out[m, 1] = y0
                out[m, 2] = x1
                out[m, 3] = y1
                m += 1
            c += 1
    return out[:m], m


@twin
def local_squares(occ, res, ox, oy, x, y, v_abs, n, dt, cap, max_list, limit):
    """The static squares (row runs, ``nearby_blocked_squares``) a rollout from (x, y) at speeds
    up to ``v_abs`` can meet below ``cap``, gathered out to ``limit`` at most (``gather_limit``).

    Every pose lies within ``v_abs*dt*n`` of (x, y), so only squares within
    ``reach = v_abs*dt*n + cap`` of it matter. Returns (squares, count, reach); count = -1 when
    there would be more than ``max_list``: the caller then reads the clearance field instead.
    ``reach`` is that of the rollouts (the moving squares are gathered out to it), whatever
    ``limit``.
    """
    reach = v_abs * dt * n * (1.0 + 1e-9) + cap + 1e-9
    near, m = nearby_blocked_squares(occ, res, ox, oy, x, y, reach if reach < limit else limit, max_list)
    return near, m, reach


@twin
def poses_half_side(x, y, v_abs, dt, n, offsets, step_abs):
    """The half side of a box round (x, y) that holds every pose of every cover circle of n
    rollout steps at speeds up to ``v_abs`` (``step_abs`` = v_abs * dt): each circle lies within
    v_abs*dt*n + its offset from the robot's origin (``offsets``, m) of (x, y), plus rounding."""
    travel = v_abs * dt * n * (1.0 + 1e-9) + 1e-9
    half = travel + 2.0 * _rounding_slack(n, abs(x) + abs(y), step_abs)
    for c in range(offsets.shape[0]):
        half = max(half, travel + offsets[c] * (1.0 + 1e-9)
                   + 2.0 * _rounding_slack(n, abs(x) + abs(y) + offsets[c], step_abs))
    return half


@twin
def gather_limit(x, y, half, near_ub, cap):
    """How far from the centre c = (x, y) of a box of half side ``half`` a square can lie and still be
    kept by ``_prune`` for it: ``u + r``, with ``u = min(cap, near_ub + r) + tol`` and ``r`` the
    box's half diagonal (a kept square lies within ``u`` of the box, whose points lie within ``r``
    of c), on ``_prune``'s own arithmetic and with a margin far above its rounding. Gathering no
    farther changes no minimum: the nearest cell of every pose of the box lies within it. A map
    with a large cap (a baseline DWA's 5 m) then scans the cells round the robot out to its
    nearest obstacle and the box, not out to the cap."""
    r = 0.5 * math.hypot(2.0 * half, 2.0 * half)
    tol = 1e-6 + 1e-9 * (abs(x) + abs(y) + r)
    u = (cap if cap < near_ub + r else near_ub + r) + 2.0 * tol
    return (u + r) * (1.0 + 1e-9) + tol


@twin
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


@twin
def nearby_dynamic(px, py, reach, horizon, dyn, dyn_mode, future):
    """The moving squares of ``dyn`` (``layouts.OBSTACLE_STATE``) that can come within ``reach``
    of (px, py) over ``horizon`` seconds, compacted into a (k, 8) array x, y, vx, vy, half, disc
    (1.0 for a disc of radius half, else 0.0), grow (0.0 in modes 0 and 1), and the square's row
    in ``dyn``. How far a square can travel: mode 1 not at all (as it stands); mode 2 its speed
    times the horizon; mode 3 (a trajectory prediction: ``future (K, n+1, 2)``, the predicted
    centres of ``dyn[k]`` at poses 0..n; ignored in the other modes) the farthest its predicted
    centre strays from where it stands; in modes 2 and 3 its half side grows by ``grow`` per
    second on top (along the diagonal). A disc is kept by its bounding square, which holds it."""
    k_all = dyn.shape[0]
    out = np.empty((k_all, 8))
    m = 0
    for k in range(k_all):
        o = dyn[k]
        h = o.half
        if dyn_mode == 2:
            travel = (math.hypot(o.vx, o.vy) + 1.4142135623730951 * o.grow) * horizon
        elif dyn_mode == 3:
            stray = 0.0
            for j in range(future.shape[1]):
                stray = max(stray, math.hypot(future[k, j, 0] - o.x, future[k, j, 1] - o.y))
            travel = stray + 1.4142135623730951 * o.grow * horizon
        else:
            travel = 0.0
        d = point_box_dist(px, py, o.x - h, o.y - h, o.x + h, o.y + h)
        if d <= reach + travel * (1.0 + 1e-9) + 1e-9:
            out[m, 0] = o.x
            out[m, 1] = o.y
            out[m, 2] = o.vx
            out[m, 3] = o.vy
            out[m, 4] = h
            out[m, 5] = 1.0 if o.disc else 0.0
            out[m, 6] = o.grow if dyn_mode >= 2 else 0.0
            out[m, 7] = k
            m += 1
    return out[:m]


@twin
def dynamic_clearance(px, py, t, dyn, cap):
    """``min(cap, distance to the nearest obstacle of dyn)`` (rows x, y, vx, vy, half side, disc as
    ``nearby_dynamic`` writes them), each centre moved by velocity * t; a disc's distance is the
    centre distance minus its radius (0 inside)."""
    best2 = cap * cap
    found = False
    for k in range(dyn.shape[0]):
        cx = dyn[k, 0] + dyn[k, 2] * t
        cy = dyn[k, 1] + dyn[k, 3] * t
        h = dyn[k, 4]
        if dyn.shape[1] > 5 and dyn[k, 5] != 0.0:
            e = max(math.hypot(px - cx, py - cy) - h, 0.0)
            d2 = e * e
        else:
            dx = max(cx - h - px, 0.0, px - (cx + h))
            dy = max(cy - h - py, 0.0, py - (cy + h))
            d2 = dx * dx + dy * dy
        if d2 < best2:
            best2 = d2
            found = True
    return math.sqrt(best2) if found else cap


@inner
def _rounding_slack(j, x, step_abs):
    """A bound on the rounding error of a coordinate after the j updates ``x += step*c``
    (|c| <= 1, |step| <= step_abs): each update adds at most 2^-53 * (|x_k| + |step|), and
    |x_k| <= |x| + j*step_abs + 1; 1e-15 is nine times 2^-53."""
    return 1e-15 * j * (abs(x) + (j + 2) * step_abs + 1.0)


@twin
def _pose_box(px, py, nv, iv_lo, iv_hi, slack_x, slack_y, w0, w1):
    """A box (xlo, xhi, ylo, yhi) holding pose j of every candidate with a turn rate index in
    [w0, w1) (w-major: candidate (iv, iw) at ``iw*nv + iv``), from 2 (w1 - w0) of them.

    Candidates with the same w share their headings, so the exact position of candidate (v, w) is
    linear in its step v*dt, and the computed one is within the rounding slack of it: the
    candidates of the smallest (``iv_lo``) and largest (``iv_hi``) step, widened by twice the slack
    (passed in), hold every one.
    """
    xlo = px[w0 * nv + iv_lo]
    xhi = xlo
    ylo = py[w0 * nv + iv_lo]
    yhi = ylo
    for iw in range(w0, w1):
        for i in (iw * nv + iv_lo, iw * nv + iv_hi):
            xlo = min(xlo, px[i])
            xhi = max(xhi, px[i])
            ylo = min(ylo, py[i])
            yhi = max(yhi, py[i])
    return xlo - slack_x, xhi + slack_x, ylo - slack_y, yhi + slack_y


@twin
def field_upper(field, res, ox, oy, px, py):
    """An upper bound of the distance from (px, py) to the nearest blocked square or the border:
    ``field[c] + |p - centre(c)|`` for the cell c that holds p (the distance is 1-Lipschitz and
    the clearance field exact at cell centres); inf when that cell lies off the grid. O(1)."""
    rows, cols = field.shape
    c = math.floor((px - ox) / res)
    r = math.floor((py - oy) / res)
    if not (0 <= c < cols and 0 <= r < rows):
        return math.inf
    return field[r, c] + math.hypot(px - (ox + (c + 0.5) * res), py - (oy + (r + 0.5) * res))


@twin
def _prune(sq, m, xlo, xhi, ylo, yhi, cap, out, near_ub, d2s):
    """The boxes among sq[:m] (rows x0, y0, x1, y1) that can be the nearest one, at a distance
    below ``cap``, to some point of the box [xlo, xhi] x [ylo, yhi]: their indices in
    ``out[:count]``; returns count. ``d2s``: scratch, at least m long.

    Every point of the box lies within ``r`` (half its diagonal) of its centre c, so its nearest
    square is closer than ``u = min(cap, dist(c, the square nearest to c) + r)``; a square farther
    than ``u`` from the whole box is never the minimum (nor below ``cap``). ``near_ub``, when
    finite, stands in for that distance: an upper bound of the distance from c to the nearest of
    the squares or of anything else the caller's clearance counts and caps it with (the border:
    ``field_upper``, O(1), where the squares are the map's own); inf: measured here, O(m). The
    margin ``tol``, far above any rounding error (a computed squared distance is within
    4 * 2^-53 of the exact one, relatively), keeps every square whose computed distance could
    tie or win, so the minimum over the kept squares is bit-identical to the minimum over all of
    them. The distances to the box are taken in a loop of their own with an unsigned index, so
    that it vectorises (see ``nearest_boxes_group``).
    """
    cx = 0.5 * (xlo + xhi)
    cy = 0.5 * (ylo + yhi)
    r = 0.5 * math.hypot(xhi - xlo, yhi - ylo)
    near = near_ub
    if not near < math.inf:
        best2 = math.inf
        for k in range(m):
            dx = max(sq[k, 0] - cx, 0.0, cx - sq[k, 2])
            dy = max(sq[k, 1] - cy, 0.0, cy - sq[k, 3])
            d2 = dx * dx + dy * dy
            if d2 < best2:
                best2 = d2
        near = math.sqrt(best2)
    tol = 1e-6 + 1e-9 * (abs(cx) + abs(cy) + r)
    u = min(cap, near + r) + tol
    u2 = u * u
    for k in range(np.uint64(0), np.uint64(m)):
        dx = max(sq[k, 0] - xhi, 0.0, xlo - sq[k, 2])
        dy = max(sq[k, 1] - yhi, 0.0, ylo - sq[k, 3])
        d2s[k] = dx * dx + dy * dy
    count = 0
    for k in range(m):
        if d2s[k] <= u2:
            out[count] = k
            count += 1
    return count


@inner
def nearest_boxes_group(sq, m, xlo, xhi, ylo, yhi, cap, keep, near_ub, d2s, px, py, b2, k0, k1):
    """``b2[i] = min(b2[i], squared distance from (px[i], py[i]) to the nearest box)`` for i in
    k0..k1-1, over the boxes among ``sq[:m]`` that ``_prune`` keeps for the pose box
    [xlo, xhi] x [ylo, yhi] (``keep``, ``d2s``: scratch, at least m long; ``near_ub`` as there).

    Element-wise over i (no reduction across candidates), so the inner loop vectorises without
    reordering any float operation; a minimum does not depend on the order it is taken in. The
    index is unsigned (k0 >= 0): with a signed one numba wraps negative indices at every access,
    and that select kept LLVM from vectorising the loop (3.5x slower per box and point)."""
    nk = _prune(sq, m, xlo, xhi, ylo, yhi, cap, keep, near_ub, d2s)
    for kk in range(nk):
        k = keep[kk]
        x0 = sq[k, 0]
        y0 = sq[k, 1]
        x1 = sq[k, 2]
        y1 = sq[k, 3]
        for i in range(np.uint64(k0), np.uint64(k1)):
            dx = max(x0 - px[i], 0.0, px[i] - x1)
            dy = max(y0 - py[i], 0.0, py[i] - y1)
            d2 = dx * dx + dy * dy
            b2[i] = d2 if d2 < b2[i] else b2[i]


@twin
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
