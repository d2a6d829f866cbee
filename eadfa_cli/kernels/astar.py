"""8-neighbour A* on a grid (SPEC §2): octile heuristic, no corner cutting, deterministic ties.

Ties: the open list yields the smallest (f, h, node index), compared as float64 (smaller h = the
deeper node), exactly like the plain-Python twin ``tests/reference.py``. Costs are in cells
(1 and sqrt 2); the caller multiplies by the resolution.

``astar_grid`` (plain Python) picks the kernel and lends it a per-thread workspace kept between
queries (``_workspace``). Its results depend on the arguments only: the kernel rewrites the
whole ``state`` array first and reads every other workspace entry only after writing it in the
same query (``g``/``pos`` only of cells flagged "discovered" in ``state``, the heap below ``size``).

``_astar_packed`` (rows, cols <= 4096) differs from the twin only in ways that cannot change the
expansion order, the parents, the costs or the count:

* Heap entries are two uint64 words compared lexicographically. ``k1`` = the bit pattern of f:
  f is finite and >= 0, and non-negative IEEE doubles order like their bit patterns read as
  unsigned integers. ``k2`` = the top 39 bits of h's bit pattern, then the padded cell index in
  the low 25 bits ((rows+2)*(cols+2) <= 4098**2 < 2**25; the padded index orders like
  row*cols + col, both being row-major). Truncating h cannot reorder two h values: h = sqrt2*m + d
  with integers 0 <= m, d <= 4095, so two distinct h differ by |Dd + sqrt2*Dm| >= 1 if Dm = 0, else
  by at least min over 1 <= q <= 4095 of |q*sqrt2 - round(q*sqrt2)| = 1.4868e-4 (q = 2378, a Pell
  convergent; best approximations occur only at convergents, the next is q = 5741). The computed h
  is within 1e-12 of the real one. h < sqrt2*4095 < 2**13, so the 27 mantissa bits kept leave a
  truncation step <= 2**(12-27) = 3.05e-5 < 1.4868e-4: distinct h fall in distinct steps, and
  truncation is monotone, so (top bits, index) orders exactly like (h, index).
* Decrease-key instead of lazy deletion: an improved open cell moves up in place (``pos`` holds
  each open cell's heap slot) instead of being pushed again. The twin's stale entries of a cell
  are never smaller than its newest one (g only decreases, h is fixed), so its next live pop is
  always the open cell with the smallest current key - the one this heap pops; equal duplicates
  only ever expand the same cell once in both.
* Open cells have distinct keys (the index is part of ``k2``), so any correct priority queue pops
  the same cell: here a 4-ary heap (half the depth of a binary one; the smallest of four children
  is picked without branches).
* A fresh child whose key beats the heap root is held in registers (``nk1``, ``nk2``) instead of
  being pushed; the next pop takes the smaller of it and the root (pushing it if the root wins),
  so every pop is still the minimum over all open cells.
* The grid is copied into a padded byte array with a blocked border, so neighbours need no bounds
  checks. ``state`` bits: 1 occupied, 2 closed, 4 discovered (g valid), bits 3-5 the direction of
  the parent move (replaces a parent array).

Larger maps use ``_astar_general``: the twin's search with (f, h, index) in three heap arrays.
"""

import math
import threading

import numpy as np

from ._jit import njit

MAX_PACKED_SIDE = 4096


@njit
def _sift_up(heap, pos, i, k1, k2, q, idx_mask):
    """Put key (k1, k2) of padded cell q at slot i of the 4-ary heap and sift it up: a parent
    with a larger key moves down. ``pos`` follows every entry moved."""
    while i > 0:
        pi = (i - 1) >> 2
        pk1 = heap[2 * pi]
        pk2 = heap[2 * pi + 1]
        if k1 < pk1 or (k1 == pk1 and k2 < pk2):
            heap[2 * i] = pk1
            heap[2 * i + 1] = pk2
            pos[np.int64(pk2 & idx_mask)] = i
            i = pi
        else:
            break
    heap[2 * i] = k1
    heap[2 * i + 1] = k2
    pos[q] = i


@njit
def _search(state, g, pos, heap, w, gr, gc, pgoal):
    """The main loop of ``_astar_packed`` on its padded workspace (start already in heap[0:2]);
    ``gr``, ``gc`` are the goal's padded row and column. Returns (found, expansions)."""
    sqrt2 = math.sqrt(2.0)
    idx_mask = np.uint64((1 << 25) - 1)
    h_mask = ~idx_mask
    bits_f = np.empty(1, np.float64)
    bits_u = bits_f.view(np.uint64)  # a float64's bit pattern: write bits_f[0], read bits_u[0]
    # moves E, N, W, S, NE, NW, SW, SE (row 0 at the bottom) as padded offsets
    offs = (1, w, -1, -w, w + 1, w - 1, -w - 1, -w + 1)
    drs = (0, 1, 0, -1, 1, 1, -1, -1)
    dcs = (1, 0, -1, 0, 1, -1, -1, 1)
    low = np.zeros(256, np.int64)  # index of the lowest set bit of a byte
    for v in range(1, 256):
        b = 0
        while (v >> b) & 1 == 0:
            b += 1
        low[v] = b
    size = 1
    expansions = 0
    has_next = False
    nk1 = np.uint64(0)
    nk2 = np.uint64(0)
    while True:
        # pop the minimum of the held entry and the 4-ary heap
        take_next = False
        if has_next:
            has_next = False
            if size > 0 and (heap[0] < nk1 or (heap[0] == nk1 and heap[1] < nk2)):
                # the root wins: push the held entry
                _sift_up(heap, pos, size, nk1, nk2, np.int64(nk2 & idx_mask), idx_mask)
                size += 1
            else:
                take_next = True
        if take_next:
            p = np.int64(nk2 & idx_mask)
        else:
            if size == 0:
                break
            p = np.int64(heap[1] & idx_mask)
            size -= 1
            if size > 0:  # sift the last entry down from the root
                lk1 = heap[2 * size]
                lk2 = heap[2 * size + 1]
                i = 0
                while True:
                    c0 = 4 * i + 1
                    if c0 + 3 < size:  # four children: branch-free minimum
                        a1 = heap[2 * c0]
                        a2 = heap[2 * c0 + 1]
                        b1 = heap[2 * c0 + 2]
                        b2 = heap[2 * c0 + 3]
                        e1 = heap[2 * c0 + 4]
                        e2 = heap[2 * c0 + 5]
                        d1 = heap[2 * c0 + 6]
                        d2 = heap[2 * c0 + 7]
                        lab = (b1 < a1) | ((b1 == a1) & (b2 < a2))
                        led = (d1 < e1) | ((d1 == e1) & (d2 < e2))
                        x1 = b1 if lab else a1
                        x2 = b2 if lab else a2
                        xi = c0 + 1 if lab else c0
                        y1 = d1 if led else e1
                        y2 = d2 if led else e2
                        yi = c0 + 3 if led else c0 + 2
                        lxy = (y1 < x1) | ((y1 == x1) & (y2 < x2))
                        bk1 = y1 if lxy else x1
                        bk2 = y2 if lxy else x2
                        best = yi if lxy else xi
                    elif c0 < size:
                        best = c0
                        bk1 = heap[2 * c0]
                        bk2 = heap[2 * c0 + 1]
                        for j in range(c0 + 1, size):
                            j1 = heap[2 * j]
                            j2 = heap[2 * j + 1]
                            if j1 < bk1 or (j1 == bk1 and j2 < bk2):
                                best = j
                                bk1 = j1
                                bk2 = j2
                    else:
                        break
                    if bk1 < lk1 or (bk1 == lk1 and bk2 < lk2):
                        heap[2 * i] = bk1
                        heap[2 * i + 1] = bk2
                        pos[np.int64(bk2 & idx_mask)] = i
                        i = best
                    else:
                        break
                heap[2 * i] = lk1
                heap[2 * i + 1] = lk2
                pos[np.int64(lk2 & idx_mask)] = i
        state[p] |= 2
        expansions += 1
        if p == pgoal:
            return True, expansions
        r = p // w
        c = p - r * w
        gn = g[p]
        # bit k of m: move k allowed (target free and not closed, no corner cut)
        se = state[p + 1]
        sn = state[p + w]
        sw = state[p - 1]
        ss = state[p - w]
        oe = se & 1
        on = sn & 1
        ow = sw & 1
        os_ = ss & 1
        m = (((se | (se >> 1)) & 1) | (((sn | (sn >> 1)) & 1) << 1) | (((sw | (sw >> 1)) & 1) << 2)
             | (((ss | (ss >> 1)) & 1) << 3))
        s4 = state[p + w + 1]
        s5 = state[p + w - 1]
        s6 = state[p - w - 1]
        s7 = state[p - w + 1]
        m |= ((s4 | (s4 >> 1) | oe | on) & 1) << 4
        m |= ((s5 | (s5 >> 1) | ow | on) & 1) << 5
        m |= ((s6 | (s6 >> 1) | ow | os_) & 1) << 6
        m |= ((s7 | (s7 >> 1) | oe | os_) & 1) << 7
        m = (~m) & 255
        while m != 0:
            k = low[m]
            m &= m - 1
            q = p + offs[k]
            if k >= 4:
                ng = gn + sqrt2
            else:
                ng = gn + 1.0
            fresh = (state[q] & 4) == 0
            if not fresh:
                if not ng < g[q]:
                    continue
            g[q] = ng
            state[q] = np.uint8(4 | (k << 3))
            ddx = abs(c + dcs[k] - gc)
            ddy = abs(r + drs[k] - gr)
            h = sqrt2 * min(ddx, ddy) + abs(ddx - ddy)
            bits_f[0] = ng + h
            k1 = bits_u[0]
            bits_f[0] = h
            k2 = (bits_u[0] & h_mask) | np.uint64(q)
            if fresh:
                if not has_next:
                    if size == 0 or k1 < heap[0] or (k1 == heap[0] and k2 < heap[1]):
                        has_next = True  # beats the root: hold it instead of pushing
                        nk1 = k1
                        nk2 = k2
                        continue
                elif k1 < nk1 or (k1 == nk1 and k2 < nk2):
                    t1 = nk1  # hold the new one, push the one held so far
                    t2 = nk2
                    nk1 = k1
                    nk2 = k2
                    k1 = t1
                    k2 = t2
                    q = np.int64(k2 & idx_mask)
                i = size
                size += 1
            else:
                i = np.int64(pos[q])  # decrease-key: the key only got smaller
            _sift_up(heap, pos, i, k1, k2, q, idx_mask)
    return False, expansions


@njit
def _astar_packed(occ, start, goal, state, g, pos, heap):
    """The search of ``astar_grid`` for rows, cols <= 4096 on a workspace of n >= (rows+2)*(cols+2)
    cells: ``state`` uint8[n], ``g`` float64[n], ``pos`` int32[n], ``heap`` uint64[2n]; their
    contents on entry do not matter. Returns (path, cost, expansions)."""
    rows, cols = occ.shape
    w = cols + 2
    npad = (rows + 2) * w
    for i in range(w):  # blocked border; this also clears every bit of the last query
        state[i] = 1
        state[npad - w + i] = 1
    for r in range(rows):
        base = (r + 1) * w
        state[base] = 1
        state[base + w - 1] = 1
        for c in range(cols):
            state[base + 1 + c] = 1 if occ[r, c] != 0 else 0
    sqrt2 = math.sqrt(2.0)
    idx_mask = np.uint64((1 << 25) - 1)
    bits_f = np.empty(1, np.float64)
    bits_u = bits_f.view(np.uint64)
    gr = goal // cols
    gc = goal % cols
    sr = start // cols
    sc = start % cols
    ps = (sr + 1) * w + sc + 1
    pgoal = (gr + 1) * w + gc + 1
    g[ps] = 0.0
    state[ps] |= 4
    dx = abs(sc - gc)
    dy = abs(sr - gr)
    h0 = sqrt2 * min(dx, dy) + abs(dx - dy)
    bits_f[0] = h0
    heap[0] = bits_u[0]
    heap[1] = (bits_u[0] & ~idx_mask) | np.uint64(ps)
    pos[ps] = 0
    found, expansions = _search(state, g, pos, heap, w, gr + 1, gc + 1, pgoal)
    if not found:
        return np.empty(0, np.int64), np.inf, expansions
    offs = (1, w, -1, -w, w + 1, w - 1, -w - 1, -w + 1)
    count = 1
    v = pgoal
    while v != ps:
        v -= offs[state[v] >> 3]
        count += 1
    path = np.empty(count, np.int64)
    v = pgoal
    for i in range(count - 1, -1, -1):
        path[i] = (v // w - 1) * cols + (v % w - 1)
        if i > 0:
            v -= offs[state[v] >> 3]
    return path, g[pgoal], expansions


@njit
def _less(fa, ha, na, fb, hb, nb):
    if fa != fb:
        return fa < fb
    if ha != hb:
        return ha < hb
    return na < nb


@njit
def _astar_general(occ, start, goal):
    """The same search for any map size: (f, h, node) in three heap arrays, fresh arrays per call."""
    rows, cols = occ.shape
    n = rows * cols
    sqrt2 = math.sqrt(2.0)
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.uint8)
    cap = 1024
    hf = np.empty(cap)
    hh = np.empty(cap)
    hn = np.empty(cap, np.int64)
    size = 0
    gr = goal // cols
    gc = goal % cols
    # neighbour order: E, N, W, S, NE, NW, SW, SE
    drs = np.array([0, 1, 0, -1, 1, 1, -1, -1])
    dcs = np.array([1, 0, -1, 0, 1, -1, -1, 1])

    g[start] = 0.0
    sr = start // cols
    sc = start % cols
    dx = abs(sc - gc)
    dy = abs(sr - gr)
    h0 = sqrt2 * min(dx, dy) + abs(dx - dy)
    hf[0] = h0
    hh[0] = h0
    hn[0] = start
    size = 1
    expansions = 0
    found = False
    while size > 0:
        # pop
        node = hn[0]
        size -= 1
        if size > 0:
            lf = hf[size]
            lh = hh[size]
            ln = hn[size]
            i = 0
            while True:
                left = 2 * i + 1
                if left >= size:
                    break
                best = left
                right = left + 1
                if right < size and _less(hf[right], hh[right], hn[right], hf[left], hh[left], hn[left]):
                    best = right
                if _less(hf[best], hh[best], hn[best], lf, lh, ln):
                    hf[i] = hf[best]
                    hh[i] = hh[best]
                    hn[i] = hn[best]
                    i = best
                else:
                    break
            hf[i] = lf
            hh[i] = lh
            hn[i] = ln
        if closed[node]:
            continue
        closed[node] = 1
        expansions += 1
        if node == goal:
            found = True
            break
        r = node // cols
        c = node % cols
        gn = g[node]
        for k in range(8):
            nr = r + drs[k]
            nc = c + dcs[k]
            if nr < 0 or nr >= rows or nc < 0 or nc >= cols:
                continue
            if occ[nr, nc] != 0:
                continue
            if k >= 4:
                if occ[r, nc] != 0 or occ[nr, c] != 0:
                    continue  # no corner cutting
                step = sqrt2
            else:
                step = 1.0
            nb = nr * cols + nc
            if closed[nb]:
                continue
            ng = gn + step
            if ng < g[nb]:
                g[nb] = ng
                parent[nb] = node
                ddx = abs(nc - gc)
                ddy = abs(nr - gr)
                h = sqrt2 * min(ddx, ddy) + abs(ddx - ddy)
                f = ng + h
                if size == cap:
                    cap *= 2
                    nf = np.empty(cap)
                    nh = np.empty(cap)
                    nn = np.empty(cap, np.int64)
                    nf[:size] = hf[:size]
                    nh[:size] = hh[:size]
                    nn[:size] = hn[:size]
                    hf = nf
                    hh = nh
                    hn = nn
                # push (sift up)
                i = size
                size += 1
                while i > 0:
                    p = (i - 1) // 2
                    if _less(f, h, nb, hf[p], hh[p], hn[p]):
                        hf[i] = hf[p]
                        hh[i] = hh[p]
                        hn[i] = hn[p]
                        i = p
                    else:
                        break
                hf[i] = f
                hh[i] = h
                hn[i] = nb
    if not found:
        return np.empty(0, np.int64), np.inf, expansions
    count = 1
    v = goal
    while v != start:
        v = parent[v]
        count += 1
    path = np.empty(count, np.int64)
    v = goal
    for i in range(count - 1, -1, -1):
        path[i] = v
        if i > 0:
            v = parent[v]
    return path, g[goal], expansions


class _Workspace:
    """Work arrays of ``_astar_packed`` for up to ``size`` padded cells (np.empty: pages are only
    committed where a search writes)."""

    def __init__(self, size: int):
        self.size = size
        self.state = np.empty(size, np.uint8)
        self.g = np.empty(size, np.float64)
        self.pos = np.empty(size, np.int32)
        self.heap = np.empty(2 * size, np.uint64)


_local = threading.local()  # one workspace per thread (the kernels release the GIL)


def _workspace(npad: int) -> _Workspace:
    ws = getattr(_local, "ws", None)
    # reuse one that is big enough but at most 4x too big, so a huge map once does not pin its
    # memory for every later small one
    if ws is None or not (npad <= ws.size <= max(4 * npad, 1 << 16)):
        ws = _Workspace(max(npad, 1 << 14))
        _local.ws = ws
    return ws


def astar_grid(occ, start, goal, packed=None):
    """A* from cell index ``start`` to ``goal`` (index = row*cols + col) on uint8 ``occ``.

    Returns (path, cost, expansions): ``path`` the cell indices Start..Target (empty when the
    goal is unreachable), ``cost`` in cells, ``expansions`` the number of nodes closed.
    ``packed`` (for tests) picks the kernel: True = ``_astar_packed``, False = ``_astar_general``;
    None = packed whenever rows, cols <= 4096. Both give identical results.
    """
    occ = np.asarray(occ)
    if occ.ndim != 2 or occ.size == 0:
        raise ValueError(f"occ must be a non-empty 2-D array, got shape {occ.shape}")
    rows, cols = occ.shape
    start = int(start)
    goal = int(goal)
    if not (0 <= start < occ.size and 0 <= goal < occ.size):
        raise ValueError(f"start {start} or goal {goal} is outside the {rows}x{cols} grid")
    fits = rows <= MAX_PACKED_SIDE and cols <= MAX_PACKED_SIDE
    if packed is None:
        packed = fits
    elif packed and not fits:
        raise ValueError(f"the packed kernel needs rows, cols <= {MAX_PACKED_SIDE}, got {rows}x{cols}")
    if packed:
        ws = _workspace((rows + 2) * (cols + 2))
        path, cost, exp = _astar_packed(occ, start, goal, ws.state, ws.g, ws.pos, ws.heap)
    else:
        path, cost, exp = _astar_general(occ, start, goal)
    return path, float(cost), int(exp)
