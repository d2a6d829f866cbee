"""The clearance field (SPEC §1) as an exact separable distance transform.

The distance from a cell centre to a blocked *square* separates per axis: ``max(|d| - 1/2, 0)``
cells along each, d the offset in cells, which is an integer in half-cells. So the squared
distance in half-cells is an exact integer, computed per column (two sweeps) and then per row as
the lower envelope of parabolas (Felzenszwalb & Huttenlocher 2012) over half-cell positions. The
result, ``sqrt(k) * (res / 2)``, equals scipy's exact Euclidean transform on the doubled grid
(checked in tests/test_geometry.py). Why the float arithmetic keeps it exact:
docs/design/global-path-kernels.md.
"""

import math

import numpy as np

from ._jit import njit


@njit
def square_distance_sq(blocked):
    """Squared distances in half-cells (int64) from every cell centre to the nearest cell with
    ``blocked != 0``. Every column must hold a blocked cell (pad the map with a blocked frame)."""
    rows, cols = blocked.shape
    far = 4 * (rows + cols) + 8
    # offset (in rows) to the column's nearest blocked cell, then a(offset) = max(2|offset| - 1, 0)
    column_dist = np.empty((rows, cols), np.int64)
    last_blocked = np.empty(cols, np.int64)  # filled by loops: np.full and a slice cost compile time
    for c in range(cols):
        last_blocked[c] = -1
    for r in range(rows):  # row by row, all columns at once: contiguous reads
        for c in range(cols):
            if blocked[r, c] != 0:
                last_blocked[c] = r
            column_dist[r, c] = r - last_blocked[c] if last_blocked[c] >= 0 else far
    for c in range(cols):
        last_blocked[c] = -1
    for r in range(rows - 1, -1, -1):
        for c in range(cols):
            if blocked[r, c] != 0:
                last_blocked[c] = r
            if last_blocked[c] >= 0 and last_blocked[c] - r < column_dist[r, c]:
                column_dist[r, c] = last_blocked[c] - r
            half = 2 * column_dist[r, c] - 1  # final for row r: in half-cells, at least 0
            column_dist[r, c] = half if half > 0 else 0
    n_pos = 2 * cols + 1  # positions -1 .. 2 cols - 1, stored at index position + 1
    height = np.empty(n_pos, np.float64)  # the parabolas' heights (squared half-cells) by position
    apex = np.empty(n_pos, np.int64)  # the lower envelope: its parabolas' positions, left to right
    bound = np.empty(n_pos + 1, np.float64)  # where each of them starts to be the lowest
    out = np.empty((rows, cols), np.int64)
    for r in range(rows):
        for c in range(cols):
            sq = float(column_dist[r, c] * column_dist[r, c])
            height[2 * c + 1] = sq  # the square's centre
            if c == 0 or sq < height[2 * c]:
                height[2 * c] = sq  # its left edge, shared with the square before
            height[2 * c + 2] = sq  # its right edge (the next square may lower it)
        piece = 0
        apex[0] = 0
        bound[0] = -math.inf
        bound[1] = math.inf
        for pos in range(1, n_pos):
            apex_pos = apex[piece]
            # where the parabola at pos crosses the envelope's last one
            cross = (((height[pos] + pos * pos) - (height[apex_pos] + apex_pos * apex_pos))
                     / (2.0 * (pos - apex_pos)))
            while cross <= bound[piece]:  # bound[0] = -inf stops it
                piece -= 1
                apex_pos = apex[piece]
                cross = (((height[pos] + pos * pos) - (height[apex_pos] + apex_pos * apex_pos))
                         / (2.0 * (pos - apex_pos)))
            piece += 1
            apex[piece] = pos
            bound[piece] = cross
            bound[piece + 1] = math.inf
        piece = 0
        for c in range(cols):
            pos = 2 * c + 1
            while bound[piece + 1] < pos:
                piece += 1
            apex_pos = apex[piece]
            out[r, c] = (pos - apex_pos) * (pos - apex_pos) + int(height[apex_pos])
    return out
