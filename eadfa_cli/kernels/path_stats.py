"""The global path's shape statistics as one kernel (``global_planner.path_stats``): its turning
and an upper bound of its clearance from the clearance field (``clearance.field_upper``). Its
own warm-up unit: it shares no helper with the path stages. Conventions as in ``geometry.py``."""

import math

from ._jit import njit
from .clearance import field_upper


@njit
def path_shape(pts, field, res, ox, oy):
    """(turning, cap) for ``global_planner.path_stats``: the summed absolute heading change (rad)
    between consecutive non-zero segments, and the least ``field[cell] + |p - centre|`` over the
    points inside the grid (an upper bound of the path's clearance; inf if none). The same
    arithmetic, in the same order, as the Python loops it replaces."""
    n = pts.shape[0]
    turning = 0.0
    prev_heading = 0.0
    have_heading = False
    for k in range(n - 1):
        dx = pts[k + 1, 0] - pts[k, 0]
        dy = pts[k + 1, 1] - pts[k, 1]
        if dx != 0.0 or dy != 0.0:
            heading = math.atan2(dy, dx)
            if have_heading:
                turning += abs((heading - prev_heading + math.pi) % (2 * math.pi) - math.pi)
            prev_heading = heading
            have_heading = True
    cap = math.inf
    for k in range(n):
        bound = field_upper(field, res, ox, oy, pts[k, 0], pts[k, 1])  # inf off the grid
        cap = bound if bound < cap else cap
    return turning, cap
