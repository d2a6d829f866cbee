"""Clearance geometry (SPEC §1): distances from points and segments to occupied cell *squares*.

``occ`` is uint8 (rows, cols), row 0 at the bottom; cell (c, r) covers
``[ox + c*res, ox + (c+1)*res) x [oy + r*res, oy + (r+1)*res)``. Outside the grid counts as
occupied, so the map border is a wall at distance ``min(x-ox, X1-x, y-oy, Y1-y)``. ``field`` is
the clearance field (``maps.clearance_field``). Coordinates, distances and thresholds are in
metres; boxes are (x0, y0) - (x1, y1), x0 <= x1, y0 <= y1.

The functions a cold ``eadfa plan`` compiles write ``min``/``max`` out as conditionals, Python's
own to the bit (``kernels/stages.py`` says why: each builtin compiles anew per signature and
caller).
"""

import math

from ._jit import helper, inner, njit, twin


@helper
def axis_excess(p, lo, hi):
    """How far p lies outside [lo, hi] (0 inside): ``max(lo - p, 0.0, p - hi)``."""
    e = lo - p
    e = 0.0 if 0.0 > e else e
    f = p - hi
    return f if f > e else e


@inner
def point_box_dist(px, py, x0, y0, x1, y1):
    """Distance from point p to the closed box (0 inside)."""
    dx = axis_excess(px, x0, x1)
    dy = axis_excess(py, y0, y1)
    return math.sqrt(dx * dx + dy * dy)


@njit
def point_segment_dist(px, py, ax, ay, bx, by):
    """Distance from point p to segment a-b (a = b: to the point)."""
    vx = bx - ax
    vy = by - ay
    den = vx * vx + vy * vy
    t = 0.0
    if den > 0.0:
        t = ((px - ax) * vx + (py - ay) * vy) / den
        t = t if t > 0.0 else 0.0  # min(1.0, max(0.0, t))
        t = t if t < 1.0 else 1.0
    qx = ax + t * vx - px
    qy = ay + t * vy - py
    return math.sqrt(qx * qx + qy * qy)


@njit
def segment_hits_box(ax, ay, bx, by, x0, y0, x1, y1):
    """Does segment a-b meet the closed box? Liang-Barsky clipping (p, q are its p_k, q_k)."""
    t0 = 0.0
    t1 = 1.0
    dx = bx - ax
    dy = by - ay
    for k in range(4):
        if k == 0:
            p, q = -dx, ax - x0
        elif k == 1:
            p, q = dx, x1 - ax
        elif k == 2:
            p, q = -dy, ay - y0
        else:
            p, q = dy, y1 - ay
        if p == 0.0:
            if q < 0.0:
                return False
        else:
            r = q / p
            if p < 0.0:
                if r > t1:
                    return False
                if r > t0:
                    t0 = r
            else:
                if r < t0:
                    return False
                if r < t1:
                    t1 = r
    return True


@twin
def segment_box_dist(ax, ay, bx, by, x0, y0, x1, y1):
    """Distance between segment a-b and a box: 0 if they meet, else a vertex-to-edge minimum."""
    if segment_hits_box(ax, ay, bx, by, x0, y0, x1, y1):
        return 0.0
    d = point_box_dist(ax, ay, x0, y0, x1, y1)
    e = point_box_dist(bx, by, x0, y0, x1, y1)
    d = e if e < d else d
    e = point_segment_dist(x0, y0, ax, ay, bx, by)
    d = e if e < d else d
    e = point_segment_dist(x1, y0, ax, ay, bx, by)
    d = e if e < d else d
    e = point_segment_dist(x0, y1, ax, ay, bx, by)
    d = e if e < d else d
    e = point_segment_dist(x1, y1, ax, ay, bx, by)
    return e if e < d else d


@twin
def border_dist(px, py, ox, oy, width, height):
    """Distance from a point to the outside of the map rectangle (0 when outside):
    ``max(min(px - ox, ox + width - px, py - oy, oy + height - py), 0.0)``."""
    d = px - ox
    e = ox + width - px
    d = e if e < d else d
    e = py - oy
    d = e if e < d else d
    e = oy + height - py
    d = e if e < d else d
    return 0.0 if 0.0 > d else d


@njit
def segment_clearance(occ, res, ox, oy, ax, ay, bx, by, cap, stop_below):
    """Minimum distance from segment a-b to any occupied square or the border, capped at ``cap``.

    Only cells that can lie within ``cap`` of the segment are visited: slices along the segment's
    major axis, each spanning the segment's extent over that slice grown by ``cap``.
    Returns as soon as a distance below ``stop_below`` is found (pass -1 for the exact minimum).
    """
    rows, cols = occ.shape
    best = cap  # min(cap, the border distances of a and b)
    e = border_dist(ax, ay, ox, oy, cols * res, rows * res)
    best = e if e < best else best
    e = border_dist(bx, by, ox, oy, cols * res, rows * res)
    best = e if e < best else best
    if best < stop_below:
        return best
    # local frame: u along the major axis, v across it
    transposed = abs(by - ay) > abs(bx - ax)
    if transposed:
        au, av, bu, bv, ou, ov = ay, ax, by, bx, oy, ox
        nu, nv = rows, cols
    else:
        au, av, bu, bv, ou, ov = ax, ay, bx, by, ox, oy
        nu, nv = cols, rows
    umin = bu if bu < au else au
    umax = bu if bu > au else au
    i0 = math.floor((umin - cap - ou) / res)
    i0 = i0 if i0 > 0 else 0
    i1 = math.floor((umax + cap - ou) / res)
    i1 = i1 if i1 < nu - 1 else nu - 1
    du = bu - au
    for i in range(i0, i1 + 1):
        s0 = ou + i * res - cap
        s0 = umin if umin > s0 else s0
        s1 = ou + (i + 1) * res + cap
        s1 = umax if umax < s1 else s1
        if s0 > s1:
            continue
        if du == 0.0:
            va = av
            vb = bv
        else:
            va = av + (s0 - au) / du * (bv - av)
            vb = av + (s1 - au) / du * (bv - av)
        vlo = (vb if vb < va else va) - cap
        vhi = (vb if vb > va else va) + cap
        j0 = math.floor((vlo - ov) / res)
        j0 = j0 if j0 > 0 else 0
        j1 = math.floor((vhi - ov) / res)
        j1 = j1 if j1 < nv - 1 else nv - 1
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
                if d < best:
                    best = d
                    if best < stop_below:
                        return best
    return best


@njit
def point_clearance(occ, res, ox, oy, px, py, cap):
    """Distance from point p to the nearest occupied square or the border, capped at ``cap``."""
    return segment_clearance(occ, res, ox, oy, px, py, px, py, cap, -1.0)


@njit
def segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th):
    """True when every point of segment a-b has clearance >= d_th (1e-9 tolerance).

    Fast path: ``field`` (exact clearance of each cell centre) gives the 1-Lipschitz lower bound
    ``field[cell] - |p - centre| - half_step`` along samples; only where that bound is too weak is
    the exact band scan run.
    """
    tol = 1e-9
    rows, cols = occ.shape
    length = math.hypot(bx - ax, by - ay)
    step = 0.5 * res
    n = math.ceil(length / step)
    n = n if n > 1 else 1
    half = 0.5 * length / n
    bound_holds = True
    for k in range(n + 1):
        t = k / n
        px = ax + t * (bx - ax)
        py = ay + t * (by - ay)
        c = math.floor((px - ox) / res)
        r = math.floor((py - oy) / res)
        if c < 0 or r < 0 or c >= cols or r >= rows:
            return False
        cx = ox + (c + 0.5) * res
        cy = oy + (r + 0.5) * res
        bound = field[r, c] - math.hypot(px - cx, py - cy) - half
        if bound < d_th - tol:
            bound_holds = False
            break
    if bound_holds:
        return True
    return segment_clearance(occ, res, ox, oy, ax, ay, bx, by, d_th + 1.0, d_th - tol) >= d_th - tol


@njit
def path_min_clearance(occ, res, ox, oy, pts, cap):
    """Minimum clearance over the polyline ``pts`` (n, 2), capped at ``cap``."""
    best = cap
    if pts.shape[0] == 1:
        return point_clearance(occ, res, ox, oy, pts[0, 0], pts[0, 1], cap)
    for k in range(pts.shape[0] - 1):
        d = segment_clearance(occ, res, ox, oy, pts[k, 0], pts[k, 1], pts[k + 1, 0], pts[k + 1, 1], best, -1.0)
        if d < best:
            best = d
    return best


@njit
def first_clear_candidate(occ, field, res, ox, oy, px, py, qx, qy, nx, ny, step, d_th):
    """Relaxation scan: candidates on q->n from the n end toward q at ``step``; the index k of the
    first c_k = n + k*step*(q-n)/|q-n| with p->c_k clear, or -1 when none before q qualifies."""
    length = math.hypot(qx - nx, qy - ny)
    if length == 0.0:
        return -1
    ux = (qx - nx) / length
    uy = (qy - ny) / length
    k = 0
    while k * step < length - 1e-12:
        cx = nx + k * step * ux
        cy = ny + k * step * uy
        if segment_clear(occ, field, res, ox, oy, px, py, cx, cy, d_th):
            return k
        k += 1
    return -1


