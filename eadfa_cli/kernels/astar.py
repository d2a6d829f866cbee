"""8-neighbour A* on a grid (SPEC §2): octile heuristic, no corner cutting, deterministic ties.

Ties: the open list yields the smallest (f, h, node index), compared as float64 (smaller h = the
deeper node), exactly like the plain-Python twin ``tests/reference.py``. Costs are in cells
(1 and sqrt 2); the caller multiplies by the resolution. With a traversal cost per cell
(``cost``, >= 0; an empty array: none) a move into cell n costs its length * (1 + cost[n]), so the
octile heuristic stays admissible and consistent.

``astar_grid`` (plain Python) picks the kernel and lends it a per-thread workspace kept between
queries (``_workspace``); its results depend on the arguments only. ``_astar_packed`` (rows, cols
<= 4096) packs each heap key into two uint64 words, decreases keys in place in a 4-ary heap, holds
a child that beats the root aside instead of pushing it, and keeps the parents as move directions
in a padded state array; none of this can change the expansion order, the parents, the costs or
the count (the argument: docs/design/global-path-kernels.md). Larger maps use ``_astar_general``:
the twin's search with (f, h, index) in three heap arrays.
"""

import math
import threading

import numpy as np

from ._jit import inner, njit

MAX_PACKED_SIDE = 4096


@inner
def _sift_up(heap, pos, slot, k1, k2, cell, idx_mask):
    """Put key (k1, k2) of padded cell ``cell`` at ``slot`` of the 4-ary heap and sift it up: a
    parent with a larger key moves down. ``pos`` follows every entry moved."""
    while slot > 0:
        parent = (slot - 1) >> 2
        parent_k1 = heap[2 * parent]
        parent_k2 = heap[2 * parent + 1]
        if k1 < parent_k1 or (k1 == parent_k1 and k2 < parent_k2):
            heap[2 * slot] = parent_k1
            heap[2 * slot + 1] = parent_k2
            pos[np.int64(parent_k2 & idx_mask)] = slot
            slot = parent
        else:
            break
    heap[2 * slot] = k1
    heap[2 * slot + 1] = k2
    pos[cell] = slot


@inner
def _search(state, g, pos, heap, bits_f, bits_u, lowest_bit, width, goal_row, goal_col, goal_cell, cost):
    """The main loop of ``_astar_packed`` on its padded workspace (start already in heap[0:2]);
    ``width`` is the padded row length, ``goal_row``, ``goal_col`` the goal's padded row and column,
    ``goal_cell`` its padded index, ``cost`` the cells' traversal costs (unpadded, row-major; empty:
    none); ``bits_f``, ``bits_u``, ``lowest_bit`` as in ``_astar_packed``. Returns (found,
    expansions)."""
    has_cost = cost.shape[0] > 0
    cols = width - 2
    sqrt2 = math.sqrt(2.0)
    idx_mask = np.uint64((1 << 25) - 1)
    h_mask = ~idx_mask
    # moves E, N, W, S, NE, NW, SW, SE (row 0 at the bottom) as padded offsets
    move_offsets = (1, width, -1, -width, width + 1, width - 1, -width - 1, -width + 1)
    move_dr = (0, 1, 0, -1, 1, 1, -1, -1)
    move_dc = (1, 0, -1, 0, 1, -1, -1, 1)
    size = 1
    expansions = 0
    holding = False
    held_k1 = np.uint64(0)
    held_k2 = np.uint64(0)
    while True:
        # pop the minimum of the held entry and the 4-ary heap
        take_held = False
        if holding:
            holding = False
            if size > 0 and (heap[0] < held_k1 or (heap[0] == held_k1 and heap[1] < held_k2)):
                # the root wins: push the held entry
                _sift_up(heap, pos, size, held_k1, held_k2, np.int64(held_k2 & idx_mask), idx_mask)
                size += 1
            else:
                take_held = True
        if take_held:
            cell = np.int64(held_k2 & idx_mask)
        else:
            if size == 0:
                break
            cell = np.int64(heap[1] & idx_mask)
            size -= 1
            if size > 0:  # sift the last entry down from the root
                last_k1 = heap[2 * size]
                last_k2 = heap[2 * size + 1]
                slot = 0
                while True:
                    child0 = 4 * slot + 1
                    if child0 + 3 < size:  # four children: branch-free minimum
                        # their keys a, b, e, d (word 1, word 2); x = the smaller of a, b, y of e, d
                        a1 = heap[2 * child0]
                        a2 = heap[2 * child0 + 1]
                        b1 = heap[2 * child0 + 2]
                        b2 = heap[2 * child0 + 3]
                        e1 = heap[2 * child0 + 4]
                        e2 = heap[2 * child0 + 5]
                        d1 = heap[2 * child0 + 6]
                        d2 = heap[2 * child0 + 7]
                        b_wins = (b1 < a1) | ((b1 == a1) & (b2 < a2))
                        d_wins = (d1 < e1) | ((d1 == e1) & (d2 < e2))
                        x1 = b1 if b_wins else a1
                        x2 = b2 if b_wins else a2
                        x_slot = child0 + 1 if b_wins else child0
                        y1 = d1 if d_wins else e1
                        y2 = d2 if d_wins else e2
                        y_slot = child0 + 3 if d_wins else child0 + 2
                        y_wins = (y1 < x1) | ((y1 == x1) & (y2 < x2))
                        best_k1 = y1 if y_wins else x1
                        best_k2 = y2 if y_wins else x2
                        best_slot = y_slot if y_wins else x_slot
                    elif child0 < size:
                        best_slot = child0
                        best_k1 = heap[2 * child0]
                        best_k2 = heap[2 * child0 + 1]
                        for j in range(child0 + 1, size):
                            j_k1 = heap[2 * j]
                            j_k2 = heap[2 * j + 1]
                            if j_k1 < best_k1 or (j_k1 == best_k1 and j_k2 < best_k2):
                                best_slot = j
                                best_k1 = j_k1
                                best_k2 = j_k2
                    else:
                        break
                    if best_k1 < last_k1 or (best_k1 == last_k1 and best_k2 < last_k2):
                        heap[2 * slot] = best_k1
                        heap[2 * slot + 1] = best_k2
                        pos[np.int64(best_k2 & idx_mask)] = slot
                        slot = best_slot
                    else:
                        break
                heap[2 * slot] = last_k1
                heap[2 * slot + 1] = last_k2
                pos[np.int64(last_k2 & idx_mask)] = slot
        state[cell] |= 2
        expansions += 1
        if cell == goal_cell:
            return True, expansions
        row = cell // width
        col = cell - row * width
        g_cell = g[cell]
        # bit k set: move k not allowed (target blocked or closed, or a corner cut); inverted below
        state_e = state[cell + 1]
        state_n = state[cell + width]
        state_w = state[cell - 1]
        state_s = state[cell - width]
        occ_e = state_e & 1
        occ_n = state_n & 1
        occ_w = state_w & 1
        occ_s = state_s & 1
        allowed = (((state_e | (state_e >> 1)) & 1) | (((state_n | (state_n >> 1)) & 1) << 1)
                   | (((state_w | (state_w >> 1)) & 1) << 2) | (((state_s | (state_s >> 1)) & 1) << 3))
        state_ne = state[cell + width + 1]
        state_nw = state[cell + width - 1]
        state_sw = state[cell - width - 1]
        state_se = state[cell - width + 1]
        allowed |= ((state_ne | (state_ne >> 1) | occ_e | occ_n) & 1) << 4
        allowed |= ((state_nw | (state_nw >> 1) | occ_w | occ_n) & 1) << 5
        allowed |= ((state_sw | (state_sw >> 1) | occ_w | occ_s) & 1) << 6
        allowed |= ((state_se | (state_se >> 1) | occ_e | occ_s) & 1) << 7
        allowed = (~allowed) & 255
        while allowed != 0:
            move = lowest_bit[allowed]
            allowed &= allowed - 1
            neighbour = cell + move_offsets[move]
            step = sqrt2 if move >= 4 else 1.0
            if has_cost:
                step *= 1.0 + cost[(row - 1 + move_dr[move]) * cols + col - 1 + move_dc[move]]
            g_new = g_cell + step
            fresh = (state[neighbour] & 4) == 0
            if not fresh:
                if not g_new < g[neighbour]:
                    continue
            g[neighbour] = g_new
            state[neighbour] = np.uint8(4 | (move << 3))
            dx_goal = abs(col + move_dc[move] - goal_col)
            dy_goal = abs(row + move_dr[move] - goal_row)
            h = sqrt2 * (dy_goal if dy_goal < dx_goal else dx_goal) + abs(dx_goal - dy_goal)  # octile
            bits_f[0] = g_new + h
            k1 = bits_u[0]
            bits_f[0] = h
            k2 = (bits_u[0] & h_mask) | np.uint64(neighbour)
            if fresh:
                if not holding:
                    if size == 0 or k1 < heap[0] or (k1 == heap[0] and k2 < heap[1]):
                        holding = True  # beats the root: hold it instead of pushing
                        held_k1 = k1
                        held_k2 = k2
                        continue
                elif k1 < held_k1 or (k1 == held_k1 and k2 < held_k2):
                    swap_k1 = held_k1  # hold the new one, push the one held so far
                    swap_k2 = held_k2
                    held_k1 = k1
                    held_k2 = k2
                    k1 = swap_k1
                    k2 = swap_k2
                    neighbour = np.int64(k2 & idx_mask)  # the cell pushed is the one held before
                slot = size
                size += 1
            else:
                slot = np.int64(pos[neighbour])  # decrease-key: the key only got smaller
            _sift_up(heap, pos, slot, k1, k2, neighbour, idx_mask)
    return False, expansions


@njit
def _astar_packed(occ, start, goal, state, g, pos, heap, bits_f, bits_u, lowest_bit, cost):
    """The search of ``astar_grid`` for rows, cols <= 4096 on a workspace of n >= (rows+2)*(cols+2)
    cells: ``state`` uint8[n], ``g`` float64[n], ``pos`` int32[n], ``heap`` uint64[2n]; their
    contents on entry do not matter. ``bits_f`` float64[1] and ``bits_u`` uint64[1] are views of
    the same 8 bytes (a float's bit pattern: write bits_f[0], read bits_u[0]); ``lowest_bit``
    int64[256] the index of each byte's lowest set bit (``_lowest_bit``). The workspace holds all
    three: made here, the view alone cost 0.2 s of every cold start. Returns (path, cost,
    expansions).

    The grid is copied into ``state`` with a blocked border, so neighbours need no bounds checks.
    ``state`` bits: 1 occupied, 2 closed, 4 discovered (g valid), bits 3-5 the direction of the
    parent move. Heap entries are (k1, k2): k1 the bit pattern of f, k2 the top 39 bits of h's
    bit pattern above the padded cell index (25 bits)."""
    rows, cols = occ.shape
    width = cols + 2
    n_padded = (rows + 2) * width
    for i in range(width):  # blocked border; this also clears every bit of the last query
        state[i] = 1
        state[n_padded - width + i] = 1
    for row in range(rows):
        row_start = (row + 1) * width
        state[row_start] = 1
        state[row_start + width - 1] = 1
        for col in range(cols):
            state[row_start + 1 + col] = 1 if occ[row, col] != 0 else 0
    sqrt2 = math.sqrt(2.0)
    idx_mask = np.uint64((1 << 25) - 1)
    goal_row = goal // cols
    goal_col = goal % cols
    start_row = start // cols
    start_col = start % cols
    start_cell = (start_row + 1) * width + start_col + 1
    goal_cell = (goal_row + 1) * width + goal_col + 1
    g[start_cell] = 0.0
    state[start_cell] |= 4
    dx = abs(start_col - goal_col)
    dy = abs(start_row - goal_row)
    h0 = sqrt2 * (dy if dy < dx else dx) + abs(dx - dy)  # octile: sqrt2 * min(dx, dy) + |dx - dy|
    bits_f[0] = h0
    heap[0] = bits_u[0]
    heap[1] = (bits_u[0] & ~idx_mask) | np.uint64(start_cell)
    pos[start_cell] = 0
    found, expansions = _search(state, g, pos, heap, bits_f, bits_u, lowest_bit, width, goal_row + 1, goal_col + 1,
                                goal_cell, cost)
    if not found:
        return np.empty(0, np.int64), np.inf, expansions
    move_offsets = (1, width, -1, -width, width + 1, width - 1, -width - 1, -width + 1)
    count = 1
    cell = goal_cell
    while cell != start_cell:
        cell -= move_offsets[state[cell] >> 3]
        count += 1
    path = np.empty(count, np.int64)
    cell = goal_cell
    for i in range(count - 1, -1, -1):
        path[i] = (cell // width - 1) * cols + (cell % width - 1)
        if i > 0:
            cell -= move_offsets[state[cell] >> 3]
    return path, g[goal_cell], expansions


@inner
def _less(f_a, h_a, node_a, f_b, h_b, node_b):
    """Entry a before entry b: (f, h, node) compared in that order."""
    if f_a != f_b:
        return f_a < f_b
    if h_a != h_b:
        return h_a < h_b
    return node_a < node_b


@njit
def _astar_general(occ, start, goal, cost):
    """The same search for any map size: (f, h, node) in three heap arrays, fresh arrays per call."""
    has_cost = cost.shape[0] > 0
    rows, cols = occ.shape
    n_cells = rows * cols
    sqrt2 = math.sqrt(2.0)
    g = np.full(n_cells, np.inf)
    parent = np.full(n_cells, -1, np.int64)
    closed = np.zeros(n_cells, np.uint8)
    capacity = 1024
    heap_f = np.empty(capacity)
    heap_h = np.empty(capacity)
    heap_node = np.empty(capacity, np.int64)
    size = 0
    goal_row = goal // cols
    goal_col = goal % cols
    # neighbour order: E, N, W, S, NE, NW, SW, SE
    move_dr = np.array([0, 1, 0, -1, 1, 1, -1, -1])
    move_dc = np.array([1, 0, -1, 0, 1, -1, -1, 1])

    g[start] = 0.0
    start_row = start // cols
    start_col = start % cols
    dx = abs(start_col - goal_col)
    dy = abs(start_row - goal_row)
    h0 = sqrt2 * (dy if dy < dx else dx) + abs(dx - dy)  # octile: sqrt2 * min(dx, dy) + |dx - dy|
    heap_f[0] = h0
    heap_h[0] = h0
    heap_node[0] = start
    size = 1
    expansions = 0
    found = False
    while size > 0:
        # pop
        node = heap_node[0]
        size -= 1
        if size > 0:
            last_f = heap_f[size]
            last_h = heap_h[size]
            last_node = heap_node[size]
            i = 0
            while True:
                left = 2 * i + 1
                if left >= size:
                    break
                best = left
                right = left + 1
                if right < size and _less(heap_f[right], heap_h[right], heap_node[right],
                                          heap_f[left], heap_h[left], heap_node[left]):
                    best = right
                if _less(heap_f[best], heap_h[best], heap_node[best], last_f, last_h, last_node):
                    heap_f[i] = heap_f[best]
                    heap_h[i] = heap_h[best]
                    heap_node[i] = heap_node[best]
                    i = best
                else:
                    break
            heap_f[i] = last_f
            heap_h[i] = last_h
            heap_node[i] = last_node
        if closed[node]:
            continue
        closed[node] = 1
        expansions += 1
        if node == goal:
            found = True
            break
        row = node // cols
        col = node % cols
        g_node = g[node]
        for move in range(8):
            nb_row = row + move_dr[move]
            nb_col = col + move_dc[move]
            if nb_row < 0 or nb_row >= rows or nb_col < 0 or nb_col >= cols:
                continue
            if occ[nb_row, nb_col] != 0:
                continue
            if move >= 4:
                if occ[row, nb_col] != 0 or occ[nb_row, col] != 0:
                    continue  # no corner cutting
                step = sqrt2
            else:
                step = 1.0
            neighbour = nb_row * cols + nb_col
            if closed[neighbour]:
                continue
            if has_cost:
                step *= 1.0 + cost[neighbour]
            g_new = g_node + step
            if g_new < g[neighbour]:
                g[neighbour] = g_new
                parent[neighbour] = node
                dx_goal = abs(nb_col - goal_col)
                dy_goal = abs(nb_row - goal_row)
                h = sqrt2 * (dy_goal if dy_goal < dx_goal else dx_goal) + abs(dx_goal - dy_goal)  # octile
                f = g_new + h
                if size == capacity:
                    capacity *= 2
                    grown_f = np.empty(capacity)
                    grown_h = np.empty(capacity)
                    grown_node = np.empty(capacity, np.int64)
                    grown_f[:size] = heap_f[:size]
                    grown_h[:size] = heap_h[:size]
                    grown_node[:size] = heap_node[:size]
                    heap_f = grown_f
                    heap_h = grown_h
                    heap_node = grown_node
                # push (sift up)
                i = size
                size += 1
                while i > 0:
                    parent_slot = (i - 1) // 2
                    if _less(f, h, neighbour,
                             heap_f[parent_slot], heap_h[parent_slot], heap_node[parent_slot]):
                        heap_f[i] = heap_f[parent_slot]
                        heap_h[i] = heap_h[parent_slot]
                        heap_node[i] = heap_node[parent_slot]
                        i = parent_slot
                    else:
                        break
                heap_f[i] = f
                heap_h[i] = h
                heap_node[i] = neighbour
    if not found:
        return np.empty(0, np.int64), np.inf, expansions
    count = 1
    cell = goal
    while cell != start:
        cell = parent[cell]
        count += 1
    path = np.empty(count, np.int64)
    cell = goal
    for i in range(count - 1, -1, -1):
        path[i] = cell
        if i > 0:
            cell = parent[cell]
    return path, g[goal], expansions


def _lowest_bit() -> np.ndarray:
    """int64[256]: the index of the lowest set bit of each byte (0 for byte 0, never read)."""
    table = np.zeros(256, np.int64)
    for byte in range(1, 256):
        table[byte] = (byte & -byte).bit_length() - 1
    return table


class _Workspace:
    """Work arrays of ``_astar_packed`` for up to ``size`` padded cells (np.empty: pages are only
    committed where a search writes)."""

    def __init__(self, size: int):
        self.size = size
        self.state = np.empty(size, np.uint8)
        self.g = np.empty(size, np.float64)
        self.pos = np.empty(size, np.int32)
        self.heap = np.empty(2 * size, np.uint64)
        self.bits_f = np.empty(1, np.float64)
        self.bits_u = self.bits_f.view(np.uint64)
        self.lowest_bit = _lowest_bit()


_local = threading.local()  # one workspace per thread (the kernels release the GIL)


def _workspace(n_padded: int) -> _Workspace:
    workspace = getattr(_local, "workspace", None)
    # reuse one that is big enough but at most 4x too big, so a huge map once does not pin its
    # memory for every later small one
    if workspace is None or not (n_padded <= workspace.size <= max(4 * n_padded, 1 << 16)):
        workspace = _Workspace(max(n_padded, 1 << 14))
        _local.workspace = workspace
    return workspace


def astar_grid(occ, start, goal, packed=None, cost=None):
    """A* from cell index ``start`` to ``goal`` (index = row*cols + col) on uint8 ``occ``, with
    ``cost`` (float64, one per cell, >= 0; None: none) the cells' traversal costs.

    Returns (path, cost, expansions): ``path`` the cell indices Start..Target (empty when the
    goal is unreachable), ``cost`` in cells (the traversal costs included), ``expansions`` the
    number of nodes closed.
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
    cost = _NO_COST if cost is None else np.ascontiguousarray(cost, dtype=np.float64).reshape(-1)
    if cost.shape[0] not in (0, occ.size):
        raise ValueError(f"cost has {cost.shape[0]} values, the grid {occ.size} cells")
    if packed:
        workspace = _workspace((rows + 2) * (cols + 2))
        path, total, expansions = _astar_packed(occ, start, goal, workspace.state, workspace.g, workspace.pos,
                                                workspace.heap, workspace.bits_f, workspace.bits_u,
                                                workspace.lowest_bit, cost)
    else:
        path, total, expansions = _astar_general(occ, start, goal, cost)
    return path, float(total), int(expansions)


_NO_COST = np.zeros(0)
