"""The clearance field (SPEC §1) as an exact separable distance transform.

The distance from a cell centre to a blocked *square* separates per axis: ``max(|d| - 1/2, 0)``
cells along each, d the offset in cells. In half-cells that is ``a(d) = max(2|d| - 1, 0)``, an
integer, so the squared distance ``a(dr)^2 + a(dc)^2`` is an exact integer too:

1. per column, the offset to the nearest blocked cell of that column (two sweeps);
2. per row, the lower envelope of parabolas (Felzenszwalb & Huttenlocher 2012) over half-cell
   positions. A square at column c' spans positions 2c' - 1 .. 2c' + 1, and
   ``min(|2c - p| : p in that span) = a(c - c')``, so each square puts its column value at its
   edges (odd positions, shared by neighbours: the smaller wins) and its centre (even). Queries
   are at the even positions 2c.

Values are integers below 2^53, so float intersections of the envelope are exact enough to keep
it exact: equal rationals round alike, and distinct ones with these small denominators differ by
far more than the rounding. The result is ``sqrt(k) * (res / 2)``: what an exact Euclidean
transform on the doubled grid gives (scipy's, checked in tests/test_geometry.py).
"""

import math

import numpy as np

from ._jit import njit


@njit
def square_distance_sq(blocked):
    """Squared distances in half-cells (int64) from every cell centre to the nearest cell with
    ``blocked != 0``. Every column must hold a blocked cell (pad the map with a blocked frame)."""
    rows, cols = blocked.shape
    big = 4 * (rows + cols) + 8
    a = np.empty((rows, cols), np.int64)  # a(offset to the column's nearest blocked cell)
    last = np.full(cols, -1, np.int64)
    for r in range(rows):  # row by row, all columns at once: contiguous reads
        for c in range(cols):
            if blocked[r, c] != 0:
                last[c] = r
            a[r, c] = r - last[c] if last[c] >= 0 else big
    last[:] = -1
    for r in range(rows - 1, -1, -1):
        for c in range(cols):
            if blocked[r, c] != 0:
                last[c] = r
            if last[c] >= 0 and last[c] - r < a[r, c]:
                a[r, c] = last[c] - r
            a[r, c] = max(2 * a[r, c] - 1, 0)  # final for row r: in half-cells
    n = 2 * cols + 1  # positions -1 .. 2 cols - 1, stored at index position + 1
    f = np.empty(n, np.float64)
    v = np.empty(n, np.int64)
    z = np.empty(n + 1, np.float64)
    out = np.empty((rows, cols), np.int64)
    for r in range(rows):
        for c in range(cols):
            s = float(a[r, c] * a[r, c])
            f[2 * c + 1] = s  # the square's centre
            if c == 0 or s < f[2 * c]:
                f[2 * c] = s  # its left edge, shared with the square before
            f[2 * c + 2] = s  # its right edge (the next square may lower it)
        k = 0
        v[0] = 0
        z[0] = -math.inf
        z[1] = math.inf
        for q in range(1, n):
            p = v[k]
            x = ((f[q] + q * q) - (f[p] + p * p)) / (2.0 * (q - p))
            while x <= z[k]:  # z[0] = -inf stops it
                k -= 1
                p = v[k]
                x = ((f[q] + q * q) - (f[p] + p * p)) / (2.0 * (q - p))
            k += 1
            v[k] = q
            z[k] = x
            z[k + 1] = math.inf
        k = 0
        for c in range(cols):
            q = 2 * c + 1
            while z[k + 1] < q:
                k += 1
            p = v[k]
            out[r, c] = (q - p) * (q - p) + int(f[p])
    return out
