"""Plain-Python twins of the numba kernels, written for clarity, not speed."""

from __future__ import annotations

import heapq
import math

SQRT2 = math.sqrt(2.0)
# same neighbour order as the kernel: E, N, W, S, NE, NW, SW, SE
MOVES = [(0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, -1), (-1, 1)]


def neighbours(occ, r, c):
    rows, cols = len(occ), len(occ[0])
    for k, (dr, dc) in enumerate(MOVES):
        nr, nc = r + dr, c + dc
        if not (0 <= nr < rows and 0 <= nc < cols) or occ[nr][nc]:
            continue
        if k >= 4 and (occ[r][nc] or occ[nr][c]):
            continue  # no corner cutting
        yield nr, nc, (SQRT2 if k >= 4 else 1.0)


def octile(r, c, gr, gc):
    dx, dy = abs(c - gc), abs(r - gr)
    return SQRT2 * min(dx, dy) + abs(dx - dy)


def astar(occ, start, goal, cost=None):
    """(path cells as (row, col), cost, expansions); ties: smaller f, smaller h, smaller index.
    ``cost[r][c]`` (optional): a move into (r, c) costs its length * (1 + cost[r][c])."""
    cols = len(occ[0])
    sr, sc = start
    gr, gc = goal
    g = {start: 0.0}
    parent = {}
    closed = set()
    h0 = octile(sr, sc, gr, gc)
    heap = [(h0, h0, sr * cols + sc)]
    expansions = 0
    while heap:
        _f, _h, idx = heapq.heappop(heap)
        node = divmod(idx, cols)
        if node in closed:
            continue
        closed.add(node)
        expansions += 1
        if node == goal:
            path = [node]
            while path[-1] != start:
                path.append(parent[path[-1]])
            return path[::-1], g[goal], expansions
        r, c = node
        for nr, nc, step in neighbours(occ, r, c):
            nb = (nr, nc)
            if nb in closed:
                continue
            if cost is not None:
                step *= 1.0 + cost[nr][nc]
            ng = g[node] + step
            if ng < g.get(nb, math.inf):
                g[nb] = ng
                parent[nb] = node
                h = octile(nr, nc, gr, gc)
                heapq.heappush(heap, (ng + h, h, nr * cols + nc))
    return [], math.inf, expansions


def dijkstra_cost(occ, start, goal):
    """Optimal 8-neighbour cost without corner cutting (no heuristic), inf if unreachable."""
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, node = heapq.heappop(heap)
        if node == goal:
            return d
        if d > dist.get(node, math.inf):
            continue
        for nr, nc, step in neighbours(occ, *node):
            nd = d + step
            if nd < dist.get((nr, nc), math.inf):
                dist[(nr, nc)] = nd
                heapq.heappush(heap, (nd, (nr, nc)))
    return math.inf


# --- geometry -----------------------------------------------------------------------------


def point_box(px, py, x0, y0, x1, y1):
    dx = max(x0 - px, 0.0, px - x1)
    dy = max(y0 - py, 0.0, py - y1)
    return math.hypot(dx, dy)


def segment_box(ax, ay, bx, by, x0, y0, x1, y1, samples=0):
    """Distance from a segment to a box by ternary-free exact reasoning: the distance from a
    point moving along a segment to a convex set is convex in t, so golden-section search
    finds its minimum; plenty for a reference."""
    def f(t):
        return point_box(ax + t * (bx - ax), ay + t * (by - ay), x0, y0, x1, y1)

    lo, hi = 0.0, 1.0
    for _ in range(90):  # the interval shrinks by 2/3 each time: below 1e-15 of the segment
        m1 = lo + (hi - lo) / 3
        m2 = hi - (hi - lo) / 3
        if f(m1) <= f(m2):
            hi = m2
        else:
            lo = m1
    return min(f(0.0), f(1.0), f((lo + hi) / 2))


def segment_clearance(occ, res, ox, oy, a, b):
    """Minimum distance from segment a-b to every occupied square and to the map border."""
    rows, cols = len(occ), len(occ[0])
    best = math.inf
    for p in (a, b):
        best = min(best, max(0.0, min(p[0] - ox, ox + cols * res - p[0], p[1] - oy, oy + rows * res - p[1])))
    sx0, sx1 = min(a[0], b[0]), max(a[0], b[0])  # the segment's bounding box
    sy0, sy1 = min(a[1], b[1]), max(a[1], b[1])
    for r in range(rows):
        for c in range(cols):
            if occ[r][c]:
                x0, y0, x1, y1 = ox + c * res, oy + r * res, ox + (c + 1) * res, oy + (r + 1) * res
                # the segment lies in its bounding box, so it is no closer to the square than the
                # box is: a square that far cannot lower the best found
                gap = math.hypot(max(x0 - sx1, 0.0, sx0 - x1), max(y0 - sy1, 0.0, sy0 - y1))
                if gap < best:
                    best = min(best, segment_box(a[0], a[1], b[0], b[1], x0, y0, x1, y1))
    return best


def clearance_field(occ, res):
    """Distance from each cell centre to the nearest occupied square or the border."""
    rows, cols = len(occ), len(occ[0])
    out = [[0.0] * cols for _ in range(rows)]
    for r in range(rows):
        for c in range(cols):
            px, py = (c + 0.5) * res, (r + 0.5) * res
            best = min(px, cols * res - px, py, rows * res - py)
            for rr in range(rows):
                for cc in range(cols):
                    if occ[rr][cc]:
                        best = min(best, point_box(px, py, cc * res, rr * res, (cc + 1) * res, (rr + 1) * res))
            out[r][c] = best
    return out
