"""Clearance kernels and the clearance field against brute-force twins (SPEC §1 geometry)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref
from conftest import random_occ

from eadfa_cli.kernels import geometry as geo
from eadfa_cli.maps import clearance_field
from eadfa_cli.types import Grid


def random_segment(rng, rows, cols, res, ox, oy):
    a = (ox + rng.uniform(0, cols * res), oy + rng.uniform(0, rows * res))
    if rng.random() < 0.2:  # axis-aligned and degenerate cases
        b = (a[0], oy + rng.uniform(0, rows * res)) if rng.random() < 0.5 else a
    else:
        b = (ox + rng.uniform(0, cols * res), oy + rng.uniform(0, rows * res))
    return a, b


@pytest.mark.parametrize("seed", range(40))
def test_segment_clearance_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(3, 14)), int(rng.integers(3, 14))
    res = float(rng.choice([1.0, 0.5, 0.05]))
    ox, oy = float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3))
    occ = random_occ(rng, rows, cols, 0.25)
    for _ in range(5):
        a, b = random_segment(rng, rows, cols, res, ox, oy)
        want = ref.segment_clearance(occ.tolist(), res, ox, oy, a, b)
        got = geo.segment_clearance(occ, res, ox, oy, a[0], a[1], b[0], b[1], 1e9, -1.0)
        assert got == pytest.approx(want, abs=1e-7)
        # a cap limits the band but never the answer below it
        cap = 0.6 * res
        got_cap = geo.segment_clearance(occ, res, ox, oy, a[0], a[1], b[0], b[1], cap, -1.0)
        assert got_cap == pytest.approx(min(want, cap), abs=1e-7)


@pytest.mark.parametrize("seed", range(25))
def test_segment_clear_agrees_with_exact_clearance(seed):
    rng = np.random.default_rng(100 + seed)
    rows, cols = 12, 12
    occ = random_occ(rng, rows, cols, 0.2)
    grid = Grid(occ=occ, res=1.0)
    field = clearance_field(grid)
    for _ in range(8):
        a, b = random_segment(rng, rows, cols, 1.0, 0.0, 0.0)
        d_th = float(rng.uniform(0.05, 1.2))
        exact = ref.segment_clearance(occ.tolist(), 1.0, 0.0, 0.0, a, b)
        got = geo.segment_clear(occ, field, 1.0, 0.0, 0.0, a[0], a[1], b[0], b[1], d_th)
        if abs(exact - d_th) > 1e-6:
            assert got == (exact >= d_th)


@pytest.mark.parametrize("seed", range(10))
def test_clearance_field_matches_brute_force(seed):
    rng = np.random.default_rng(200 + seed)
    rows, cols = int(rng.integers(2, 12)), int(rng.integers(2, 12))
    res = float(rng.choice([1.0, 0.05]))
    occ = random_occ(rng, rows, cols, 0.2)
    got = clearance_field(Grid(occ=occ, res=res))
    want = np.array(ref.clearance_field(occ.tolist(), res))
    np.testing.assert_allclose(got, want, atol=1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_clearance_field_equals_an_exact_edt_on_the_doubled_grid(seed):
    # kernels/field.py against scipy's exact Euclidean transform of the edge-and-centre sites,
    # bit for bit, on maps up to 60x60 including empty, full and one-row maps
    ndimage = pytest.importorskip("scipy.ndimage")
    rng = np.random.default_rng(700 + seed)
    for i in range(40):
        rows, cols = int(rng.integers(1, 60)), int(rng.integers(1, 60))
        occ = (rng.random((rows, cols)) < rng.uniform(0, 0.7)).astype(np.uint8)
        if i == 0:
            occ[:] = 0
        elif i == 1:
            occ[:] = 1
        res = float(rng.choice([1.0, 0.05, 0.3]))
        pad = np.pad(occ != 0, 1, constant_values=True)
        sites = np.zeros((2 * pad.shape[0] + 1, 2 * pad.shape[1] + 1), bool)
        for dr in range(3):
            for dc in range(3):
                sites[dr:dr + 2 * pad.shape[0]:2, dc:dc + 2 * pad.shape[1]:2] |= pad
        want = ndimage.distance_transform_edt(~sites)[1::2, 1::2][1:-1, 1:-1] * (0.5 * res)
        assert np.array_equal(clearance_field(Grid(occ=occ, res=res)), want)


def test_field_values_on_a_known_layout():
    occ = np.zeros((5, 5), np.uint8)
    occ[2, 2] = 1
    f = clearance_field(Grid(occ=occ, res=1.0))
    assert f[2, 2] == 0.0
    assert f[2, 3] == pytest.approx(0.5)  # orthogonal neighbour: half a cell to the square
    assert f[3, 3] == pytest.approx(np.hypot(0.5, 0.5))  # diagonal: to the corner
    assert f[0, 0] == pytest.approx(0.5)  # the border is a wall


def py_path_shape(points, grid, field):
    """path_stats' former Python loops: turning (rad) and the best vertex's clearance bound."""
    seg = np.diff(points, axis=0)
    headings = [math.atan2(s[1], s[0]) for s in seg if s[0] != 0 or s[1] != 0]
    turning = 0.0
    for a, b in zip(headings, headings[1:]):
        turning += abs((b - a + math.pi) % (2 * math.pi) - math.pi)
    cap = math.inf
    for p in points:
        c, r = grid.world_to_cell(p[0], p[1])
        if grid.inside(c, r):
            cx, cy = grid.cell_centre(c, r)
            cap = min(cap, field[r, c] + math.hypot(p[0] - cx, p[1] - cy))
    return turning, cap


@pytest.mark.parametrize("seed", range(4))
def test_path_shape_kernel_equals_the_python_loops(seed):
    from eadfa_cli.kernels.path_stats import path_shape

    rng = np.random.default_rng(900 + seed)
    for _ in range(50):
        rows, cols = int(rng.integers(2, 30)), int(rng.integers(2, 30))
        res = float(rng.choice([1.0, 0.05, 0.3]))
        grid = Grid(occ=random_occ(rng, rows, cols, 0.2), res=res, origin=(float(rng.uniform(-9, 9)), 0.0))
        field = clearance_field(grid)
        n = int(rng.integers(1, 12))
        pts = np.column_stack([grid.origin[0] + rng.uniform(-1, cols + 1, n) * res, rng.uniform(-1, rows + 1, n) * res])
        if n > 2:
            pts[1] = pts[0]  # a zero-length segment is skipped
        want_turn, want_cap = py_path_shape(pts, grid, field)
        turn, cap = path_shape(np.ascontiguousarray(pts), field, res, grid.origin[0], grid.origin[1])
        assert turn == want_turn
        assert cap == pytest.approx(want_cap, rel=1e-15)  # math.hypot and libm hypot may differ in the last bit
