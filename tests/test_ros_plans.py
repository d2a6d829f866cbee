"""Plans on real ROS map_server maps in the robot's configuration space, with the inflation cost."""

from __future__ import annotations

import json

import pytest
from conftest import ROOT, SHARED_DATA, need_shared, needs_shared

# far-apart free points (world metres) in the largest region the 0.4 m paper robot can reach
ROS_CASES = {
    "willow_garage/willow-full-0.05.yaml": ((12.475, 6.175), (50.325, 44.725)),
    "nav2_depot/depot.yaml": ((2.0, 2.0), (28.0, 13.0)),
}


def _plan(cli, yaml_path, start, goal, tmp_path, robot="paper", inflation=0.55):
    png = tmp_path / "plot.png"
    code, out, err = cli("plan", "--map", str(yaml_path), "--start", f"{start[0]},{start[1]}",
                         "--goal", f"{goal[0]},{goal[1]}", "--robot", robot, "--set", f"map.inflation_radius={inflation}",
                         "--plot", str(png), "--json")
    assert code == 0, err
    assert png.read_bytes()[:4] == b"\x89PNG"
    return json.loads(out)


@needs_shared
@pytest.mark.parametrize("name", list(ROS_CASES))
def test_far_apart_plan_with_inflation(cli, tmp_path, name):
    start, goal = ROS_CASES[name]
    doc = _plan(cli, need_shared(SHARED_DATA / "ros" / name), start, goal, tmp_path)
    a, final = doc["stages"][0], doc["stages"][-1]
    straight = ((goal[0] - start[0]) ** 2 + (goal[1] - start[1]) ** 2) ** 0.5
    assert final["length"] >= straight - 1e-9
    assert final["length"] <= a["length"] + 1e-9
    # A* keeps its cells' centres 0.4 m from the walls; the stages keep the A* path's own clearance
    assert final["min_clearance"] >= min(doc["d_th"], 0.4) - 1e-9 and doc["d_th"] > 0.4 - 0.05 * 2 ** 0.5
    assert doc["costmap"]["inscribed_radius"] == 0.4 and doc["costmap"]["inflation_radius"] == 0.55
    assert doc["robot"]["model"] == "paper"


def test_bundled_turtlebot_map_plans_through_the_pillars(cli, tmp_path):
    # the TurtleBot3 world: a hexagonal arena with 3x3 pillars; corner to corner between them
    doc = _plan(cli, ROOT / "maps" / "external" / "turtlebot3_world" / "map.yaml", (-1.525, -1.625),
                (1.625, 1.625), tmp_path, robot="turtlebot3-burger", inflation=0.3)
    final = doc["stages"][-1]
    assert 4.52 < final["length"] < doc["stages"][0]["length"]
    assert final["min_clearance"] >= 0.105 - 0.05 * 2 ** 0.5
