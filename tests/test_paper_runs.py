"""Single default-seed runs on the paper maps (guarded form): their static layouts (moving
obstacles removed with ``obstacles=[]``), then the complete scenarios, where the directions of
SPEC §8 must hold."""

from __future__ import annotations

import pytest

from eadfa_cli.sim import simulate
from eadfa_cli.world import load_world

PAPER = ["paper-20x20-s1", "paper-20x20-s2", "paper-30x30-s1", "paper-30x30-s2"]


def metrics(name, planner):
    scn, _, grid = load_world(name, [f'planner="{planner}"', "obstacles=[]"], {})
    return simulate(scn, grid).metrics


@pytest.mark.parametrize("name", PAPER)
def test_ea_dfa_reaches_every_static_paper_map_without_contact(name):
    m = metrics(name, "ea-dfa")
    assert m.outcome == "reached"
    assert m.collisions.static == 0 and m.min_gap > 0
    assert m.length < 1.2 * m.global_length


def test_dwa_is_trapped_in_the_cup_of_20x20_s1():
    assert metrics("paper-20x20-s1", "dwa").outcome in ("deadlock", "no_progress")


def test_dwa_reaches_20x20_s2_on_a_path_at_least_10_percent_longer():
    dwa, ea = metrics("paper-20x20-s2", "dwa"), metrics("paper-20x20-s2", "ea-dfa")
    assert dwa.outcome == "reached"
    assert dwa.length >= 1.10 * ea.length


# --- the complete scenarios, moving obstacles included (issue 3's single-run acceptance) ---

def full(name, planner, seed=None, *sets):
    scn, _, grid = load_world(name, [f'planner="{planner}"', *sets], {})
    return simulate(scn, grid, seed=seed).metrics


@pytest.mark.parametrize("name", PAPER)
def test_ea_dfa_reaches_every_complete_paper_scenario(name):
    m = full(name, "ea-dfa")
    assert m.outcome == "reached"
    assert m.collisions.static == 0


@pytest.mark.parametrize("name", PAPER)
def test_ea_dfa_plus_reaches_every_complete_paper_scenario_without_contact(name):
    m = full(name, "ea-dfa+")
    assert m.outcome == "reached"
    assert m.collisions.static == 0 and m.collisions.dynamic == 0
    assert m.min_gap > 0


def test_dwa_shows_the_papers_direction_on_the_complete_scenarios():
    assert full("paper-20x20-s1", "dwa").outcome in ("deadlock", "no_progress")
    dwa, ea = full("paper-20x20-s2", "dwa"), full("paper-20x20-s2", "ea-dfa")
    assert dwa.outcome == "reached" and dwa.length >= 1.10 * ea.length
    for name in ("paper-30x30-s1", "paper-30x30-s2"):
        assert full(name, "dwa").collisions.dynamic >= 1, name


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_ea_dfa_plus_passes_jittered_30x30_s2_cleanly(seed):
    m = full("paper-30x30-s2", "ea-dfa+", seed, "sim.jitter=true")
    assert m.outcome == "reached"
    assert m.collisions.dynamic == 0 and m.collisions.static == 0
