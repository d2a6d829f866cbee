"""Property tests (hypothesis) on random maps and scenes.

Profiles (registered in conftest.py): ``ci`` (default, 40 examples per property) and
``thorough`` (10 000 per property):
``python3 -m pytest tests/test_properties.py --hypothesis-profile=thorough``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref
from hypothesis import given
from hypothesis import strategies as st
from reference_world import SQUARE

from eadfa_cli.config import RobotConfig
from eadfa_cli.errors import NoPathFound
from eadfa_cli.global_planner import astar_points, build_chain, path_stats
from eadfa_cli.kernels.astar import astar_grid
from eadfa_cli.kernels.layouts import OBSTACLE_STATE
from eadfa_cli.loading import load_scenario
from eadfa_cli.maps import clearance_field, load_map
from eadfa_cli.plugin_api import OptimiseContext
from eadfa_cli.types import Grid

DEFAULT = load_scenario()[0]
PLANNERS = {p: load_scenario(None, [f'planner="{p}"'])[0] for p in ("ea-dfa", "ea-dfa+", "dwa")}


@st.composite
def grids(draw, max_side=14):
    rows = draw(st.integers(2, max_side))
    cols = draw(st.integers(2, max_side))
    density = draw(st.floats(0.0, 0.5))
    seed = draw(st.integers(0, 2**32 - 1))
    occ = (np.random.default_rng(seed).random((rows, cols)) < density).astype(np.uint8)
    free = np.argwhere(occ == 0)
    if len(free) < 2:
        occ[0, 0] = occ[-1, -1] = 0
        free = np.argwhere(occ == 0)
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    return occ, tuple(int(v) for v in free[i]), tuple(int(v) for v in free[j])


@given(grids())
def test_astar_cost_equals_reference_dijkstra(case):
    occ, s, g = case
    cols = occ.shape[1]
    path, cost, _ = astar_grid(occ, s[0] * cols + s[1], g[0] * cols + g[1])
    want = ref.dijkstra_cost(occ.tolist(), s, g)
    if math.isinf(want):
        assert len(path) == 0
    else:
        assert cost == pytest.approx(want, abs=1e-9)


@given(grids())
def test_astar_path_never_enters_a_wall_or_cuts_a_corner(case):
    occ, s, g = case
    cols = occ.shape[1]
    path, _, _ = astar_grid(occ, s[0] * cols + s[1], g[0] * cols + g[1])
    cells = [divmod(int(v), cols) for v in path]
    for (r0, c0), (r1, c1) in zip(cells, cells[1:]):
        assert occ[r1, c1] == 0 and max(abs(r1 - r0), abs(c1 - c0)) == 1
        if r1 != r0 and c1 != c0:
            assert occ[r0, c1] == 0 and occ[r1, c0] == 0


@given(grids(max_side=12), st.sampled_from([["once"], ["twice"], ["thrice"], ["once", "twice", "thrice"], ["los"]]))
def test_optimisers_keep_spec_invariants(case, chain):
    occ, s, g = case
    grid = Grid(occ=occ, res=1.0)
    try:
        pts, _, _ = astar_points(grid, grid.cell_centre(s[1], s[0]), grid.cell_centre(g[1], g[0]))
    except NoPathFound:  # nothing to optimise, if the goal truly is unreachable
        assert math.isinf(ref.dijkstra_cost(occ.tolist(), s, g))
        return
    field = clearance_field(grid)
    d_th = min(0.75, path_stats(pts, grid, field, 0.0).min_clearance)
    ctx = OptimiseContext(grid=grid, field=field, d_th=d_th)
    cur = pts
    for link in build_chain(DEFAULT.global_planner, chain):
        out = link.optimizer.optimise(cur, ctx)
        assert np.array_equal(out[0], cur[0]) and np.array_equal(out[-1], cur[-1])
        assert len(out) <= len(cur)
        assert np.hypot(*np.diff(out, axis=0).T).sum() <= np.hypot(*np.diff(cur, axis=0).T).sum() + 1e-9
        for a, b in zip(out, out[1:]):
            assert ref.segment_clearance(occ.tolist(), 1.0, 0.0, 0.0, tuple(a), tuple(b)) >= d_th - 1e-7
        cur = out


@st.composite
def robot_states(draw):
    rb = RobotConfig()
    v = draw(st.floats(rb.v_min, rb.v_max))
    w = draw(st.floats(-math.radians(rb.w_max_deg), math.radians(rb.w_max_deg)))
    return v, w


@st.composite
def squares(draw, grid):
    """0-3 moving squares somewhere on the map, with velocities up to 0.5 m/s per axis."""
    k = draw(st.integers(0, 3))
    h, w = grid.height_m, grid.width_m
    xs = [draw(st.floats(0.0, w)) for _ in range(k)]
    ys = [draw(st.floats(0.0, h)) for _ in range(k)]
    vx = [draw(st.floats(-0.5, 0.5)) for _ in range(k)]
    vy = [draw(st.floats(-0.5, 0.5)) for _ in range(k)]
    out = np.zeros(k, OBSTACLE_STATE)
    for i in range(k):
        out[SQUARE][i] = (xs[i], ys[i], vx[i], vy[i], 0.4)
    return out


@given(grids(max_side=12), robot_states(), st.floats(-math.pi, math.pi), st.sampled_from(sorted(PLANNERS)),
       st.data())
def test_dwa_window_and_chosen_command_respect_the_limits(case, vw, theta, name, data):
    from eadfa_cli.local_planner import LocalPlanner

    occ, s, g = case
    grid = Grid(occ=occ, res=1.0)
    scn = PLANNERS[name]
    rb, lp = scn.robot, scn.local_planner
    planner = LocalPlanner(lp, rb, grid)
    x, y = grid.cell_centre(s[1], s[0])
    v, w = vw
    dyn = data.draw(squares(grid))
    dec, ex, _ = planner.explain((x, y, theta, v, w), grid.cell_centre(g[1], g[0]), grid.cell_centre(g[1], g[0]),
                                 dyn, (x, y))
    dv, dw = rb.a_v * lp.dt + 1e-9, math.radians(rb.a_w_deg) * lp.dt + 1e-9
    assert np.all(ex.v >= rb.v_min - 1e-12) and np.all(ex.v <= rb.v_max + 1e-12)
    assert np.all(np.abs(ex.v - v) <= dv) and np.all(np.abs(ex.w - w) <= dw)
    assert np.all(np.abs(ex.w) <= math.radians(rb.w_max_deg) + 1e-12)
    assert rb.v_min - 1e-12 <= dec.v <= rb.v_max + 1e-12 and abs(dec.v - v) <= dv and abs(dec.w - w) <= dw
    if ex.admissible.any():
        assert dec.index >= 0 and ex.admissible[dec.index]
        assert ex.score[dec.index] >= ex.score[ex.admissible].max() - 1e-12
    else:  # nothing admissible: braking (-1), or ea-dfa+'s least-bad / escape rollout, still in the window
        assert dec.index == -1 or name == "ea-dfa+"


@given(grids(max_side=10), st.integers(0, 2**31 - 1), st.sampled_from(sorted(PLANNERS)))
def test_simulation_is_deterministic_for_a_seed(case, seed, name):
    from eadfa_cli.config import Scenario
    from eadfa_cli.sim import simulate

    occ, s, g = case
    grid = Grid(occ=occ, res=1.0)
    start, goal = grid.cell_centre(s[1], s[0]), grid.cell_centre(g[1], g[0])
    data = PLANNERS[name].model_dump()
    data.update(start=start, goal=goal)
    data["sim"].update(max_time=15.0, jitter=True)
    data["obstacles"] = [{"kind": "pingpong", "points": [list(start), list(goal)], "speed": 0.3}]
    scn = Scenario.model_validate(data)
    try:
        a = simulate(scn, grid, seed=seed)
    except NoPathFound as exc:  # only an unreachable goal stops a run before it starts, alike every time
        assert math.isinf(ref.dijkstra_cost(occ.tolist(), s, g))
        with pytest.raises(NoPathFound) as again:
            simulate(scn, grid, seed=seed)
        assert str(again.value) == str(exc)
        return
    b = simulate(scn, grid, seed=seed)
    for key in ("x", "y", "v", "w"):
        assert np.array_equal(a.steps[key], b.steps[key])
    assert a.metrics.outcome == b.metrics.outcome


@given(grids())
def test_text_and_movingai_loaders_round_trip(tmp_path_factory, case):
    occ, _, _ = case
    d = tmp_path_factory.mktemp("rt")
    text = "\n".join("".join("#" if v else "." for v in row) for row in occ[::-1])
    (d / "m.txt").write_text(text + "\n")
    mai = f"type octile\nheight {occ.shape[0]}\nwidth {occ.shape[1]}\nmap\n" + text.replace("#", "@") + "\n"
    (d / "m.map").write_text(mai)
    for name in ("m.txt", "m.map"):
        g = load_map(d / name, res=0.5, origin=(1.0, -2.0))
        assert np.array_equal(g.occ, occ) and g.res == 0.5 and g.origin == (1.0, -2.0)


@given(grids())
def test_pgm_ros_loader_round_trips(tmp_path_factory, case):
    occ, _, _ = case
    d = tmp_path_factory.mktemp("ros")
    img = np.where(occ[::-1] != 0, 0, 254).astype(np.uint8)
    h, w = img.shape
    (d / "m.pgm").write_bytes(f"P5\n{w} {h}\n255\n".encode() + img.tobytes())
    (d / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\norigin: [-3.0, 4.0, 0.0]\nnegate: 0\n"
                              "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    g = load_map(d / "m.yaml")
    assert np.array_equal(g.occ, occ) and g.origin == (-3.0, 4.0) and g.res == 0.05
