"""The numba A* kernel against its plain-Python twin and a reference Dijkstra."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref
from conftest import random_occ

from eadfa_cli.kernels.astar import astar_grid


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
