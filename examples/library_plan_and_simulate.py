"""Plan and simulate from Python with eadfa's library API (docs/library.md).

    python examples/library_plan_and_simulate.py

1. a bundled scenario: its global path, stage by stage;
2. your own map: a text grid planned with the default robot and optimiser chain;
3. runs of two planners on that map, among one moving obstacle.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import eadfa_cli as eadfa

# 1. The paper's 20x20 scenario 2 and its map, as `eadfa plan paper-20x20-s2` resolves them.
world = eadfa.load_world("paper-20x20-s2")
scn = world.scenario
result = eadfa.plan(world.grid, scn.start, scn.goal, scn.global_planner, scn.robot)
print(f"{scn.name}: {result.expansions} A* expansions, d_th = {result.d_th:.3f} m")
for stage in result.stages:
    s = stage.stats
    print(f"  {stage.name:8s} {s.length:7.3f} m, {s.transition_points} transition points, "
          f"min clearance {s.min_clearance:.3f} m")

# 2. A map of your own: '#' blocked, '.' free, top row first, 1 m cells; world (0, 0) is the
#    lower-left corner. Without cfg and robot, plan() takes those of configs/default.toml.
ROWS = [
    "..............",
    "..............",
    "..............",
    "......##......",
    "......##......",
    "......##......",
    "..............",
    "..............",
    "..............",
]
with tempfile.TemporaryDirectory() as tmp:
    map_path = Path(tmp) / "room.txt"
    map_path.write_text("\n".join(ROWS) + "\n", encoding="utf-8")
    grid = eadfa.load_map(map_path)
    start, goal = (1.5, 4.5), (12.5, 4.5)
    result = eadfa.plan(grid, start, goal)
    path = result.final.points
    print(f"room: {grid.shape[1]}x{grid.shape[0]} cells, path of {len(path)} points, "
          f"{result.final.stats.length:.3f} m: " + " ".join(f"({x:.2f}, {y:.2f})" for x, y in path))

    # 3. A scenario built in Python: the keys a scenario file would hold, on top of the defaults
    #    and of the planner preset they name. A square shuttles across the room at 0.2 m/s.
    for planner in ("ea-dfa+", "dwa"):
        scn, _raw = eadfa.load_scenario(extra={
            "name": "room",
            "planner": planner,
            "start": list(start),
            "goal": list(goal),
            "map": {"file": str(map_path)},
            "obstacles": [{"kind": "pingpong", "points": [[10.0, 8.0], [10.0, 1.0]], "speed": 0.2}],
        })
        run = eadfa.simulate(scn, grid, seed=0)
        m = run.metrics
        print(f"room, {planner}: {m.outcome} after {m.travel_time:.1f} s, {m.length:.2f} m driven, "
              f"contacts static/dynamic {m.collisions.static}/{m.collisions.dynamic}")
