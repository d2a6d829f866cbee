"""`eadfa plan` and `eadfa plugins` through the CLI entry point: tables, JSON, plots, scenarios."""

from __future__ import annotations

import json

import numpy as np
import pytest

from eadfa_cli.bundled import bundled_scenarios
from eadfa_cli.loading import load_scenario, read_config_file

PAPER = ["paper-20x20-s1", "paper-20x20-s2", "paper-30x30-s1", "paper-30x30-s2"]
# the paper's original A* intermediate points (Tables 7-10); ours are drawn to be "about" these
PAPER_ASTAR_POINTS = {"paper-20x20-s1": 25, "paper-20x20-s2": 25, "paper-30x30-s1": 37, "paper-30x30-s2": 36}


def plan_json(cli, *args):
    code, out, err = cli("plan", *args, "--json")
    assert code == 0, err
    return json.loads(out)


@pytest.mark.parametrize("name", PAPER)
def test_paper_scenarios_meet_the_global_path_findings(cli, name):
    doc = plan_json(cli, name)
    stages = {s["name"]: s for s in doc["stages"]}
    assert list(stages) == ["A*", "once", "twice", "thrice"]
    a, t = stages["A*"], stages["thrice"]
    assert abs(a["transition_points"] - PAPER_ASTAR_POINTS[name]) <= 3
    assert -9.0 <= t["change_pct"] <= -5.0, t["change_pct"]
    assert t["transition_points"] <= 8
    assert t["min_clearance"] >= min(0.75, a["min_clearance"]) - 1e-9
    assert t["min_clearance"] > 0
    # the stages never lengthen the path
    lengths = [s["length"] for s in doc["stages"]]
    assert all(b <= a_ + 1e-9 for a_, b in zip(lengths, lengths[1:]))
    assert doc["path"][0] == doc["start"] and doc["path"][-1] == doc["goal"]


def test_json_is_the_only_stdout_and_records_config(cli):
    code, out, err = cli("plan", "paper-20x20-s1", "--json")
    assert code == 0
    doc = json.loads(out)  # the whole stdout is one JSON object
    assert set(doc) >= {"version", "config_hash", "stages", "path", "config", "d_th"}
    for s in doc["stages"]:
        assert set(s) >= {"name", "length", "transition_points", "turning_deg", "min_clearance", "time_s"}
    assert doc["config"]["name"] == "paper-20x20-s1"


def test_same_config_same_output_and_hash(cli):
    a = plan_json(cli, "paper-30x30-s1")
    b = plan_json(cli, "paper-30x30-s1")
    assert a["path"] == b["path"] and a["config_hash"] == b["config_hash"]
    c = plan_json(cli, "paper-30x30-s1", "--set", "robot.safety_distance=0.4")
    assert c["config_hash"] != a["config_hash"]


def test_optimizer_chain_is_selectable(cli):
    doc = plan_json(cli, "paper-20x20-s1", "--optimizers", "none")
    assert [s["name"] for s in doc["stages"]] == ["A*"]
    doc = plan_json(cli, "paper-20x20-s1", "--optimizers", "once")
    assert [s["name"] for s in doc["stages"]] == ["A*", "once"]
    doc = plan_json(cli, "paper-20x20-s1", "--optimizers", "los,thrice")
    assert [s["plugin"] for s in doc["stages"]] == ["astar", "line-of-sight", "relax"]
    # the same chain through the config, by --set
    doc = plan_json(cli, "paper-20x20-s1", "--set", 'global_planner.optimizers=["once","twice"]')
    assert [s["name"] for s in doc["stages"]] == ["A*", "once", "twice"]


def test_plugin_parameters_are_settable(cli):
    coarse = plan_json(cli, "paper-30x30-s1", "--set", "global_planner.instances.twice.params.step=2.0")
    fine = plan_json(cli, "paper-30x30-s1")
    assert coarse["stages"][2]["length"] != fine["stages"][2]["length"]


def test_map_start_goal_form_and_table(cli, tmp_path):
    m = tmp_path / "room.txt"
    m.write_text("..........\n..........\n...####...\n......#...\n......#...\n..........\n")
    code, out, err = cli("plan", "--map", str(m), "--start", "0.5,0.5", "--goal", "9.5,5.5")
    assert code == 0, err
    for word in ("A*", "once", "twice", "thrice", "length"):
        assert word in out


def test_plot_is_a_png(cli, tmp_path):
    out_png = tmp_path / "p.png"
    code, _, err = cli("plan", "paper-20x20-s2", "--plot", str(out_png))
    assert code == 0, err
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import imageio.v3 as iio

    img = iio.imread(out_png)
    assert img.shape[0] > 300 and img.shape[1] > 300


def test_no_path_exit_code_3(cli, tmp_path):
    m = tmp_path / "wall.txt"
    m.write_text("..#..\n..#..\n..#..\n")
    code, out, err = cli("plan", "--map", str(m), "--start", "0.5,0.5", "--goal", "4.5,0.5")
    assert code == 3 and "no path" in err and out == ""


def test_plugins_lists_registry_with_params(cli):
    code, out, _ = cli("plugins", "--json")
    assert code == 0
    rows = {r["name"]: r for r in json.loads(out)["plugins"]}
    relax = {p["name"]: p for p in rows["relax"]["params"]}
    assert relax["step"]["default"] == 0.1 and relax["step"]["unit"] == "cells"
    code, out, _ = cli("plugins")
    assert "redundant-deletion" in out and "line-of-sight" in out


def test_every_shipped_config_loads():
    from eadfa_cli.world import load_world

    for name, path in bundled_scenarios().items():
        scn, _ = load_scenario(str(path))
        assert scn.name == name
        if scn.scene is not None:  # a generated scenario: its scene gives the map, start and goal
            world = load_world(str(path), seed=3)
            assert world.scenario.start is not None and world.scenario.goal is not None
            continue
        assert scn.start is not None and scn.goal is not None
        assert read_config_file(path)["map"]["file"]
    scn, _ = load_scenario()
    assert scn.global_planner.optimizers == ["once", "twice", "thrice"]
    assert {"once", "twice", "thrice", "los"} <= set(scn.global_planner.instances)


def test_scenario_formats_yaml_and_json(tmp_path, cli):
    (tmp_path / "m.txt").write_text("....\n....\n")
    (tmp_path / "s.yaml").write_text("name: y\nstart: [0.5, 0.5]\ngoal: [3.5, 1.5]\nmap: {file: m.txt}\n")
    (tmp_path / "s.json").write_text(json.dumps({"name": "j", "start": [0.5, 0.5], "goal": [3.5, 1.5],
                                                 "map": {"file": "m.txt"}}))
    for f, name in (("s.yaml", "y"), ("s.json", "j")):
        doc = plan_json(cli, str(tmp_path / f))
        assert doc["scenario"] == name
        # (0.5,0.5) -> (3.5,1.5) on an open 4x2 grid: one diagonal and two straight steps
        assert np.isclose(doc["stages"][0]["length"], 2 + np.sqrt(2))


def test_help_imports_neither_numba_nor_numpy():
    import subprocess
    import sys

    code = ("import sys\nfrom eadfa_cli.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "for cmd in ('plan', 'simulate', 'render', 'plugins'):\n    try:\n        main([cmd, '--help'])\n"
            "    except SystemExit:\n        pass\n"
            "print(sorted(m for m in ('numba', 'numpy', 'matplotlib', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
