"""The library API of docs/library.md: the names ``eadfa_cli`` exports, their defaults, and the
example script printing what the page shows."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from doc_blocks import fenced_blocks

import eadfa_cli
from eadfa_cli.config import GlobalPlannerConfig
from eadfa_cli.errors import ConfigError
from eadfa_cli.types import Grid

EXAMPLE = ROOT / "examples" / "library_plan_and_simulate.py"
DOC = ROOT / "docs" / "library.md"


def _doc_block(lang: str) -> str:
    """The first fenced block of ``lang`` after the page's "## Example" heading."""
    return fenced_blocks(DOC.read_text(encoding="utf-8").split("## Example", 1)[1], lang)[0]


def test_import_is_light_and_every_exported_name_resolves():
    code = ("import sys, eadfa_cli\n"
            "print(sorted(m for m in ('numpy', 'numba', 'pydantic') if m in sys.modules))\n"
            "eadfa_cli.load_scenario\n"
            "print('pydantic' in sys.modules, 'numba' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=ROOT).stdout.splitlines()
    assert out == ["[]", "True False"]  # load_scenario needs pydantic, not the kernels


def test_exported_names_are_the_core_functions():
    from eadfa_cli import global_planner, loading, maps, sim, world

    assert eadfa_cli.plan is global_planner.plan
    assert eadfa_cli.simulate is sim.simulate
    assert eadfa_cli.load_scenario is loading.load_scenario
    assert eadfa_cli.load_map is maps.load_map
    assert eadfa_cli.load_world is world.load_world
    assert set(eadfa_cli.__all__) >= {"plan", "simulate", "load_scenario", "load_map", "load_world"}
    assert set(eadfa_cli.__all__) <= set(dir(eadfa_cli))
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        eadfa_cli.nope  # noqa: B018


def test_plan_without_cfg_runs_the_default_chain_and_robot():
    grid = Grid(occ=np.zeros((2, 4), np.uint8))
    # open 4x2 map: A* takes one diagonal and two straight steps, 2 + sqrt(2) m; the default chain
    # (redundant deletion first) leaves the straight segment, sqrt(3^2 + 1^2) m
    result = eadfa_cli.plan(grid, (0.5, 0.5), (3.5, 1.5))
    assert [s.name for s in result.stages] == ["A*", "once", "twice", "thrice"]
    assert math.isclose(result.stages[0].stats.length, 2 + math.sqrt(2))
    assert math.isclose(result.final.stats.length, math.sqrt(10))
    # d_th = min(d_safe, the A* path's clearance): cell centres next to the border are 0.5 m clear
    assert math.isclose(result.d_th, 0.5)
    # the robot alone left out: "d_safe" keeps default.toml's safety_distance, 0.75 m
    strict = eadfa_cli.plan(grid, (0.5, 0.5), (3.5, 1.5), GlobalPlannerConfig(threshold="d_safe"),
                            optimizers=["none"])
    assert strict.d_th == 0.75 and len(strict.stages) == 1


def test_load_world_is_a_named_tuple_and_load_scenario_takes_a_dict():
    world = eadfa_cli.load_world("paper-20x20-s1")
    scn, raw, grid = world
    assert (world.scenario, world.raw, world.grid) == (scn, raw, grid)
    assert world.grid.shape == (20, 20) and scn.start == (1.5, 2.5)
    scn, _ = eadfa_cli.load_scenario(extra={"planner": "dwa", "robot": {"radius": 0.3}})
    assert scn.local_planner.guidance == "target" and scn.robot.radius == 0.3
    with pytest.raises(ConfigError, match=r"robot\.radiuss: unknown key; did you mean 'radius'"):
        eadfa_cli.load_scenario(extra={"robot": {"radiuss": 0.3}})


def test_docs_show_the_example_script_and_its_output():
    script = EXAMPLE.read_text(encoding="utf-8")
    assert _doc_block("python") in script
    run = subprocess.run([sys.executable, str(EXAMPLE)], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert run.returncode == 0, run.stderr
    assert run.stdout == _doc_block("text")
