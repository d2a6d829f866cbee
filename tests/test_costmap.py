"""Planning in the robot's configuration space (SPEC §2, ``costmap.py``): lethal cells within the
inscribed radius, the decaying inflation cost, A* paying it, and a world whose gaps and contacts
are always measured on the true map."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref
from conftest import random_occ

from eadfa_cli.config import GlobalPlannerConfig, MapConfig, RobotConfig
from eadfa_cli.costmap import configuration_space
from eadfa_cli.errors import NoPathFound, StartInvalid
from eadfa_cli.global_planner import plan
from eadfa_cli.kernels.astar import astar_grid
from eadfa_cli.maps import clearance_field
from eadfa_cli.types import Grid

NONE = GlobalPlannerConfig(optimizers=["none"])


def test_lethal_cells_and_the_cost_by_hand():
    occ = np.zeros((9, 9), np.uint8)
    occ[4, 4] = 1
    grid = Grid(occ=occ, res=1.0)
    field = clearance_field(grid)
    cm = configuration_space(grid, field, inscribed=0.6, inflation_radius=1.6, cost_scaling_factor=2.0,
                             cost_weight=3.0)
    # (4, 5) is 0.5 m from the square: lethal; (5, 5) 0.707 m: cost 3 exp(-2 (0.707 - 0.6)); (4, 6) 1.5 m
    assert cm.lethal[4, 5] == 1 and cm.lethal[5, 5] == 0 and cm.lethal[4, 4] == 1
    assert cm.cost[5, 5] == pytest.approx(3.0 * math.exp(-2.0 * (math.hypot(0.5, 0.5) - 0.6)))
    assert cm.cost[4, 6] == pytest.approx(3.0 * math.exp(-2.0 * 0.9))
    assert cm.cost[2, 2] == 0.0  # 2.12 m from the square, 2.5 m from the border: beyond the inflation radius
    assert cm.lethal[0, 4] == 1  # the border: 0.5 m < 0.6
    # no cost layer without an inflation radius beyond the inscribed one
    assert configuration_space(grid, field, 0.6, inflation_radius=0.6, cost_weight=3.0).cost is None


@pytest.mark.parametrize("seed", range(12))
def test_astar_with_costs_matches_the_reference(seed):
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(4, 25)), int(rng.integers(4, 25))
    occ = random_occ(rng, rows, cols, 0.25)
    cost = rng.uniform(0, 3, occ.shape) * (rng.random(occ.shape) < 0.5)
    free = np.argwhere(occ == 0)
    if len(free) < 2:
        return
    (sr, sc), (gr, gc) = free[rng.choice(len(free), 2, replace=False)]
    for packed in (True, False):
        cells, total, expansions = astar_grid(occ, sr * cols + sc, gr * cols + gc, packed=packed, cost=cost.ravel())
        want_path, want_cost, want_exp = ref.astar(occ.tolist(), (sr, sc), (gr, gc), cost.tolist())
        assert [divmod(int(c), cols) for c in cells] == [tuple(map(int, p)) for p in want_path]
        assert (total == want_cost) if math.isinf(want_cost) else total == pytest.approx(want_cost, rel=1e-12)
        assert expansions == want_exp


def corridor(width_m, res=0.05, length_m=3.0):
    """A straight corridor of free width ``width_m`` between two walls, along x."""
    rows = int(round((width_m + 0.4) / res))
    cols = int(round(length_m / res))
    occ = np.zeros((rows, cols), np.uint8)
    wall = int(round(0.2 / res))
    occ[:wall] = 1
    occ[rows - wall:] = 1
    return Grid(occ=occ, res=res)


def test_a_gap_the_robot_fits_through_and_one_it_does_not():
    robot = RobotConfig(radius=0.4)
    def y(g):  # the centre of the middle row
        return (g.shape[0] // 2 + 0.5) * g.res
    wide = corridor(0.9)  # 0.05 m to spare on each side
    p = plan(wide, (0.5, y(wide)), (2.5, y(wide)), NONE, robot)
    assert p.final.stats.length == pytest.approx(2.0)
    narrow = corridor(0.75)  # 0.75 m < 0.8 m across: the robot does not fit
    with pytest.raises(StartInvalid, match="does not fit at start"):
        plan(narrow, (0.5, y(narrow)), (2.5, y(narrow)), NONE, robot)
    # a narrow stretch between two wide rooms: no path for the robot, one for a point
    occ = np.zeros((40, 60), np.uint8)
    occ[:, 28:32] = 1
    occ[18:22, 28:32] = 0  # a 0.2 m opening in a 0.2 m thick wall at 0.05 m cells
    grid = Grid(occ=occ, res=0.05)
    with pytest.raises(NoPathFound):
        plan(grid, (0.5, 1.0), (2.5, 1.0), NONE, RobotConfig(radius=0.15))
    assert plan(grid, (0.5, 1.0), (2.5, 1.0), NONE, RobotConfig(radius=0.05)).final.stats.length > 2.0


def test_the_cost_layer_keeps_the_path_off_the_walls_where_there_is_room():
    occ = np.zeros((10, 30), np.uint8)
    occ[0, :] = occ[-1, :] = 1
    grid = Grid(occ=occ, res=0.5)  # a 4 m wide hall, walls at y in [0, 0.5) and [4.5, 5)
    robot = RobotConfig(radius=0.3)
    start, goal = (1.25, 1.25), (13.75, 1.25)  # both beside the lower wall
    flat = plan(grid, start, goal, NONE, robot)
    costly = plan(grid, start, goal, GlobalPlannerConfig(optimizers=["none"], cost_weight=5.0), robot,
                  map_cfg=MapConfig(inflation_radius=2.0, cost_scaling_factor=1.0))
    # without cost A* runs along the wall (0.75 m from it); with it, it climbs to the middle rows
    assert flat.stages[0].stats.min_clearance == pytest.approx(0.75)
    assert np.max(costly.stages[0].points[:, 1]) >= 2.25
    assert costly.costmap.cost is not None and flat.costmap.cost is None


def test_inflation_never_counts_contacts(tmp_path):
    """The double count of before: with a large inflation radius the robot was 'in contact' at t = 0
    although it stood 0.1 m clear of the true walls. Gaps are measured on the true map."""
    from eadfa_cli.sim import simulate
    from eadfa_cli.world import load_world

    base = load_world("paper-20x20-s2", ['planner="ea-dfa+"', "obstacles=[]", "sim.max_time=8"], {})
    inflated = load_world("paper-20x20-s2", ['planner="ea-dfa+"', "obstacles=[]", "sim.max_time=8",
                                             "map.inflation_radius=1.2"], {})
    a = simulate(base.scenario, base.grid)
    b = simulate(inflated.scenario, inflated.grid)
    # the start is 0.1 m clear of the true wall; after the first 0.1 s both runs still are
    assert a.steps["gap_static"][0] == pytest.approx(b.steps["gap_static"][0], abs=0.002)
    assert b.steps["gap_static"][0] > 0.09 and b.metrics.collisions.static == 0
