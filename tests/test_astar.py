"""The numba A* kernel against its plain-Python twin and a reference Dijkstra."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref
from conftest import random_occ

from eadfa_cli.kernels import stages
from eadfa_cli.kernels._jit import njit
from eadfa_cli.kernels.astar import astar_grid


# the stages' helpers have no Python entry point (it would cost every cold `eadfa plan` its
# compile): a test reaches them through a kernel of its own
@njit
def first_clear_candidate(occ, field, res, ox, oy, px, py, qx, qy, nx, ny, step, d_th, witness):
    return stages._first_clear_candidate(occ, field, res, ox, oy, px, py, qx, qy, nx, ny, step, d_th, witness)


@njit
def near_box(ax, ay, bx, by, c0, r0, c1, r1, res, ox, oy, radius):
    return stages._near_box(ax, ay, bx, by, c0, r0, c1, r1, res, ox, oy, radius)


def free_pair(rng, occ):
    free = np.argwhere(occ == 0)
    a, b = free[rng.choice(len(free), 2, replace=len(free) < 2)]
    return tuple(int(v) for v in a), tuple(int(v) for v in b)


@pytest.mark.parametrize("seed", range(60))
def test_kernel_matches_python_twin_on_random_maps(seed):
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(2, 30)), int(rng.integers(2, 30))
    occ = random_occ(rng, rows, cols, float(rng.uniform(0.0, 0.45)))
    if (occ == 0).sum() < 2:
        occ[0, 0] = occ[-1, -1] = 0
    s, g = free_pair(rng, occ)
    path, cost, exp = astar_grid(occ, s[0] * cols + s[1], g[0] * cols + g[1])
    rpath, rcost, rexp = ref.astar(occ.tolist(), s, g)
    assert [divmod(int(v), cols) for v in path] == rpath  # same path, same tie-breaking
    assert exp == rexp
    if rpath:
        assert cost == pytest.approx(rcost, abs=1e-9)
        assert cost == pytest.approx(ref.dijkstra_cost(occ.tolist(), s, g), abs=1e-9)
    else:
        assert math.isinf(ref.dijkstra_cost(occ.tolist(), s, g))


@pytest.mark.parametrize("seed", range(30))
def test_path_is_connected_free_and_never_cuts_corners(seed):
    rng = np.random.default_rng(1000 + seed)
    occ = random_occ(rng, 25, 25, 0.3)
    s, g = free_pair(rng, occ)
    path, cost, _ = astar_grid(occ, s[0] * 25 + s[1], g[0] * 25 + g[1])
    cells = [divmod(int(v), 25) for v in path]
    total = 0.0
    for (r0, c0), (r1, c1) in zip(cells, cells[1:]):
        assert occ[r1, c1] == 0
        dr, dc = r1 - r0, c1 - c0
        assert max(abs(dr), abs(dc)) == 1
        if dr and dc:
            assert occ[r0, c1] == 0 and occ[r1, c0] == 0, "diagonal step cuts a corner"
        total += math.sqrt(2) if dr and dc else 1.0
    if cells:
        assert cells[0] == s and cells[-1] == g
        assert total == pytest.approx(cost)


def test_corner_cutting_forbidden_and_unreachable():
    # free cells touch only diagonally: without corner cutting they are not connected
    occ = np.array([[0, 1], [1, 0]], np.uint8)
    path, cost, _ = astar_grid(occ, 0, 3)
    assert len(path) == 0 and math.isinf(cost)


def test_deterministic_and_start_equals_goal():
    rng = np.random.default_rng(7)
    occ = random_occ(rng, 40, 40, 0.2)
    occ[0, 0] = occ[39, 39] = 0
    a = astar_grid(occ, 0, 40 * 40 - 1)
    b = astar_grid(occ, 0, 40 * 40 - 1)
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]
    path, cost, _ = astar_grid(occ, 0, 0)
    assert list(path) == [0] and cost == 0.0


# --- the packed kernel, its workspace and the general fallback --------------------------------


@pytest.mark.parametrize("packed", [True, False])
@pytest.mark.parametrize("seed", range(40))
def test_both_kernels_match_python_twin(seed, packed):
    rng = np.random.default_rng(5000 + seed)
    rows, cols = int(rng.integers(1, 45)), int(rng.integers(1, 45))
    occ = random_occ(rng, rows, cols, float(rng.uniform(0.0, 0.45)))
    s, g = int(rng.integers(rows * cols)), int(rng.integers(rows * cols))
    occ.flat[s] = occ.flat[g] = 0
    path, cost, exp = astar_grid(occ, s, g, packed=packed)
    rpath, rcost, rexp = ref.astar(occ.tolist(), divmod(s, cols), divmod(g, cols))
    assert [divmod(int(v), cols) for v in path] == rpath
    assert exp == rexp
    assert cost == rcost or (not rpath and math.isinf(cost))  # bit-identical float64


def rooms_map(n, room, seed):
    """Square rooms behind 1-cell walls with 1-3 cell doors: long ties and many improved cells."""
    rng = np.random.default_rng(seed)
    occ = np.zeros((n, n), np.uint8)
    for w in range(room, n - 1, room + 1):
        occ[w, :] = 1
        occ[:, w] = 1
        for lo in range(0, n, room + 1):
            a = lo + int(rng.integers(0, room - 3))
            occ[w, a:a + int(rng.integers(1, 4))] = 0
            b = lo + int(rng.integers(0, room - 3))
            occ[b:b + int(rng.integers(1, 4)), w] = 0
    return occ


@pytest.mark.parametrize("case", range(6))
def test_packed_kernel_matches_twin_on_larger_maps(case):
    # open, rooms and dense maps of 60-90 cells: heaps of hundreds of entries, decrease-keys,
    # the held entry and equal-f ties all occur
    rng = np.random.default_rng(77 + case)
    n = int(rng.integers(60, 90))
    occ = (rooms_map(n, 9, case) if case % 3 == 0 else
           random_occ(rng, n, n, 0.1 if case % 3 == 1 else 0.3))
    free = np.flatnonzero(occ.ravel() == 0)
    s, g = int(free[0]), int(free[-1])
    path, cost, exp = astar_grid(occ, s, g)
    rpath, rcost, rexp = ref.astar(occ.tolist(), divmod(s, n), divmod(g, n))
    assert [divmod(int(v), n) for v in path] == rpath and exp == rexp
    assert cost == rcost or (not rpath and math.isinf(cost))


def test_workspace_reuse_gives_the_results_of_a_fresh_call():
    from eadfa_cli.kernels import astar as ka

    rng = np.random.default_rng(3)
    problems = []
    for rows, cols in [(30, 30), (7, 50), (30, 30), (120, 3), (1, 1), (30, 30)]:
        occ = random_occ(rng, rows, cols, 0.25)
        s, g = 0, rows * cols - 1
        occ.flat[s] = occ.flat[g] = 0
        problems.append((occ, s, g))
    fresh = []
    for occ, s, g in problems:
        ka._local.workspace = None
        fresh.append(astar_grid(occ, s, g))
    ws = ka._workspace(200 * 200)
    for arr in (ws.state, ws.g, ws.pos, ws.heap.view(np.uint8)):  # garbage must not matter
        arr.view(np.uint8)[:] = rng.integers(0, 256, arr.nbytes, dtype=np.uint8)
    for (occ, s, g), (p0, c0, e0) in zip(problems, fresh):
        p1, c1, e1 = astar_grid(occ, s, g)
        assert np.array_equal(p0, p1) and c0 == c1 and e0 == e1


def test_large_side_uses_the_general_kernel():
    occ = np.zeros((4097, 2), np.uint8)
    occ[1:4096, 1] = 1
    path, cost, exp = astar_grid(occ, 0, 4097 * 2 - 1)  # packed keys need rows, cols <= 4096
    rpath, rcost, rexp = ref.astar(occ.tolist(), (0, 0), (4096, 1))
    assert [divmod(int(v), 2) for v in path] == rpath and cost == rcost and exp == rexp
    with pytest.raises(ValueError, match="4096"):
        astar_grid(occ, 0, 1, packed=True)


def test_bad_arguments_raise_value_error():
    occ = np.zeros((3, 3), np.uint8)
    with pytest.raises(ValueError):
        astar_grid(occ, 0, 9)
    with pytest.raises(ValueError):
        astar_grid(occ, -1, 0)
    with pytest.raises(ValueError):
        astar_grid(np.zeros(4, np.uint8), 0, 1)


def test_truncated_h_keeps_the_order_of_distinct_h():
    # the claim in kernels/astar.py: distinct octile h on maps up to 4096 a side differ by more
    # than the truncation step of the 39 h bits kept in k2
    q = np.arange(1, 4096)
    gap = np.abs(q * math.sqrt(2.0) - np.round(q * math.sqrt(2.0))).min()
    assert gap > 1.48e-4 and 2.0 ** (12 - 27) < gap / 4
    rng = np.random.default_rng(0)
    m = rng.integers(0, 4096, (2, 200_000))
    d = rng.integers(0, 4096, (2, 200_000))
    m[1, :1000], d[1, :1000] = m[0, :1000], d[0, :1000]  # some equal pairs
    h = math.sqrt(2.0) * m + d
    top = h.view(np.uint64) & ~np.uint64((1 << 25) - 1)
    order_h = (h[0] > h[1]).astype(int) - (h[0] < h[1])
    order_top = (top[0] > top[1]).astype(int) - (top[0] < top[1])
    assert np.array_equal(order_h, order_top)


# --- the stage kernels (kernels/stages.py) against the plugins' former Python loops ----------


def py_redundant_deletion(points, ctx):
    if len(points) <= 2:
        return points.copy()
    kept = [points[0]]
    a = points[0]
    for i in range(1, len(points) - 1):
        b, c = points[i], points[i + 1]
        cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        if cross == 0.0 or ctx.segment_clear(a, c):
            continue
        kept.append(b)
        a = b
    kept.append(points[-1])
    return np.array(kept, dtype=np.float64)


def py_relax(points, ctx, forward, step_cells):
    pts = [p.copy() for p in (points if forward else points[::-1])]
    step = step_cells * ctx.grid.res
    i = 1
    while i < len(pts) - 1:
        prev, cur, nxt = pts[i - 1], pts[i], pts[i + 1]
        k = ctx.first_clear_candidate(prev, cur, nxt, step)
        if k == 0:
            del pts[i]
            continue
        if k > 0:
            u = (cur - nxt) / np.hypot(*(cur - nxt))
            pts[i] = nxt + k * step * u
        i += 1
    out = np.array(pts, dtype=np.float64)
    return out if forward else out[::-1].copy()


def stage_world(seed):
    from eadfa_cli.maps import clearance_field
    from eadfa_cli.types import Grid

    rng = np.random.default_rng(9000 + seed)
    rows, cols = int(rng.integers(8, 30)), int(rng.integers(8, 30))
    if seed % 2:
        occ = random_occ(rng, rows, cols, float(rng.uniform(0.05, 0.3)))
    else:  # blocks, like the paper maps
        occ = np.zeros((rows, cols), np.uint8)
        for _ in range(int(rng.integers(1, 6))):
            r0, c0 = int(rng.integers(rows)), int(rng.integers(cols))
            occ[r0:r0 + int(rng.integers(1, 6)), c0:c0 + int(rng.integers(1, 6))] = 1
    res = float(rng.choice([1.0, 0.5, 0.05, 0.3]))
    origin = (0.0, 0.0) if seed % 3 else (float(rng.uniform(-40, 40)), float(rng.uniform(-40, 40)))
    grid = Grid(occ=occ, res=res, origin=origin)
    return rng, grid, clearance_field(grid)


@pytest.mark.parametrize("seed", range(24))
def test_stage_kernels_equal_the_python_loops(seed):
    from eadfa_cli.global_planner import astar_points
    from eadfa_cli.kernels import stages
    from eadfa_cli.plugin_api import OptimiseContext

    rng, grid, field = stage_world(seed)
    free = np.argwhere(grid.occ == 0)
    args = (grid.occ, field, grid.res, grid.origin[0], grid.origin[1])
    checked = 0
    for _ in range(4):
        a, b = free[rng.choice(len(free), 2, replace=False)]
        try:
            pts, _, _ = astar_points(grid, grid.cell_centre(int(a[1]), int(a[0])),
                                     grid.cell_centre(int(b[1]), int(b[0])))
        except Exception:
            continue
        d_th = float(rng.choice([0.5 * grid.res, 0.75, 0.25 * grid.res, rng.uniform(0, grid.res)]))
        ctx = OptimiseContext(grid=grid, field=field, d_th=d_th)
        once = py_redundant_deletion(pts, ctx)
        assert np.array_equal(stages.redundant_deletion(*args, pts, d_th), once)
        for inp in (pts, once):
            for forward in (True, False):
                step = float(rng.choice([0.1, 0.05, 0.5]))
                got = stages.relax(*args, np.ascontiguousarray(inp), step * grid.res, d_th, not forward)
                assert np.array_equal(got, py_relax(inp, ctx, forward, step))
        checked += 1
    assert checked or len(free) < 2


@pytest.mark.parametrize("seed", range(12))
def test_stage_visibility_tests_equal_geometry(seed):
    # kernels/stages.py answers segment_clear / first_clear_candidate itself (witness squares,
    # a narrower exact band): same answers as kernels/geometry.py on random segments
    from eadfa_cli.kernels import geometry, stages

    rng, grid, field = stage_world(100 + seed)
    occ, res, (ox, oy) = grid.occ, grid.res, grid.origin
    rows, cols = occ.shape
    blocked = np.argwhere(occ != 0)
    free = np.argwhere(occ == 0)

    def point():
        u = rng.random()
        if u < 0.5 and len(free):
            r, c = free[rng.integers(len(free))]
            return ox + (c + 0.5) * res, oy + (r + 0.5) * res
        if u < 0.9:
            return ox + rng.uniform(0, cols * res), oy + rng.uniform(0, rows * res)
        return (ox + float(rng.choice([0.0, cols * res, rng.uniform(0, cols * res)])),
                oy + float(rng.choice([0.0, rows * res, rng.uniform(0, rows * res)])))

    for _ in range(150):
        (ax, ay), (bx, by), (qx, qy) = point(), point(), point()
        d_th = float(rng.choice([0.5 * res, 0.75, rng.uniform(0, 1.5 * res), 0.0]))
        witness = np.full(2, -1, np.int64)
        if len(blocked) and rng.random() < 0.5:
            r, c = blocked[rng.integers(len(blocked))]
            witness[:] = (c, r)
        want = bool(geometry.segment_clear(occ, field, res, ox, oy, ax, ay, bx, by, d_th))
        assert bool(stages._clear_with_witness(occ, field, res, ox, oy, ax, ay, bx, by, d_th, witness)) == want
        step = float(rng.choice([0.1, 0.05, 0.3])) * res
        want = int(geometry.first_clear_candidate(occ, field, res, ox, oy, ax, ay, qx, qy, bx, by, step, d_th))
        assert int(first_clear_candidate(occ, field, res, ox, oy, ax, ay, qx, qy, bx, by, step, d_th,
                                         witness)) == want


@pytest.mark.parametrize("seed", range(4))
def test_witness_box_test_agrees_with_the_exact_distance(seed):
    # stages._near_box (squared distances, separating axes) decides "segment within radius of a box"
    # for the witness shortcuts; it must agree with geometry.segment_box_dist < radius except within
    # rounding of radius, and never hold for radius <= 0
    from eadfa_cli.kernels import geometry

    rng = np.random.default_rng(700 + seed)
    res, ox, oy = float(rng.choice([1.0, 0.05])), float(rng.uniform(-50, 50)), float(rng.uniform(-50, 50))
    decided = 0
    for _ in range(3000):
        c0, r0 = int(rng.integers(0, 30)), int(rng.integers(0, 30))
        c1, r1 = c0 + int(rng.integers(0, 3)), r0 + int(rng.integers(0, 3))
        ax, ay, bx, by = (float(v) for v in rng.uniform(-2, 35, 4) * res + (ox, oy, ox, oy))
        if rng.random() < 0.2:
            bx, by = ax, ay  # a point
        d = geometry.segment_box_dist(ax, ay, bx, by, ox + c0 * res, oy + r0 * res,
                                      ox + (c1 + 1) * res, oy + (r1 + 1) * res)
        radius = float(rng.choice([d, d * (1 + 1e-3), d * (1 - 1e-3), rng.uniform(-0.1, 3) * res]))
        got = bool(near_box(ax, ay, bx, by, c0, r0, c1, r1, res, ox, oy, radius))
        if radius <= 0.0:
            assert not got
        elif abs(d - radius) > 1e-9 * (1 + abs(ox) + abs(oy) + 40 * res):
            assert got == (d < radius), (ax, ay, bx, by, c0, r0, c1, r1, radius, d)
            decided += 1
    assert decided > 2000
