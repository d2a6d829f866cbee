"""The paper's path-optimisation stages as whole-path kernels (SPEC §3.1-3.3).

Each kernel is the loop of its plugin (``plugins/optimisers``) moved out of Python, with the same
arithmetic in the same order, so its output is bit-identical to the Python loop it replaces.
``pts`` is a C-contiguous float64 (n, 2) array in world coordinates.

Every visibility test gives exactly the answer of ``geometry.segment_clear`` (and the candidate
scan that of ``geometry.first_clear_candidate``), only cheaper:

* segment_clear is (its lower-bound pass) or (its exact test). A blocked square within
  rad = d_th - tol - mu of the segment makes *both* fail (``_first_clear_candidate`` shows why
  for the pass), so such a *witness* answers False with no scan at all.
* ``_band``, the exact test, runs on a band of half-width d_th - tol + ``_fine`` instead of
  d_th + 1 m and skips squares whose distance to the segment's line is too large; on narrow
  bands it runs before the lower-bound pass, which corridor paths at d_th = their own clearance
  nearly always fail (``_segment_clear``).
* Candidates sliding along one segment are settled in runs by one witness, and all at once by a
  convex box of blocked cells next to Q (``_all_fail``): convexity arguments in
  ``_first_clear_candidate``. Witnesses are first looked for next to the path's corner.

``mu`` (``_margin``, ~1e-6 cells) and ``_fine`` (~1e-12 cells) dwarf the rounding of the
arithmetic involved (~1e-16 of the coordinates). So the witness tests (``_near_box``) may use
squared distances with rounding of their own: their radius rad keeps the margin mu. Exact
comparisons with thr use ``geometry.segment_box_dist``. ``tests/test_astar.py`` checks all of
this against geometry.py and the former Python loops.

Helpers are compiled without numba's runtime (``_jit.helper``), so the arrays they are passed
are not reference-counted on every call; they allocate nothing.
"""

import math

import numpy as np

from ._jit import helper, inline, njit
from .geometry import border_dist, segment_box_dist


@helper
def _lb_samples(res, ax, ay, bx, by):
    """(n, half) of ``geometry.segment_clear``'s lower-bound pass: samples t = k / n, k = 0..n,
    spaced at most res / 2 apart, and half their spacing."""
    length = math.hypot(bx - ax, by - ay)
    step = 0.5 * res
    n = max(1, int(math.ceil(length / step)))
    return n, 0.5 * length / n


@helper
def _lb_at(field, res, ox, oy, ax, ay, bx, by, n, half, k):
    """That pass's bound at sample k, ``field[cell] - |p - centre| - half`` (same formula, same
    rounding); NaN when the sample lies outside the grid."""
    rows, cols = field.shape
    t = k / n
    px = ax + t * (bx - ax)
    py = ay + t * (by - ay)
    c = int(math.floor((px - ox) / res))
    r = int(math.floor((py - oy) / res))
    if c < 0 or r < 0 or c >= cols or r >= rows:
        return math.nan
    return field[r, c] - math.hypot(px - (ox + (c + 0.5) * res), py - (oy + (r + 0.5) * res)) - half


@helper
def _lb_fails(field, res, ox, oy, ax, ay, bx, by, d_th, t_hint):
    """True when the sample of the lower-bound pass nearest to parameter ``t_hint`` is inside
    the grid and below d_th - tol. False means: not proven."""
    n, half = _lb_samples(res, ax, ay, bx, by)
    k = min(max(int(math.floor(t_hint * n + 0.5)), 0), n)
    return _lb_at(field, res, ox, oy, ax, ay, bx, by, n, half, k) < d_th - 1e-9  # NaN: False


@helper
def _margin(occ, res, ox, oy):
    """A length far above the rounding error of coordinates on this map (~1e-16 of their size)
    and far below a cell: 1e-6 cells plus 1e-10 of the map's coordinate range."""
    rows, cols = occ.shape
    return 1e-6 * res + 1e-10 * (abs(ox) + abs(oy) + (rows + cols) * res)


@helper
def _fine(occ, res, ox, oy):
    """A bound far above the rounding of a few operations on this map's coordinates (each ~1e-16 of
    their size), and far below tol = 1e-9: 1e-12 cells plus 1e-14 of the coordinate range."""
    rows, cols = occ.shape
    return 1e-12 * res + 1e-14 * (abs(ox) + abs(oy) + (rows + cols) * res)


@helper
def _lb_pass(field, res, ox, oy, ax, ay, bx, by, d_th):
    """``geometry.segment_clear``'s lower-bound pass: 1 when every sample's bound is >= d_th -
    tol, 0 when one is below, -1 when a sample lies outside the grid (segment_clear then answers
    False at once), checking the samples in order as it does."""
    n, half = _lb_samples(res, ax, ay, bx, by)
    for k in range(n + 1):
        lb = _lb_at(field, res, ox, oy, ax, ay, bx, by, n, half, k)
        if lb != lb:
            return -1
        if lb < d_th - 1e-9:
            return 0
    return 1


@helper
def _segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th, wit, hx, hy):
    """``geometry.segment_clear``, same answer. That is (lower-bound pass) or (exact test), the
    exact test being ``segment_clearance(cap=d_th+1, stop_below=d_th-tol) >= d_th - tol``: False
    iff an end point is nearer the border than thr = d_th - tol, or some blocked square it visits
    has segment_box_dist < thr. Such a square is truly within thr + ~1e-16 of the coordinates
    of the segment, so ``_band`` (half-width thr + ``_fine``) finds one too, and
    segment_clearance visits every square ``_band`` visits (its band is 1 m wider). On False the
    square found becomes the witness ``wit``.

    Order: the lower-bound pass first, as in geometry.py, unless thr <= res (a band at most
    three cells wide) with both end points at least thr inside the map - then every sample of
    that pass is inside the grid and the band decides first: no square nearer than thr, True
    (whatever the pass says); one nearer than thr - mu, False (the pass fails too, see
    ``_first_clear_candidate``); one in between, the pass decides. Corridor maps, where d_th is
    the corridors' own clearance and the pass nearly always fails, skip it this way.

    (hx, hy) is the segment's unit normal for ``_band`` ((0, 0) when a = b)."""
    tol = 1e-9
    thr = d_th - tol
    rows, cols = occ.shape
    inside = (border_dist(ax, ay, ox, oy, cols * res, rows * res) >= thr
              and border_dist(bx, by, ox, oy, cols * res, rows * res) >= thr)
    if _margin(occ, res, ox, oy) < thr <= res and inside:
        found = _band(occ, res, ox, oy, ax, ay, bx, by, thr, wit, hx, hy)
        if found == 0:
            return True
        if found == 1:
            return False
        return _lb_pass(field, res, ox, oy, ax, ay, bx, by, d_th) == 1
    lbp = _lb_pass(field, res, ox, oy, ax, ay, bx, by, d_th)
    if lbp != 0:
        return lbp == 1
    if not inside:
        return False
    if not thr > 0.0:
        return True  # no distance is below thr <= 0
    return _band(occ, res, ox, oy, ax, ay, bx, by, thr, wit, hx, hy) == 0


@helper
def _band(occ, res, ox, oy, ax, ay, bx, by, thr, wit, hx, hy):
    """The band scan of geometry.segment_clearance with cap = thr + ``_fine``, stopping at the
    first blocked square nearer than thr (it becomes the witness ``wit``): 0 when there is none,
    1 when it is nearer than thr - mu, 2 when between. Slices along the major axis u, each
    spanning the segment's v-extent over that slice grown by cap. Its arithmetic differs from
    segment_clearance's in rounding only (~1e-16 of the coordinates), which ``_fine`` dwarfs:
    every square nearer than thr is still visited.

    A blocked square whose distance to the segment's *line*, |n . (centre - a)| - res/2 (|n_x| +
    |n_y|) with n = (hx, hy) the unit normal (the caller's, computed once per test; (0, 0): no
    such skip), is >= thr + ``_fine`` is skipped: ``_fine`` exceeds the rounding of that formula
    and of segment_box_dist together, so its computed distance would be >= thr as well."""
    rows, cols = occ.shape
    mu = _margin(occ, res, ox, oy)
    fine = _fine(occ, res, ox, oy)
    cap = thr + fine
    inv = 1.0 / res
    transposed = abs(by - ay) > abs(bx - ax)
    if transposed:
        au, av, bu, bv, ou, ov = ay, ax, by, bx, oy, ox
        nu, nv = rows, cols
    else:
        au, av, bu, bv, ou, ov = ax, ay, bx, by, ox, oy
        nu, nv = cols, rows
    umin = min(au, bu)
    umax = max(au, bu)
    i0 = max(0, int(math.floor((umin - cap - ou) * inv)))
    i1 = min(nu - 1, int(math.floor((umax + cap - ou) * inv)))
    du = bu - au
    slope = 0.0 if du == 0.0 else (bv - av) / du
    # the normal in the (u, v) frame, up to its sign
    hu = hy if transposed else hx
    hv = hx if transposed else hy
    reach = math.inf
    if hu != 0.0 or hv != 0.0:
        reach = thr + 0.5 * res * (abs(hu) + abs(hv)) + fine
    base = hu * (ou + 0.5 * res - au) + hv * (ov + 0.5 * res - av)
    su = hu * res
    sv = hv * res
    for i in range(i0, i1 + 1):
        s0 = max(ou + i * res - cap, umin)
        s1 = min(ou + (i + 1) * res + cap, umax)
        if s0 > s1:
            continue
        va = av + (s0 - au) * slope
        vb = av + (s1 - au) * slope
        j0 = max(0, int(math.floor((min(va, vb) - cap - ov) * inv)))
        j1 = min(nv - 1, int(math.floor((max(va, vb) + cap - ov) * inv)))
        bi = base + su * i
        for j in range(j0, j1 + 1):
            blocked = occ[i, j] != 0 if transposed else occ[j, i] != 0
            if blocked and abs(bi + sv * j) < reach:
                c = j if transposed else i
                r = i if transposed else j
                d = segment_box_dist(ax, ay, bx, by, ox + c * res, oy + r * res,
                                     ox + (c + 1) * res, oy + (r + 1) * res)
                if d < thr:
                    wit[0] = c
                    wit[1] = r
                    return 1 if d < thr - mu else 2
    return 0


@helper
def _witness_dist(ax, ay, bx, by, wc, wr, res, ox, oy):
    """Exact distance from segment a-b to cell (wc, wr)'s square (``geometry.segment_box_dist``)."""
    return segment_box_dist(ax, ay, bx, by, ox + wc * res, oy + wr * res, ox + (wc + 1) * res, oy + (wr + 1) * res)


@helper
def _corner_d2(cx, cy, ax, ay, vx, vy, inv):
    """Squared distance from (cx, cy) to segment a-(a+v), inv = 1 / |v|^2."""
    t = min(1.0, max(0.0, ((cx - ax) * vx + (cy - ay) * vy) * inv))
    qx = ax + t * vx - cx
    qy = ay + t * vy - cy
    return qx * qx + qy * qy


@helper
def _near_box(ax, ay, bx, by, c0, r0, c1, r1, res, ox, oy, rad):
    """Segment a-b within ``rad`` of the box of cells c0..c1 x r0..r1 (inclusive), i.e.
    ``segment_box_dist(...) < rad`` up to rounding, for rad > 0: in squared distances, one division,
    and the segment-box intersection by the separating axes (box sides, then the segment's
    normal) instead of clipping. Its rounding (~1e-16 of the coordinates) differs from
    ``segment_box_dist``'s, so it serves only the tests whose radius leaves a margin of ``_margin``
    (the witness radius d_th - tol - mu), never an exact one."""
    x0 = ox + c0 * res
    y0 = oy + r0 * res
    x1 = ox + (c1 + 1) * res
    y1 = oy + (r1 + 1) * res
    if not rad > 0.0:
        return False
    r2 = rad * rad
    vx = bx - ax
    vy = by - ay
    dx = max(x0 - ax, 0.0, ax - x1)
    dy = max(y0 - ay, 0.0, ay - y1)
    if dx * dx + dy * dy < r2:
        return True
    dx = max(x0 - bx, 0.0, bx - x1)
    dy = max(y0 - by, 0.0, by - y1)
    if dx * dx + dy * dy < r2:
        return True
    # beyond rad of the segment's bounding box: not near
    if min(ax, bx) - rad > x1 or max(ax, bx) + rad < x0 or min(ay, by) - rad > y1 or max(ay, by) + rad < y0:
        return False
    s0 = vx * (y0 - ay) - vy * (x0 - ax)
    s1 = vx * (y0 - ay) - vy * (x1 - ax)
    s2 = vx * (y1 - ay) - vy * (x0 - ax)
    s3 = vx * (y1 - ay) - vy * (x1 - ax)
    if (min(ax, bx) <= x1 and max(ax, bx) >= x0 and min(ay, by) <= y1 and max(ay, by) >= y0
            and not (min(min(s0, s1), min(s2, s3)) > 0.0 or max(max(s0, s1), max(s2, s3)) < 0.0)):
        return True  # they meet
    den = vx * vx + vy * vy
    if not den > 0.0:
        return False
    inv = 1.0 / den
    return (_corner_d2(x0, y0, ax, ay, vx, vy, inv) < r2 or _corner_d2(x1, y0, ax, ay, vx, vy, inv) < r2
            or _corner_d2(x0, y1, ax, ay, vx, vy, inv) < r2 or _corner_d2(x1, y1, ax, ay, vx, vy, inv) < r2)


# the same test, inlined by numba into its one call site in ``_run_end`` (under
# NUMBA_DISABLE_JIT=1 the helper is the plain function, which has no py_func)
_near_box_inline = inline(getattr(_near_box, "py_func", _near_box))


@helper
def _near(ax, ay, bx, by, wc, wr, res, ox, oy, rad):
    """``_near_box`` of the one cell (wc, wr)."""
    return _near_box(ax, ay, bx, by, wc, wr, wc, wr, res, ox, oy, rad)


@helper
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
    """``geometry.segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th)``, trying the
    witness ``wit`` = [col, row] (-1: none) before any scan (``_seen_near``)."""
    return _seen_near(occ, field, res, ox, oy, ax, ay, bx, by, d_th, wit, -1, -1)


@helper
def _seen_near(occ, field, res, ox, oy, ax, ay, bx, by, d_th, wit, gc, gr):
    """``_seen`` that also tries the blocked cells of the 3x3 block around cell (gc, gr) (none
    when gc < 0) as witnesses before scanning: a shortcut past a path's corner usually fails on a
    square next to it.

    A witness nearer than rad = d_th - tol - mu settles the answer alone (see
    ``_first_clear_candidate``); one nearer than d_th - tol needs a failing sample of the
    lower-bound pass too (``_probe_fails``)."""
    thr = d_th - 1e-9
    mu = _margin(occ, res, ox, oy)
    rad = thr - mu
    length = math.sqrt((bx - ax) * (bx - ax) + (by - ay) * (by - ay))  # only for the filter below
    if not length > 0.0:
        return _segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th, wit, 0.0, 0.0)
    # the line-distance bound of ``_band`` skips squares that cannot be nearer than thr
    hx = -(by - ay) / length
    hy = (bx - ax) / length
    reach = thr + 0.5 * res * (abs(hx) + abs(hy)) + _fine(occ, res, ox, oy)
    wc = wit[0]
    wr = wit[1]
    if wc >= 0 and abs(hx * (ox + (wc + 0.5) * res - ax) + hy * (oy + (wr + 0.5) * res - ay)) < reach:
        if _near(ax, ay, bx, by, wc, wr, res, ox, oy, rad):
            return False
        # between rad and thr (exactly, as the exact test measures): the pass must fail too
        if (_near(ax, ay, bx, by, wc, wr, res, ox, oy, thr + mu)
                and _witness_dist(ax, ay, bx, by, wc, wr, res, ox, oy) < thr
                and _probe_fails(field, res, ox, oy, ax, ay, bx, by, d_th, wc, wr)):
            return False
    if gc >= 0:
        rows, cols = occ.shape
        for r in range(max(gr - 1, 0), min(gr + 2, rows)):
            for c in range(max(gc - 1, 0), min(gc + 2, cols)):
                if (occ[r, c] != 0
                        and abs(hx * (ox + (c + 0.5) * res - ax) + hy * (oy + (r + 0.5) * res - ay)) < reach
                        and _near(ax, ay, bx, by, c, r, res, ox, oy, rad)):
                    wit[0] = c
                    wit[1] = r
                    return False
    return _segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th, wit, hx, hy)


@helper
def _box_run(occ, c, r, horizontal, reach):
    """The run of blocked cells through blocked cell (c, r) along its row (``horizontal``) or
    column, at most ``reach`` cells each way: (c0, r0, c1, r1), inclusive."""
    rows, cols = occ.shape
    c0 = c
    c1 = c
    r0 = r
    r1 = r
    if horizontal:
        while c0 > 0 and c - c0 < reach and occ[r, c0 - 1] != 0:
            c0 -= 1
        while c1 < cols - 1 and c1 - c < reach and occ[r, c1 + 1] != 0:
            c1 += 1
    else:
        while r0 > 0 and r - r0 < reach and occ[r0 - 1, c] != 0:
            r0 -= 1
        while r1 < rows - 1 and r1 - r < reach and occ[r1 + 1, c] != 0:
            r1 += 1
    return c0, r0, c1, r1


@helper
def _last_candidate(step, length):
    """The largest k with k * step < length - 1e-12 (the candidate loop's own test); -1 if none."""
    if not 0.0 < length - 1e-12:
        return -1
    k = int(math.floor((length - 1e-12) / step))
    while k > 0 and not k * step < length - 1e-12:
        k -= 1
    while (k + 1) * step < length - 1e-12:
        k += 1
    return k


@helper
def _all_fail(occ, res, ox, oy, px, py, qx, qy, nx, ny, lx, ly, rad):
    """True only when a convex blocked box lies within ``rad`` of both P-N and P-L (L = the last
    candidate): a cell of the 3x3 block around Q, or the run of blocked cells through it along its
    row or column. Then every candidate is within rad of it (convexity, see
    ``_first_clear_candidate``) and none is clear. False means: not shown."""
    rows, cols = occ.shape
    gc = int(math.floor((qx - ox) / res))
    gr = int(math.floor((qy - oy) / res))
    for r in range(max(gr - 1, 0), min(gr + 2, rows)):
        for c in range(max(gc - 1, 0), min(gc + 2, cols)):
            if occ[r, c] == 0 or not _near(px, py, lx, ly, c, r, res, ox, oy, rad):
                continue
            if _near(px, py, nx, ny, c, r, res, ox, oy, rad):
                return True
            for horizontal in (True, False):
                c0, r0, c1, r1 = _box_run(occ, c, r, horizontal, 8)
                if _near_box(px, py, nx, ny, c0, r0, c1, r1, res, ox, oy, rad):
                    return True
    return False


@helper
def _first_clear_candidate(occ, field, res, ox, oy, px, py, qx, qy, nx, ny, step, d_th, wit):
    """``geometry.first_clear_candidate`` with its tests through ``_seen``, and runs of candidates
    c_k settled at once by one blocked witness square W (c_k is exact to ~1e-16 of the
    coordinates; ``_margin`` = mu dwarfs that).

    Why a witness alone settles a candidate: if W lies within rad = d_th - tol - mu of segment
    P-c at some point x, the sample of segment_clear's lower-bound pass nearest x is within
    ``half`` of x (samples are 2 * half apart), so its true clearance D is below rad + half. The
    field is the exact clearance of cell centres and D is 1-Lipschitz, so that sample's bound
    field - |p - centre| - half <= D - half < d_th - tol: the pass fails. Its exact test fails
    on W too. So P-c is not clear.

    Why runs: W grown by rad is convex. If P-c_a and P-c_b both meet it (at x_a, x_b), the
    segment x_a-x_b lies inside it and inside triangle P c_a c_b, and P-c crosses it for every c
    between c_a and c_b. So every c_k from the first candidate within rad of W to the last one
    (found by doubling and bisection on the same distance) is not clear, and the same holds for
    any convex union of blocked squares (``_all_fail``, tried first)."""
    length = math.hypot(qx - nx, qy - ny)
    if length == 0.0:
        return -1
    kl = _last_candidate(step, length)
    if kl < 0:
        return -1
    ux = (qx - nx) / length
    uy = (qy - ny) / length
    mu = _margin(occ, res, ox, oy)
    rad = d_th - 1e-9 - mu
    if rad > 0.0 and _all_fail(occ, res, ox, oy, px, py, qx, qy, nx, ny,
                               nx + kl * step * ux, ny + kl * step * uy, rad):
        return -1
    gc = int(math.floor((qx - ox) / res))
    gr = int(math.floor((qy - oy) / res))
    k = 0
    while k <= kl:
        cx = nx + k * step * ux
        cy = ny + k * step * uy
        if _seen_near(occ, field, res, ox, oy, px, py, cx, cy, d_th, wit, gc, gr):
            return k
        wc = wit[0]
        wr = wit[1]
        if wc >= 0 and rad > 0.0 and _near(px, py, cx, cy, wc, wr, res, ox, oy, rad):
            k = _run_end(px, py, nx, ny, ux, uy, step, k, kl, wc, wr, res, ox, oy, rad)
        k += 1
    return -1


@helper
def _run_end(px, py, nx, ny, ux, uy, step, k, kl, wc, wr, res, ox, oy, rad):
    """The last index of the run of candidates from k (within rad of square (wc, wr); k itself
    is) up to kl: the indices within rad of a convex set form one interval, so a search from the
    kl end - runs usually end just before the clear candidate, near Q - by doubling steps (kl,
    kl-1, kl-3, kl-7, ...), then bisection, finds it. One probe site, so that ``_near_box_inline``
    is inlined once."""
    if k >= kl:
        return kl
    lo = k  # known within rad
    hi = kl + 1  # known not (kl + 1: no candidate)
    gap = 1
    j = kl
    gallop = True
    while True:
        if _near_box_inline(px, py, nx + j * step * ux, ny + j * step * uy, wc, wr, wc, wr, res, ox, oy, rad):
            lo = j
            gallop = False
        else:
            hi = j
        if gallop:
            j = hi - gap
            gap *= 2
            gallop = j > lo
        if not gallop:
            if hi - lo <= 1:
                return lo
            j = (lo + hi) // 2


@njit
def redundant_deletion(occ, field, res, ox, oy, pts, d_th):
    """Once-optimisation: walk B over the path with A the last kept point and C the point after
    B; drop B when A, B, C are collinear (cross product exactly 0) or A-C is clear at ``d_th``.
    Start and Target stay. Returns the kept points (a new array)."""
    n = pts.shape[0]
    if n <= 2:
        return pts.copy()
    out = np.empty((n, 2), np.float64)
    out[0, 0] = pts[0, 0]
    out[0, 1] = pts[0, 1]
    wit = np.full(2, -1, np.int64)
    nk = 1
    ax = pts[0, 0]
    ay = pts[0, 1]
    for i in range(1, n - 1):
        cx = pts[i + 1, 0]
        cy = pts[i + 1, 1]
        cross = (pts[i, 0] - ax) * (cy - ay) - (pts[i, 1] - ay) * (cx - ax)
        if cross == 0.0:
            continue
        # a shortcut past corner B usually fails on a square next to B
        gc = int(math.floor((pts[i, 0] - ox) / res))
        gr = int(math.floor((pts[i, 1] - oy) / res))
        if _seen_near(occ, field, res, ox, oy, ax, ay, cx, cy, d_th, wit, gc, gr):
            continue
        ax = pts[i, 0]
        ay = pts[i, 1]
        out[nk, 0] = ax
        out[nk, 1] = ay
        nk += 1
    out[nk, 0] = pts[n - 1, 0]
    out[nk, 1] = pts[n - 1, 1]
    return out[:nk + 1]


@njit
def relax(occ, field, res, ox, oy, pts, step, d_th, reverse):
    """Twice/thrice-optimisation: for each interior point Q_i (from the Start end, or from the
    Target end when ``reverse``) with P the previous output point and N the next input point,
    take the first candidate N + k*step*(Q_i-N)/|Q_i-N| that P sees (``first_clear_candidate``):
    k = 0 drops Q_i, k > 0 moves it there, none keeps it. Returns a new array in path order
    (filled from its end when ``reverse``, so no reversal copies)."""
    n = pts.shape[0]
    if n <= 2:
        return pts.copy()  # no interior point (reversing twice changes nothing)
    out = np.empty((n, 2), np.float64)
    wit = np.full(2, -1, np.int64)
    first = n - 1 if reverse else 0
    sgn = -1 if reverse else 1  # walk direction in pts and in out
    px = pts[first, 0]
    py = pts[first, 1]
    out[first, 0] = px
    out[first, 1] = py
    o = first  # index in out of the last output point
    for i in range(1, n - 1):
        s = first + sgn * i
        qx = pts[s, 0]
        qy = pts[s, 1]
        nx = pts[s + sgn, 0]
        ny = pts[s + sgn, 1]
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
        o += sgn
        out[o, 0] = qx
        out[o, 1] = qy
        px = qx
        py = qy
    last = n - 1 - first
    o += sgn
    out[o, 0] = pts[last, 0]
    out[o, 1] = pts[last, 1]
    return out[o:] if reverse else out[:o + 1]


@njit
def path_shape(pts, field, res, ox, oy):
    """(turning, cap) for ``global_planner.path_stats``: the summed absolute heading change (rad)
    between consecutive non-zero segments, and the least ``field[cell] + |p - centre|`` over the
    points inside the grid (an upper bound of the path's clearance; inf if none). The same
    arithmetic, in the same order, as the Python loops it replaces."""
    n = pts.shape[0]
    turning = 0.0
    prev = 0.0
    have = False
    for k in range(n - 1):
        sx = pts[k + 1, 0] - pts[k, 0]
        sy = pts[k + 1, 1] - pts[k, 1]
        if sx != 0.0 or sy != 0.0:
            h = math.atan2(sy, sx)
            if have:
                turning += abs((h - prev + math.pi) % (2 * math.pi) - math.pi)
            prev = h
            have = True
    rows, cols = field.shape
    cap = math.inf
    for k in range(n):
        x = pts[k, 0]
        y = pts[k, 1]
        c = int(math.floor((x - ox) / res))
        r = int(math.floor((y - oy) / res))
        if 0 <= c < cols and 0 <= r < rows:
            cap = min(cap, field[r, c] + math.hypot(x - (ox + (c + 0.5) * res), y - (oy + (r + 0.5) * res)))
    return turning, cap
