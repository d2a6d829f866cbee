"""The paper's path-optimisation stages as whole-path kernels (SPEC §3.1-3.3).

``redundant_deletion`` and ``relax`` (one kernel, ``path_stage``) are the loops of their plugins
(``plugins/optimisers``), with the same arithmetic in the same order: their results are
bit-identical to those Python loops. ``pts`` is a C-contiguous float64 (n, 2) array in world
coordinates (m); ``occ, field, res, ox, oy`` are as in ``geometry.py``.

Every visibility test gives exactly the answer of ``geometry.segment_clear`` (the candidate scan
that of ``geometry.first_clear_candidate``), only faster: a blocked *witness* square close enough to
a segment settles its test with no scan, and one witness settles a run of candidates at once. Why
these shortcuts never change an answer: docs/design/global-path-kernels.md. ``tests/test_astar.py``
checks them against geometry.py and the former Python loops.

Helpers are compiled without numba's runtime (``_jit.helper``), so the arrays they are passed are
not reference-counted on every call; they allocate nothing.

``min``, ``max`` and ``int`` are written out as conditionals (``b if b < a else a`` is Python's
``min(a, b)`` to the bit, NaN included) and ``math.floor`` is already an integer: numba compiles
each of those builtins anew for every signature and every set of compile flags its callers have,
about 0.4 s of a cold ``eadfa plan``'s compile."""

import math

import numpy as np

from ._jit import helper, njit, twin
from .geometry import axis_excess, border_dist, segment_box_dist


@helper
def _around(row, col, rows, cols):
    """The index ranges [r0, r1) x [c0, c1) of the 3 x 3 cells around (col, row), clipped to
    the grid."""
    r0 = row - 1 if row - 1 > 0 else 0
    r1 = row + 2 if row + 2 < rows else rows
    c0 = col - 1 if col - 1 > 0 else 0
    c1 = col + 2 if col + 2 < cols else cols
    return r0, r1, c0, c1


@helper
def _bound_samples(res, ax, ay, bx, by):
    """(n, half) of ``geometry.segment_clear``'s lower-bound pass: samples at t = k / n, k = 0..n,
    at most res / 2 apart; ``half`` is half their spacing (m)."""
    length = math.hypot(bx - ax, by - ay)
    step = 0.5 * res
    n = math.ceil(length / step)
    n = n if n > 1 else 1
    return n, 0.5 * length / n


@helper
def _bound_at(field, res, ox, oy, ax, ay, bx, by, n, half, k):
    """The pass's lower bound of the clearance at sample k, ``field[cell] - |p - centre| - half``
    (m), with segment_clear's formula and rounding; NaN when the sample lies outside the grid."""
    rows, cols = field.shape
    t = k / n
    px = ax + t * (bx - ax)
    py = ay + t * (by - ay)
    c = math.floor((px - ox) / res)
    r = math.floor((py - oy) / res)
    if c < 0 or r < 0 or c >= cols or r >= rows:
        return math.nan
    return field[r, c] - math.hypot(px - (ox + (c + 0.5) * res), py - (oy + (r + 0.5) * res)) - half


@helper
def _bound_fails_near(field, res, ox, oy, ax, ay, bx, by, d_th, t_hint):
    """True when the pass's sample nearest to segment parameter ``t_hint`` (0..1) lies inside the
    grid with a bound below d_th - tol, which proves a-b not clear; False proves nothing."""
    n, half = _bound_samples(res, ax, ay, bx, by)
    k = math.floor(t_hint * n + 0.5)
    k = k if k > 0 else 0
    k = n if n < k else k
    return _bound_at(field, res, ox, oy, ax, ay, bx, by, n, half, k) < d_th - 1e-9  # NaN: False


@helper
def _witness_margin(occ, res, ox, oy):
    """The margin mu (m) of the witness tests: far above the rounding of coordinates on this map
    (~1e-16 of their size), far below a cell: 1e-6 cells plus 1e-10 of the coordinate range. A
    blocked square within d_th - tol - mu of a segment proves it not clear despite rounding."""
    rows, cols = occ.shape
    return 1e-6 * res + 1e-10 * (abs(ox) + abs(oy) + (rows + cols) * res)


@helper
def _rounding_slack(occ, res, ox, oy):
    """A slack (m) far above the rounding of a few operations on this map's coordinates and far
    below tol = 1e-9: 1e-12 cells plus 1e-14 of the coordinate range. Bands widened by it still hold
    every square that rounding could put below the threshold."""
    rows, cols = occ.shape
    return 1e-12 * res + 1e-14 * (abs(ox) + abs(oy) + (rows + cols) * res)


@helper
def _bound_pass(field, res, ox, oy, ax, ay, bx, by, d_th):
    """``geometry.segment_clear``'s lower-bound pass, samples in its order: 1 when every bound is >=
    d_th - tol, 0 when one is below, -1 when a sample lies outside the grid (segment_clear is then
    False at once)."""
    n, half = _bound_samples(res, ax, ay, bx, by)
    for k in range(n + 1):
        bound = _bound_at(field, res, ox, oy, ax, ay, bx, by, n, half, k)
        if bound != bound:
            return -1
        if bound < d_th - 1e-9:
            return 0
    return 1


@helper
def _clear_by_scan(occ, field, res, ox, oy, ax, ay, bx, by, d_th, witness, normal_x, normal_y):
    """``geometry.segment_clear`` of a-b at ``d_th`` (same answer), from the lower-bound pass and
    ``_band_scan``. When a blocked square makes it False, that square's (col, row) is written to
    ``witness``. (normal_x, normal_y) is the segment's unit normal, (0, 0) when a = b.

    On a narrow band (d_th - tol <= res, both ends at least that far inside the map) the band scan
    runs before the pass: on corridor maps, where d_th is the corridors' own clearance, the pass
    nearly always fails, so its cost is saved. Why the answer is still segment_clear's: the design
    note."""
    tol = 1e-9
    d_accept = d_th - tol
    rows, cols = occ.shape
    inside = (border_dist(ax, ay, ox, oy, cols * res, rows * res) >= d_accept
              and border_dist(bx, by, ox, oy, cols * res, rows * res) >= d_accept)
    if _witness_margin(occ, res, ox, oy) < d_accept <= res and inside:
        found = _band_scan(occ, res, ox, oy, ax, ay, bx, by, d_accept, witness, normal_x, normal_y)
        if found == 0:
            return True
        if found == 1:
            return False
        return _bound_pass(field, res, ox, oy, ax, ay, bx, by, d_th) == 1
    bound_result = _bound_pass(field, res, ox, oy, ax, ay, bx, by, d_th)
    if bound_result != 0:
        return bound_result == 1
    if not inside:
        return False
    if not d_accept > 0.0:
        return True  # no distance is below d_accept <= 0
    return _band_scan(occ, res, ox, oy, ax, ay, bx, by, d_accept, witness, normal_x, normal_y) == 0


@helper
def _band_scan(occ, res, ox, oy, ax, ay, bx, by, d_accept, witness, normal_x, normal_y):
    """The exact test of ``geometry.segment_clear`` on a narrower band: the first blocked square, in
    ``geometry.segment_clearance``'s visiting order, with ``segment_box_dist < d_accept`` (d_accept
    = d_th - tol), searched within d_accept + ``_rounding_slack`` of a-b. Returns 0 when there is
    none, 1 when it is nearer than d_accept - ``_witness_margin``, 2 when between; the square found
    is written to ``witness`` as (col, row). Squares whose distance to the segment's line, from the
    unit normal (normal_x, normal_y), puts them outside the band are skipped ((0, 0): no skip).

    Why not geometry.segment_clearance itself: it returns the distance but not the square, and
    without the witnesses the stages ran 1.0-24x slower (geometric mean 3.4x over the six paper
    scenarios and the random/rooms/maze 1000x1000 maps, both d_th rules). A geometry scan that also
    returns the square, with segment_clearance's arithmetic (on which path_min_clearance and the DWA
    kernels' results depend bit for bit), was still 1.07-1.09x slower (15-16 of 18 cases; this scan
    against a copy of itself: 1.00-1.01x). Figures: docs/design/global-path-kernels.md."""
    rows, cols = occ.shape
    margin = _witness_margin(occ, res, ox, oy)
    slack = _rounding_slack(occ, res, ox, oy)
    cap = d_accept + slack
    inv_res = 1.0 / res
    transposed = abs(by - ay) > abs(bx - ax)
    if transposed:
        au, av, bu, bv, ou, ov = ay, ax, by, bx, oy, ox
        nu, nv = rows, cols
    else:
        au, av, bu, bv, ou, ov = ax, ay, bx, by, ox, oy
        nu, nv = cols, rows
    umin = bu if bu < au else au
    umax = bu if bu > au else au
    i0 = math.floor((umin - cap - ou) * inv_res)
    i0 = i0 if i0 > 0 else 0
    i1 = math.floor((umax + cap - ou) * inv_res)
    i1 = i1 if i1 < nu - 1 else nu - 1
    du = bu - au
    slope = 0.0 if du == 0.0 else (bv - av) / du
    # the normal in the (u, v) frame, up to its sign
    normal_u = normal_y if transposed else normal_x
    normal_v = normal_x if transposed else normal_y
    reach = math.inf
    if normal_u != 0.0 or normal_v != 0.0:
        reach = d_accept + 0.5 * res * (abs(normal_u) + abs(normal_v)) + slack
    line_offset0 = normal_u * (ou + 0.5 * res - au) + normal_v * (ov + 0.5 * res - av)
    line_step_u = normal_u * res
    line_step_v = normal_v * res
    for i in range(i0, i1 + 1):
        u_lo = ou + i * res - cap
        u_lo = umin if umin > u_lo else u_lo
        u_hi = ou + (i + 1) * res + cap
        u_hi = umax if umax < u_hi else u_hi
        if u_lo > u_hi:
            continue
        va = av + (u_lo - au) * slope
        vb = av + (u_hi - au) * slope
        j0 = math.floor(((vb if vb < va else va) - cap - ov) * inv_res)
        j0 = j0 if j0 > 0 else 0
        j1 = math.floor(((vb if vb > va else va) + cap - ov) * inv_res)
        j1 = j1 if j1 < nv - 1 else nv - 1
        line_offset_i = line_offset0 + line_step_u * i
        for j in range(j0, j1 + 1):
            blocked = occ[i, j] != 0 if transposed else occ[j, i] != 0
            if blocked and abs(line_offset_i + line_step_v * j) < reach:
                c = j if transposed else i
                r = i if transposed else j
                d = segment_box_dist(ax, ay, bx, by, ox + c * res, oy + r * res,
                                     ox + (c + 1) * res, oy + (r + 1) * res)
                if d < d_accept:
                    witness[0] = c
                    witness[1] = r
                    return 1 if d < d_accept - margin else 2
    return 0


@helper
def _witness_dist(ax, ay, bx, by, witness_col, witness_row, res, ox, oy):
    """Exact distance (m) from segment a-b to the square of cell (witness_col, witness_row), by
    ``geometry.segment_box_dist``."""
    return segment_box_dist(ax, ay, bx, by, ox + witness_col * res, oy + witness_row * res,
                            ox + (witness_col + 1) * res, oy + (witness_row + 1) * res)


@helper
def _point_segment_dist_sq(cx, cy, ax, ay, vx, vy, inv_len_sq):
    """Squared distance from (cx, cy) to segment a-(a+v); inv_len_sq = 1 / |v|^2."""
    t = ((cx - ax) * vx + (cy - ay) * vy) * inv_len_sq
    t = t if t > 0.0 else 0.0  # min(1.0, max(0.0, t))
    t = t if t < 1.0 else 1.0
    qx = ax + t * vx - cx
    qy = ay + t * vy - cy
    return qx * qx + qy * qy


@helper
def _near_box(ax, ay, bx, by, c0, r0, c1, r1, res, ox, oy, radius):
    """Segment a-b within ``radius`` (m) of the box of cells c0..c1 x r0..r1 (inclusive):
    ``segment_box_dist(...) < radius`` up to rounding, and False for radius <= 0. Squared distances
    and separating axes instead of clipping, so its rounding (~1e-16 of the coordinates) differs
    from segment_box_dist's: it serves only tests whose radius keeps the margin of
    ``_witness_margin``, never an exact one."""
    x0 = ox + c0 * res
    y0 = oy + r0 * res
    x1 = ox + (c1 + 1) * res
    y1 = oy + (r1 + 1) * res
    if not radius > 0.0:
        return False
    radius_sq = radius * radius
    vx = bx - ax
    vy = by - ay
    dx = axis_excess(ax, x0, x1)
    dy = axis_excess(ay, y0, y1)
    if dx * dx + dy * dy < radius_sq:
        return True
    dx = axis_excess(bx, x0, x1)
    dy = axis_excess(by, y0, y1)
    if dx * dx + dy * dy < radius_sq:
        return True
    x_lo = bx if bx < ax else ax
    x_hi = bx if bx > ax else ax
    y_lo = by if by < ay else ay
    y_hi = by if by > ay else ay
    # beyond radius of the segment's bounding box: not near
    if x_lo - radius > x1 or x_hi + radius < x0 or y_lo - radius > y1 or y_hi + radius < y0:
        return False
    side00 = vx * (y0 - ay) - vy * (x0 - ax)
    side10 = vx * (y0 - ay) - vy * (x1 - ax)
    side01 = vx * (y1 - ay) - vy * (x0 - ax)
    side11 = vx * (y1 - ay) - vy * (x1 - ax)
    # the least and the greatest side of the four corners (min(min(s00, s10), min(s01, s11)), ...)
    a = side10 if side10 < side00 else side00
    b = side11 if side11 < side01 else side01
    side_lo = b if b < a else a
    a = side10 if side10 > side00 else side00
    b = side11 if side11 > side01 else side01
    side_hi = b if b > a else a
    if (x_lo <= x1 and x_hi >= x0 and y_lo <= y1 and y_hi >= y0
            and not (side_lo > 0.0 or side_hi < 0.0)):
        return True  # they meet
    len_sq = vx * vx + vy * vy
    if not len_sq > 0.0:
        return False
    inv_len_sq = 1.0 / len_sq
    return (_point_segment_dist_sq(x0, y0, ax, ay, vx, vy, inv_len_sq) < radius_sq
            or _point_segment_dist_sq(x1, y0, ax, ay, vx, vy, inv_len_sq) < radius_sq
            or _point_segment_dist_sq(x0, y1, ax, ay, vx, vy, inv_len_sq) < radius_sq
            or _point_segment_dist_sq(x1, y1, ax, ay, vx, vy, inv_len_sq) < radius_sq)


@helper
def _near_cell(ax, ay, bx, by, witness_col, witness_row, res, ox, oy, radius):
    """``_near_box`` of the one cell (witness_col, witness_row)."""
    return _near_box(ax, ay, bx, by, witness_col, witness_row, witness_col, witness_row, res, ox, oy, radius)


@helper
def _bound_fails_at_witness(field, res, ox, oy, ax, ay, bx, by, d_th, witness_col, witness_row):
    """``_bound_fails_near`` at the sample nearest to the centre of the square of cell (witness_col,
    witness_row)."""
    vx = bx - ax
    vy = by - ay
    len_sq = vx * vx + vy * vy
    t = 0.0
    if len_sq > 0.0:
        t = ((ox + (witness_col + 0.5) * res - ax) * vx + (oy + (witness_row + 0.5) * res - ay) * vy) / len_sq
    return _bound_fails_near(field, res, ox, oy, ax, ay, bx, by, d_th, t)


@twin
def _clear_with_witness(occ, field, res, ox, oy, ax, ay, bx, by, d_th, witness):
    """``geometry.segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th)``, trying ``witness``
    = [col, row] (-1: none) before any scan, and updating it (``_clear_near_corner``)."""
    return _clear_near_corner(occ, field, res, ox, oy, ax, ay, bx, by, d_th, witness, -1, -1)


@helper
def _clear_near_corner(occ, field, res, ox, oy, ax, ay, bx, by, d_th, witness, corner_col, corner_row):
    """``_clear_with_witness`` that also tries the blocked cells of the 3x3 block around cell
    (corner_col, corner_row) (none when corner_col < 0) as witnesses before scanning: a shortcut
    past a path's corner usually fails on a square next to it. A witness within d_th - tol - margin
    settles the answer alone; one within d_th - tol needs a failing sample of the lower-bound pass
    too (``_bound_fails_at_witness``)."""
    d_accept = d_th - 1e-9
    margin = _witness_margin(occ, res, ox, oy)
    radius = d_accept - margin
    length = math.sqrt((bx - ax) * (bx - ax) + (by - ay) * (by - ay))  # only for the filter below
    if not length > 0.0:
        return _clear_by_scan(occ, field, res, ox, oy, ax, ay, bx, by, d_th, witness, 0.0, 0.0)
    # the line-distance bound of ``_band_scan`` skips squares that cannot be nearer than d_accept
    normal_x = -(by - ay) / length
    normal_y = (bx - ax) / length
    reach = d_accept + 0.5 * res * (abs(normal_x) + abs(normal_y)) + _rounding_slack(occ, res, ox, oy)
    witness_col = witness[0]
    witness_row = witness[1]
    if (witness_col >= 0 and abs(normal_x * (ox + (witness_col + 0.5) * res - ax)
                                 + normal_y * (oy + (witness_row + 0.5) * res - ay)) < reach):
        if _near_cell(ax, ay, bx, by, witness_col, witness_row, res, ox, oy, radius):
            return False
        # between radius and d_accept (exactly, as the exact test measures): the pass must fail too
        if (_near_cell(ax, ay, bx, by, witness_col, witness_row, res, ox, oy, d_accept + margin)
                and _witness_dist(ax, ay, bx, by, witness_col, witness_row, res, ox, oy) < d_accept
                and _bound_fails_at_witness(field, res, ox, oy, ax, ay, bx, by, d_th,
                                            witness_col, witness_row)):
            return False
    if corner_col >= 0:
        rows, cols = occ.shape
        r0, r1, c0, c1 = _around(corner_row, corner_col, rows, cols)
        for r in range(r0, r1):
            for c in range(c0, c1):
                if (occ[r, c] != 0
                        and abs(normal_x * (ox + (c + 0.5) * res - ax)
                                + normal_y * (oy + (r + 0.5) * res - ay)) < reach
                        and _near_cell(ax, ay, bx, by, c, r, res, ox, oy, radius)):
                    witness[0] = c
                    witness[1] = r
                    return False
    return _clear_by_scan(occ, field, res, ox, oy, ax, ay, bx, by, d_th, witness, normal_x, normal_y)


@helper
def _blocked_run(occ, c, r, horizontal, reach):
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
    k = math.floor((length - 1e-12) / step)
    while k > 0 and not k * step < length - 1e-12:
        k -= 1
    while (k + 1) * step < length - 1e-12:
        k += 1
    return k


@helper
def _all_candidates_fail(occ, res, ox, oy, px, py, qx, qy, nx, ny, lx, ly, radius):
    """True only when a convex box of blocked cells lies within ``radius`` of both P-N and P-L (L =
    the last candidate): a cell of the 3x3 block around Q, or the run of blocked cells through it
    along its row or column. Then every candidate is within radius of that box (convexity: the
    design note) and none is clear. False proves nothing."""
    rows, cols = occ.shape
    q_col = math.floor((qx - ox) / res)
    q_row = math.floor((qy - oy) / res)
    r0, r1, c0, c1 = _around(q_row, q_col, rows, cols)
    for r in range(r0, r1):
        for c in range(c0, c1):
            if occ[r, c] == 0 or not _near_cell(px, py, lx, ly, c, r, res, ox, oy, radius):
                continue
            if _near_cell(px, py, nx, ny, c, r, res, ox, oy, radius):
                return True
            for horizontal in (True, False):
                c0, r0, c1, r1 = _blocked_run(occ, c, r, horizontal, 8)
                if _near_box(px, py, nx, ny, c0, r0, c1, r1, res, ox, oy, radius):
                    return True
    return False


@helper
def _first_clear_candidate(occ, field, res, ox, oy, px, py, qx, qy, nx, ny, step, d_th, witness):
    """``geometry.first_clear_candidate`` (the same index k, or -1): each test through
    ``_clear_near_corner``, and a run of candidates that one witness square shows blocked is skipped
    at once (``_run_end``), after ``_all_candidates_fail`` has had its try. ``witness`` is read and
    updated. Why a witness settles a candidate and a run: the design note."""
    length = math.hypot(qx - nx, qy - ny)
    if length == 0.0:
        return -1
    last_k = _last_candidate(step, length)
    if last_k < 0:
        return -1
    ux = (qx - nx) / length
    uy = (qy - ny) / length
    margin = _witness_margin(occ, res, ox, oy)
    radius = d_th - 1e-9 - margin
    if radius > 0.0 and _all_candidates_fail(occ, res, ox, oy, px, py, qx, qy, nx, ny,
                                             nx + last_k * step * ux, ny + last_k * step * uy, radius):
        return -1
    q_col = math.floor((qx - ox) / res)
    q_row = math.floor((qy - oy) / res)
    k = 0
    while k <= last_k:
        cx = nx + k * step * ux
        cy = ny + k * step * uy
        if _clear_near_corner(occ, field, res, ox, oy, px, py, cx, cy, d_th, witness, q_col, q_row):
            return k
        witness_col = witness[0]
        witness_row = witness[1]
        if (witness_col >= 0 and radius > 0.0
                and _near_cell(px, py, cx, cy, witness_col, witness_row, res, ox, oy, radius)):
            k = _run_end(px, py, nx, ny, ux, uy, step, k, last_k, witness_col, witness_row, res, ox, oy,
                         radius)
        k += 1
    return -1


@helper
def _run_end(px, py, nx, ny, ux, uy, step, k, last_k, witness_col, witness_row, res, ox, oy, radius):
    """The last index, from k up to last_k, of the run of candidates within ``radius`` of the square
    of cell (witness_col, witness_row) (k itself is). Those indices form one interval (the square
    grown by radius is convex), searched from the last_k end, where runs usually end just before the
    clear candidate: doubling steps (last_k, last_k-1, last_k-3, ...), then bisection."""
    if k >= last_k:
        return last_k
    lo = k  # known within radius
    hi = last_k + 1  # known not (last_k + 1: no candidate)
    gap = 1
    j = last_k
    gallop = True
    while True:
        if _near_box(px, py, nx + j * step * ux, ny + j * step * uy, witness_col, witness_row,
                     witness_col, witness_row, res, ox, oy, radius):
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
def path_stage(occ, field, res, ox, oy, pts, stage, step, d_th):
    """One stage of the global path's optimisation: ``stage`` 0 = redundant-point deletion
    (``redundant_deletion``; ``step`` unused), 1 = forward relaxation, 2 = reverse relaxation
    (``relax``). Returns a new array. The three stages are one kernel so that numba optimises and
    emits the visibility helpers they share once, not once per stage: a cold ``eadfa plan``
    compiles about 0.3 s less."""
    n = pts.shape[0]
    if n <= 2:
        return pts.copy()  # no interior point (reversing twice changes nothing)
    out = np.empty((n, 2), np.float64)
    witness = np.empty(2, np.int64)  # (col, row) of the last blocked square found, none yet
    witness[0] = -1
    witness[1] = -1
    if stage == 0:
        # walk B over the path with A the last kept point and C the point after B
        out[0, 0] = pts[0, 0]
        out[0, 1] = pts[0, 1]
        n_kept = 1
        ax = pts[0, 0]
        ay = pts[0, 1]
        for i in range(1, n - 1):
            cx = pts[i + 1, 0]
            cy = pts[i + 1, 1]
            cross = (pts[i, 0] - ax) * (cy - ay) - (pts[i, 1] - ay) * (cx - ax)
            if cross == 0.0:
                continue
            # a shortcut past corner B usually fails on a square next to B
            corner_col = math.floor((pts[i, 0] - ox) / res)
            corner_row = math.floor((pts[i, 1] - oy) / res)
            if _clear_near_corner(occ, field, res, ox, oy, ax, ay, cx, cy, d_th, witness, corner_col, corner_row):
                continue
            ax = pts[i, 0]
            ay = pts[i, 1]
            out[n_kept, 0] = ax
            out[n_kept, 1] = ay
            n_kept += 1
        out[n_kept, 0] = pts[n - 1, 0]
        out[n_kept, 1] = pts[n - 1, 1]
        return out[:n_kept + 1]
    reverse = stage == 2
    first = n - 1 if reverse else 0
    direction = -1 if reverse else 1  # walk direction in pts and in out
    px = pts[first, 0]
    py = pts[first, 1]
    out[first, 0] = px
    out[first, 1] = py
    last_out = first  # index in out of the last output point
    for i in range(1, n - 1):
        src = first + direction * i
        qx = pts[src, 0]
        qy = pts[src, 1]
        nx = pts[src + direction, 0]
        ny = pts[src + direction, 1]
        k = _first_clear_candidate(occ, field, res, ox, oy, px, py, qx, qy, nx, ny, step, d_th, witness)
        if k == 0:
            continue  # N itself is visible from P: Q_i is redundant
        if k > 0:
            dx = qx - nx
            dy = qy - ny
            dist = np.hypot(dx, dy)
            t = k * step
            qx = nx + t * (dx / dist)
            qy = ny + t * (dy / dist)
        last_out += direction
        out[last_out, 0] = qx
        out[last_out, 1] = qy
        px = qx
        py = qy
    last = n - 1 - first
    last_out += direction
    out[last_out, 0] = pts[last, 0]
    out[last_out, 1] = pts[last, 1]
    return out[last_out:] if reverse else out[:last_out + 1]


def redundant_deletion(occ, field, res, ox, oy, pts, d_th):
    """Once-optimisation: walk B over the path with A the last kept point and C the point after
    B; drop B when A, B, C are collinear (cross product exactly 0) or A-C is clear at ``d_th``
    (m). Start and Target stay. Returns the kept points (a new array). (``path_stage`` 0.)"""
    return path_stage(occ, field, res, ox, oy, pts, 0, 0.0, d_th)


def relax(occ, field, res, ox, oy, pts, step, d_th, reverse):
    """Twice/thrice-optimisation: for each interior point Q_i (from the Start end, or from the
    Target end when ``reverse``) with P the previous output point and N the next input point,
    take the first candidate N + k*step*(Q_i-N)/|Q_i-N| that P sees (``first_clear_candidate``):
    k = 0 drops Q_i, k > 0 moves it there, none keeps it. ``step`` (m) is the candidate spacing,
    ``d_th`` (m) the clearance kept. Returns a new array in path order (filled from its end when
    ``reverse``, so no reversal copies). (``path_stage`` 1 or 2.)"""
    return path_stage(occ, field, res, ox, oy, pts, 2 if reverse else 1, step, d_th)
