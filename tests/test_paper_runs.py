"""Single default-seed runs on the paper maps' static layouts (moving obstacles removed with
``obstacles=[]``): the directions of SPEC §8 that hold with the calibrated loop (guarded form)."""

from __future__ import annotations

import pytest

from eadfa_cli.commands._common import load_world
from eadfa_cli.sim import simulate

PAPER = ["paper-20x20-s1", "paper-20x20-s2", "paper-30x30-s1", "paper-30x30-s2"]


def metrics(name, planner):
    scn, _, grid, _ = load_world(name, [f'planner="{planner}"', "obstacles=[]"], {})
    return simulate(scn, grid).metrics


@pytest.mark.parametrize("name", PAPER)
def test_ea_dfa_reaches_every_static_paper_map_without_contact(name):
    m = metrics(name, "ea-dfa")
    assert m["outcome"] == "reached"
    assert m["collisions"]["static"] == 0 and m["min_gap"] > 0
    assert m["length"] < 1.2 * m["global_length"]


def test_dwa_is_trapped_in_the_cup_of_20x20_s1():
    assert metrics("paper-20x20-s1", "dwa")["outcome"] in ("deadlock", "no_progress")


def test_dwa_reaches_20x20_s2_on_a_path_at_least_10_percent_longer():
    dwa, ea = metrics("paper-20x20-s2", "dwa"), metrics("paper-20x20-s2", "ea-dfa")
    assert dwa["outcome"] == "reached"
    assert dwa["length"] >= 1.10 * ea["length"]
