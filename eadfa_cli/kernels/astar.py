"""8-neighbour A* on a grid (SPEC §2): octile heuristic, no corner cutting, deterministic ties.

The open list is a binary heap kept in three arrays (f, h, node); ties go to the smaller h
(deeper node), then the smaller node index. Costs are in cells (1 and sqrt 2); the caller
multiplies by the resolution.
"""

import math

import numpy as np

from ._jit import njit


@njit
def _less(fa, ha, na, fb, hb, nb):
    if fa != fb:
        return fa < fb
    if ha != hb:
        return ha < hb
    return na < nb


@njit
def astar_grid(occ, start, goal):
    """A* from cell index ``start`` to ``goal`` (index = row*cols + col) on uint8 ``occ``.

    Returns (path, cost, expansions): ``path`` the cell indices Start..Target (empty when the
    goal is unreachable), ``cost`` in cells, ``expansions`` the number of nodes closed.
    """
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
