"""The paper's path-optimisation stages as whole-path kernels (SPEC §3.1-3.3).

Each kernel is the loop of its plugin (``plugins/optimisers``) moved out of Python, with the same
arithmetic in the same order, so its output is bit-identical to the Python loop it replaces.
``pts`` is a C-contiguous float64 (n, 2) array in world coordinates.

Every visibility test gives exactly the answer of ``geometry.segment_clear`` (and the candidate
scan that of ``geometry.first_clear_candidate``), only cheaper:

* ``_segment_clear``: segment_clear's lower-bound pass verbatim, then its exact test decided on a
  band of half-width d_th - tol + margin instead of d_th + 1 m (see there why that is the same).
* A *witness* - a blocked cell whose square lies closer than d_th - tol to the segment by
  ``geometry.segment_box_dist`` - proves segment_clear's exact test fails: that test visits every
  blocked cell within d_th + 1 m of the segment and stops below d_th - tol. One sample of the
  lower-bound pass, computed with its formula, that falls below d_th - tol proves that pass fails
  (it needs all samples above). Both together: not clear, without a scan (``_seen``).
* Candidates sliding along one segment are settled in runs by one witness (convexity arguments in
  ``_first_clear_candidate``).

Consecutive tests (candidates along one segment, one anchor against the next points) are usually
blocked by the same cell, so a witness found once decides most of the following ones.
``tests/test_astar.py`` checks all of this against geometry.py and the former Python loops.
"""

import math

import numpy as np

from ._jit import njit
from .geometry import border_dist, point_segment_dist, segment_box_dist


@njit
def _lb_fails(field, res, ox, oy, ax, ay, bx, by, d_th, t_hint):
    """True when the sample of ``geometry.segment_clear``'s lower-bound pass nearest to
    parameter ``t_hint`` is inside the grid and below d_th - tol (same formula, same rounding).
    False means: not proven."""
    tol = 1e-9
    rows, cols = field.shape
    length = math.hypot(bx - ax, by - ay)
    step = 0.5 * res
    n = max(1, int(math.ceil(length / step)))
    half = 0.5 * length / n
    j = int(math.floor(t_hint * n + 0.5))
    j = min(max(j, 0), n)
    t = j / n
    px = ax + t * (bx - ax)
    py = ay + t * (by - ay)
    c = int(math.floor((px - ox) / res))
    r = int(math.floor((py - oy) / res))
    if c < 0 or r < 0 or c >= cols or r >= rows:
        return False
    if field[r, c] - half < d_th - tol:
        return True  # lb = (field - hypot) - half <= field - half: rounding is monotone
    cx = ox + (c + 0.5) * res
    cy = oy + (r + 0.5) * res
    lb = field[r, c] - math.hypot(px - cx, py - cy) - half
    return lb < d_th - tol


@njit
def _margin(occ, res, ox, oy):
    """A length far above the rounding error of coordinates on this map (~1e-16 of their size)
    and far below a cell: 1e-6 cells plus 1e-10 of the map's coordinate range."""
    rows, cols = occ.shape
    return 1e-6 * res + 1e-10 * (abs(ox) + abs(oy) + (rows + cols) * res)


@njit
def _segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th, wit):
    """``geometry.segment_clear``, same answer: its lower-bound pass verbatim, then its exact test
    ``segment_clearance(cap=d_th+1, stop_below=d_th-tol) >= d_th - tol`` decided on a narrower
    band. That test is False iff some blocked square it visits has segment_box_dist < d_th - tol
    (or an end point is nearer the border). Such a square is truly within d_th - tol + 1e-12 of
    the segment, so the band of half-width d_th - tol + ``_margin`` visits it too, and
    segment_clearance visits every square this band finds (its band is 1 m wider). On False the
    square found becomes the witness ``wit``."""
    tol = 1e-9
    rows, cols = occ.shape
    length = math.hypot(bx - ax, by - ay)
    step = 0.5 * res
    n = max(1, int(math.ceil(length / step)))
    half = 0.5 * length / n
    ok = True
    for k in range(n + 1):
        t = k / n
        px = ax + t * (bx - ax)
        py = ay + t * (by - ay)
        c = int(math.floor((px - ox) / res))
        r = int(math.floor((py - oy) / res))
        if c < 0 or r < 0 or c >= cols or r >= rows:
            return False
        cx = ox + (c + 0.5) * res
        cy = oy + (r + 0.5) * res
        lb = field[r, c] - math.hypot(px - cx, py - cy) - half
        if lb < d_th - tol:
            ok = False
            break
    if ok:
        return True
    thr = d_th - tol
    if (border_dist(ax, ay, ox, oy, cols * res, rows * res) < thr
            or border_dist(bx, by, ox, oy, cols * res, rows * res) < thr):
        return False
    if not thr > 0.0:
        return True  # no distance is below thr <= 0
    cap = thr + _margin(occ, res, ox, oy)
    # the band scan of geometry.segment_clearance with cap = thr + margin
    transposed = abs(by - ay) > abs(bx - ax)
    if transposed:
        au, av, bu, bv, ou, ov = ay, ax, by, bx, oy, ox
        nu, nv = rows, cols
    else:
        au, av, bu, bv, ou, ov = ax, ay, bx, by, ox, oy
        nu, nv = cols, rows
    umin = min(au, bu)
    umax = max(au, bu)
    i0 = max(0, int(math.floor((umin - cap - ou) / res)))
    i1 = min(nu - 1, int(math.floor((umax + cap - ou) / res)))
    du = bu - au
    for i in range(i0, i1 + 1):
        s0 = max(ou + i * res - cap, umin)
        s1 = min(ou + (i + 1) * res + cap, umax)
        if s0 > s1:
            continue
        if du == 0.0:
            va = av
            vb = bv
        else:
            va = av + (s0 - au) / du * (bv - av)
            vb = av + (s1 - au) / du * (bv - av)
        vlo = min(va, vb) - cap
        vhi = max(va, vb) + cap
        j0 = max(0, int(math.floor((vlo - ov) / res)))
        j1 = min(nv - 1, int(math.floor((vhi - ov) / res)))
        for j in range(j0, j1 + 1):
            if transposed:
                blocked = occ[i, j] != 0
                c = j
                r = i
            else:
                blocked = occ[j, i] != 0
                c = i
                r = j
            if blocked:
                d = segment_box_dist(ax, ay, bx, by, ox + c * res, oy + r * res,
                                     ox + (c + 1) * res, oy + (r + 1) * res)
                if d < thr:
                    wit[0] = c
                    wit[1] = r
                    return False
    return True


@njit
def _witness_dist(ax, ay, bx, by, wc, wr, res, ox, oy):
    return segment_box_dist(ax, ay, bx, by, ox + wc * res, oy + wr * res, ox + (wc + 1) * res, oy + (wr + 1) * res)


@njit
def _probe_fails(field, res, ox, oy, ax, ay, bx, by, d_th, wc, wr):
    """``_lb_fails`` at the sample nearest to the witness square's centre."""
    vx = bx - ax
    vy = by - ay
    den = vx * vx + vy * vy
    t = 0.0
    if den > 0.0:
        t = ((ox + (wc + 0.5) * res - ax) * vx + (oy + (wr + 0.5) * res - ay) * vy) / den
    return _lb_fails(field, res, ox, oy, ax, ay, bx, by, d_th, t)


@njit
def _seen(occ, field, res, ox, oy, ax, ay, bx, by, d_th, wit):
    """``geometry.segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th)``: False at once
    when the witness ``wit`` = [col, row] (-1: none) is nearer than d_th - tol (its exact test
    fails) and one sample of its lower-bound pass fails; else ``_segment_clear``."""
    wc = wit[0]
    wr = wit[1]
    if wc >= 0 and _witness_dist(ax, ay, bx, by, wc, wr, res, ox, oy) < d_th - 1e-9:
        if _probe_fails(field, res, ox, oy, ax, ay, bx, by, d_th, wc, wr):
            return False
    return _segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th, wit)


@njit
def _chord(px, py, cx, cy, x0, y0, x1, y1):
    """Liang-Barsky: the parameters (t0, t1) of segment p-c inside the box; t0 > t1 if it misses."""
    t0 = 0.0
    t1 = 1.0
    dx = cx - px
    dy = cy - py
    for k in range(4):
        if k == 0:
            pp, q = -dx, px - x0
        elif k == 1:
            pp, q = dx, x1 - px
        elif k == 2:
            pp, q = -dy, py - y0
        else:
            pp, q = dy, y1 - py
        if pp == 0.0:
            if q < 0.0:
                return 1.0, 0.0
        else:
            r = q / pp
            if pp < 0.0:
                if r > t1:
                    return 1.0, 0.0
                if r > t0:
                    t0 = r
            else:
                if r < t0:
                    return 1.0, 0.0
                if r < t1:
                    t1 = r
    return t0, t1


@njit
def _segments_dist(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between segments a-b and c-d (0 when they cross)."""
    d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    if ((d1 > 0.0) != (d2 > 0.0)) and ((d3 > 0.0) != (d4 > 0.0)):
        return 0.0
    return min(min(point_segment_dist(ax, ay, cx, cy, dx, dy), point_segment_dist(bx, by, cx, cy, dx, dy)),
               min(point_segment_dist(cx, cy, ax, ay, bx, by), point_segment_dist(dx, dy, ax, ay, bx, by)))


@njit
def _deep_pair(px, py, ax, ay, bx, by, x0, y0, x1, y1, need):
    """Segments P-a and P-b both cross box (x0, y0, x1, y1), and the segment joining their entry
    points stays >= ``need`` from the one joining their exit points."""
    s0, s1 = _chord(px, py, ax, ay, x0, y0, x1, y1)
    if s0 > s1:
        return False
    u0, u1 = _chord(px, py, bx, by, x0, y0, x1, y1)
    if u0 > u1:
        return False
    return _segments_dist(px + s0 * (ax - px), py + s0 * (ay - py), px + u0 * (bx - px), py + u0 * (by - py),
                          px + s1 * (ax - px), py + s1 * (ay - py), px + u1 * (bx - px), py + u1 * (by - py)) >= need


@njit
def _first_clear_candidate(occ, field, res, ox, oy, px, py, qx, qy, nx, ny, step, d_th, wit):
    """``geometry.first_clear_candidate`` with its tests through ``_seen``, and runs of candidates
    c_k settled by one witness square W at a time (c_k is exact to ~1e-16 of the coordinates,
    ``_margin`` = mu dwarfs that). Both rules rest on convexity: if segments P-c_a and P-c_b meet
    a convex set, a path between those meeting points inside the set and inside triangle
    P c_a c_b crosses P-c for every c between c_a and c_b.

    * Near run: W grown by r = d_th - tol - mu is convex, so if P-c_a and P-c_b come within r of W
      so does every P-c_k between: segment_box_dist(W) < d_th - tol, segment_clear's exact test
      fails, and one failing sample of its lower-bound pass (``_probe_fails``) settles c_k.
    * Deep run (W blocked with field[W] < d_th - tol): if P-c_a and P-c_b cross W shrunk by 2 mu,
      and the segment joining their entry points stays >= res/2 + mu from the one joining their
      exit points, every P-c_k between crosses W shrunk by mu along a chord longer than its
      sample spacing (<= res/2): one sample lies in W, its lower bound is <= field[W] < d_th -
      tol, and the exact test fails (distance 0). So c_k is not clear, with no work at all."""
    length = math.hypot(qx - nx, qy - ny)
    if length == 0.0:
        return -1
    ux = (qx - nx) / length
    uy = (qy - ny) / length
    mu = _margin(occ, res, ox, oy)
    thr = d_th - 1e-9
    rad = thr - mu
    need = 0.5 * res * (1.0 + 1e-9) + 2.0 * mu
    cover = -1  # candidates k <= cover are within rad of witness (cwc, cwr)
    cwc = -1
    cwr = -1
    deep = -1  # candidates k <= deep are settled
    k = 0
    while k * step < length - 1e-12:
        if k <= deep:
            k += 1
            continue
        cx = nx + k * step * ux
        cy = ny + k * step * uy
        if k <= cover and _probe_fails(field, res, ox, oy, px, py, cx, cy, d_th, cwc, cwr):
            k += 1
            continue
        if _seen(occ, field, res, ox, oy, px, py, cx, cy, d_th, wit):
            return k
        wc = wit[0]
        wr = wit[1]
        if wc < 0 or not rad > 0.0:
            k += 1
            continue
        if field[wr, wc] < thr and 4.0 * mu < res:
            x0 = ox + wc * res + 2.0 * mu
            y0 = oy + wr * res + 2.0 * mu
            x1 = ox + (wc + 1) * res - 2.0 * mu
            y1 = oy + (wr + 1) * res - 2.0 * mu
            lo = k
            jump = 1
            hi = k + 1
            while True:
                hi = k + jump
                if not hi * step < length - 1e-12:
                    break
                if not _deep_pair(px, py, cx, cy, nx + hi * step * ux, ny + hi * step * uy, x0, y0, x1, y1, need):
                    break
                lo = hi
                jump *= 2
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if _deep_pair(px, py, cx, cy, nx + mid * step * ux, ny + mid * step * uy, x0, y0, x1, y1, need):
                    lo = mid
                else:
                    hi = mid
            if lo > k:
                deep = lo
                k += 1
                continue
        if k >= cover and _witness_dist(px, py, cx, cy, wc, wr, res, ox, oy) < rad:
            lo = k
            jump = 1
            hi = k + 1
            while True:
                hi = k + jump
                if not hi * step < length - 1e-12:
                    break
                if not _witness_dist(px, py, nx + hi * step * ux, ny + hi * step * uy, wc, wr, res, ox, oy) < rad:
                    break
                lo = hi
                jump *= 2
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if _witness_dist(px, py, nx + mid * step * ux, ny + mid * step * uy, wc, wr, res, ox, oy) < rad:
                    lo = mid
                else:
                    hi = mid
            cover = lo
            cwc = wc
            cwr = wr
        k += 1
    return -1


@njit
def redundant_deletion(occ, field, res, ox, oy, pts, d_th):
    """Once-optimisation: walk B over the path with A the last kept point and C the point after
    B; drop B when A, B, C are collinear (cross product exactly 0) or A-C is clear at ``d_th``.
    Start and Target stay. Returns the kept points (a new array)."""
    n = pts.shape[0]
    if n <= 2:
        return pts.copy()
    keep = np.empty(n, np.int64)
    wit = np.full(2, -1, np.int64)
    keep[0] = 0
    nk = 1
    a = 0
    for i in range(1, n - 1):
        ax = pts[a, 0]
        ay = pts[a, 1]
        cx = pts[i + 1, 0]
        cy = pts[i + 1, 1]
        cross = (pts[i, 0] - ax) * (cy - ay) - (pts[i, 1] - ay) * (cx - ax)
        if cross == 0.0 or _seen(occ, field, res, ox, oy, ax, ay, cx, cy, d_th, wit):
            continue
        keep[nk] = i
        nk += 1
        a = i
    keep[nk] = n - 1
    nk += 1
    out = np.empty((nk, 2), np.float64)
    for j in range(nk):
        out[j, 0] = pts[keep[j], 0]
        out[j, 1] = pts[keep[j], 1]
    return out


@njit
def relax(occ, field, res, ox, oy, pts, step, d_th, reverse):
    """Twice/thrice-optimisation: for each interior point Q_i (from the Start end, or from the
    Target end when ``reverse``) with P the previous output point and N the next input point,
    take the first candidate N + k*step*(Q_i-N)/|Q_i-N| that P sees (``first_clear_candidate``):
    k = 0 drops Q_i, k > 0 moves it there, none keeps it. Returns a new array in path order."""
    n = pts.shape[0]
    if n <= 2:
        return pts.copy()  # no interior point (reversing twice changes nothing)
    src = np.empty((n, 2), np.float64)
    for j in range(n):
        s = n - 1 - j if reverse else j
        src[j, 0] = pts[s, 0]
        src[j, 1] = pts[s, 1]
    wit = np.full(2, -1, np.int64)
    out = np.empty((n, 2), np.float64)
    out[0, 0] = src[0, 0]
    out[0, 1] = src[0, 1]
    m = 1
    for i in range(1, n - 1):
        px = out[m - 1, 0]
        py = out[m - 1, 1]
        qx = src[i, 0]
        qy = src[i, 1]
        nx = src[i + 1, 0]
        ny = src[i + 1, 1]
        k = _first_clear_candidate(occ, field, res, ox, oy, px, py, qx, qy, nx, ny, step, d_th, wit)
        if k == 0:
            continue  # N itself is visible from P: Q_i is redundant
        if k > 0:
            dx = qx - nx
            dy = qy - ny
            hyp = np.hypot(dx, dy)
            t = k * step
            qx = nx + t * (dx / hyp)
            qy = ny + t * (dy / hyp)
        out[m, 0] = qx
        out[m, 1] = qy
        m += 1
    out[m, 0] = src[n - 1, 0]
    out[m, 1] = src[n - 1, 1]
    m += 1
    res_pts = np.empty((m, 2), np.float64)
    for j in range(m):
        s = m - 1 - j if reverse else j
        res_pts[j, 0] = out[s, 0]
        res_pts[j, 1] = out[s, 1]
    return res_pts
