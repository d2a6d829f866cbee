"""SPEC §3 invariants of every optimiser on random maps, and the chain through plan()."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref
from conftest import random_occ

from eadfa_cli import registry
from eadfa_cli.config import GlobalPlannerConfig, RobotConfig
from eadfa_cli.errors import NoPathFound
from eadfa_cli.global_planner import astar_points, build_chain, path_stats, plan
from eadfa_cli.loading import load_scenario
from eadfa_cli.maps import clearance_field
from eadfa_cli.plugin_api import OptimiseContext
from eadfa_cli.types import Grid

DEFAULT = load_scenario()[0]


def length(p):
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


def point_segment(x, a, b):
    """Distance from point x to segment a-b (numpy arrays)."""
    v = b - a
    t = 0.0 if not v.any() else min(1.0, max(0.0, float(np.dot(x - a, v) / np.dot(v, v))))
    return float(np.hypot(*(a + t * v - x)))


def random_problem(seed, size=16, density=0.22, attempts=50):
    """A random map and an A* path of at least 4 points on it; draws again when the pair is
    unreachable (the reference Dijkstra must agree) or the path is shorter."""
    rng = np.random.default_rng(seed)
    for _ in range(attempts):
        occ = random_occ(rng, size, size, density)
        free = np.argwhere(occ == 0)
        a, b = free[rng.choice(len(free), 2, replace=False)]
        grid = Grid(occ=occ, res=1.0)
        s = grid.cell_centre(int(a[1]), int(a[0]))
        g = grid.cell_centre(int(b[1]), int(b[0]))
        try:
            pts, _, _ = astar_points(grid, s, g)
        except NoPathFound:
            assert math.isinf(ref.dijkstra_cost(occ.tolist(), tuple(a), tuple(b)))
            continue
        if len(pts) >= 4:
            return grid, pts
    pytest.fail(f"seed {seed}: no reachable pair with a path of 4+ points in {attempts} draws")


CHAINS = {
    "once": ["once"],
    "twice": ["twice"],
    "thrice": ["thrice"],
    "paper": ["once", "twice", "thrice"],
    "los": ["los"],
    "none": ["none"],
}


@pytest.mark.parametrize("seed", range(25))
@pytest.mark.parametrize("chain", list(CHAINS))
def test_each_stage_keeps_spec_invariants(seed, chain):
    grid, pts = random_problem(seed)
    field = clearance_field(grid)
    c_in = path_stats(pts, grid, field, 0.0).min_clearance
    d_th = min(0.75, c_in)
    ctx = OptimiseContext(grid=grid, field=field, d_th=d_th)
    current = pts
    for link in build_chain(DEFAULT.global_planner, CHAINS[chain]):
        out = link.optimizer.optimise(current, ctx)
        assert np.array_equal(out[0], current[0]) and np.array_equal(out[-1], current[-1])
        assert len(out) <= len(current)
        assert length(out) <= length(current) + 1e-9
        for a, b in zip(out, out[1:]):
            clr = ref.segment_clearance(grid.occ.tolist(), 1.0, 0.0, 0.0, tuple(a), tuple(b))
            assert clr >= d_th - 1e-7, f"{link.name}: segment {a}->{b} clearance {clr} < d_th {d_th}"
            assert clr > 0.0
        current = out


def test_paper_chain_shortens_a_staircase_path():
    occ = np.zeros((12, 12), np.uint8)
    occ[3:9, 5] = 1
    grid = Grid(occ=occ, res=1.0)
    res = plan(grid, (0.5, 0.5), (11.5, 11.5), DEFAULT.global_planner, RobotConfig())
    names = [s.name for s in res.stages]
    assert names == ["A*", "once", "twice", "thrice"]
    a, last = res.stages[0].stats, res.stages[-1].stats
    assert last.length < a.length
    assert last.transition_points < a.transition_points
    assert last.min_clearance >= min(0.75, a.min_clearance) - 1e-9


def test_d_safe_threshold_is_stricter_than_astar_threshold():
    grid, pts = random_problem(10)  # a problem where both rules make shortcuts
    cfg_a = DEFAULT.global_planner
    cfg_d = GlobalPlannerConfig(**{**cfg_a.model_dump(), "threshold": "d_safe"})
    s, g = tuple(pts[0]), tuple(pts[-1])
    ra = plan(grid, s, g, cfg_a, RobotConfig())
    rd = plan(grid, s, g, cfg_d, RobotConfig())
    assert rd.d_th == 0.75 and ra.d_th <= 0.75
    # the "min" rule takes the A* path's own clearance; both rules report the same A* stage
    a, b = ra.stages[0].stats, rd.stages[0].stats
    assert ra.d_th == min(0.75, a.min_clearance)
    assert (a.length, a.min_clearance, a.turning_deg) == (b.length, b.min_clearance, b.turning_deg)
    # a path through cell centres beside a blocked square keeps 0.5 m: the rules differ here
    assert ra.d_th == 0.5

    def on_astar(p, q):
        """p-q runs along the A* path (a collinear merge, or part of one A* segment): every point
        of it, sampled 0.02 m apart, lies on the A* polyline."""
        n = max(2, int(np.ceil(np.hypot(*(q - p)) / 0.02)) + 1)
        for t in np.linspace(0.0, 1.0, n):
            x = p + t * (q - p)
            if min(point_segment(x, u, w) for u, w in zip(pts, pts[1:])) > 1e-9:
                return False
        return True

    def shortcuts(result):
        """Clearances of the final path's segments off the A* path: only those must be clear at
        d_th (the A* path's own stretches keep its clearance, which may be lower)."""
        fin = result.final.points
        return [ref.segment_clearance(grid.occ.tolist(), 1.0, 0.0, 0.0, tuple(p), tuple(q))
                for p, q in zip(fin, fin[1:]) if not on_astar(p, q)]

    lax, strict = shortcuts(ra), shortcuts(rd)
    assert lax and strict
    assert min(lax) >= ra.d_th - 1e-9 and min(strict) >= 0.75 - 1e-9
    assert min(lax) < 0.75  # the "astar" rule used its laxer threshold, which "d_safe" must not


def test_every_registered_optimizer_honours_the_contract():
    grid, pts = random_problem(11)
    field = clearance_field(grid)
    d_th = min(0.75, path_stats(pts, grid, field, 0.0).min_clearance)
    ctx = OptimiseContext(grid=grid, field=field, d_th=d_th)
    for name, cls in registry.available("optimizer")["optimizer"].items():
        out = cls().optimise(pts.copy(), ctx)
        assert out.shape[1] == 2 and len(out) >= 2, name
        assert np.array_equal(out[0], pts[0]) and np.array_equal(out[-1], pts[-1]), name
        assert length(out) <= length(pts) + 1e-9, name
