"""The ``blocks`` scene generator: the same seed gives the same files, the free space is one
region, the passability check refuses a scene the robot cannot get through, no moving obstacle
crosses a wall, and ``eadfa scenes generate --kind blocks`` writes its suite or refuses with exit 2."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from eadfa_cli.footprint import footprint_of
from eadfa_cli.loading import load_scenario
from eadfa_cli.scenes import generate
from eadfa_cli.scenes.blocks import _robot_free, one_region, passable
from eadfa_cli.scenes.lanes import polyline_clear, swept_clear
from eadfa_cli.scenes.movers import Mover
from eadfa_cli.types import Grid

SMALL = ["scene.params.size=16", "scene.params.min_distance=10", "scene.params.obstacles_min=4",
         "scene.params.obstacles_max=4"]


def blocks_scenario(*overrides):
    scn, _ = load_scenario(None, [*SMALL, *overrides], {"scene": {"kind": "blocks", "seed": 0}})
    return scn


def travel_of(table) -> list[tuple[float, float]]:
    """The polyline an obstacle table's centre covers (linear: from its start to where it stops)."""
    if table["kind"] == "linear":
        return [tuple(table["start"]), tuple(table["stop_at"])]
    return [tuple(p) for p in table["points"]]


def test_a_scene_is_the_same_for_the_same_seed_and_keeps_its_promises():
    scn = blocks_scenario()
    inscribed = footprint_of(scn.robot).inscribed
    for seed in (0, 1):
        a, b = generate(scn, seed), generate(scn, seed)
        assert np.array_equal(a.grid.occ, b.grid.occ) and a.start == b.start and a.obstacles == b.obstacles
        assert one_region(_robot_free(a.grid.occ, a.grid.res, inscribed))  # one connected free space
        assert math.dist(a.start, a.goal) >= 10.0
        assert len(a.obstacles) == 4 and len({o["name"].rsplit("-", 1)[0] for o in a.obstacles}) == 4  # one per kind
        for o in a.obstacles:  # no moving obstacle touches a wall on its way
            assert polyline_clear(a.grid, travel_of(o), 0.5 * o["size"])
    assert generate(scn, 1).obstacles != generate(scn, 0).obstacles


def test_discs_replace_squares_of_the_same_diameter():
    scene = generate(blocks_scenario('scene.params.shapes=["disc"]'), 0)
    assert {o["shape"] for o in scene.obstacles} == {"disc"} and {o["radius"] for o in scene.obstacles} == {0.4}


def test_one_region():
    free = np.ones((3, 5), bool)
    assert one_region(free)
    free[:, 2] = False  # a wall down the middle: two regions
    assert not one_region(free)
    assert not one_region(np.zeros((2, 2), bool))


def corridor() -> Grid:
    """12 x 4 m at 1 m, walled: a corridor 2 m wide (y 1-3) from x 1 to x 11."""
    occ = np.zeros((4, 12), np.uint8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 1
    return Grid(occ=occ, res=1.0)


def test_passable_refuses_a_square_parked_mid_corridor():
    scn = blocks_scenario()  # the paper's robot: 0.8 m across
    grid, start, goal = corridor(), (1.5, 2.0), (10.5, 2.0)
    # a 0.8 m square parked at (6, 2) leaves 0.6 m on either side
    parked = Mover({"name": "stopper-1", "size": 0.8}, [(6.0, 2.9), (6.0, 2.0)], rests=[(6.0, 2.0)])
    assert not passable(scn, grid, start, goal, [parked], 0.25)
    # the same square only passing through (it never stands there) leaves the way open
    passing = Mover({"name": "crosser-1", "size": 0.8}, [(6.0, 2.9), (6.0, 2.0)])
    assert passable(scn, grid, start, goal, [passing], 0.25)
    # an oncoming shuttle counts at every point of its lane: here it fills the corridor's middle
    shuttle = Mover({"name": "oncoming-1", "size": 0.8}, [(8.0, 2.0), (4.0, 2.0)], passes=[(6.0, 2.0)])
    assert not passable(scn, grid, start, goal, [shuttle], 0.25)


def test_swept_square_is_exact_against_the_walls():
    occ = np.zeros((10, 10), np.uint8)
    occ[5, 5] = 1  # the cell [5, 6] x [5, 6]; a square of half side 0.4 touches it with its centre in [4.6, 6.4]^2
    grid = Grid(occ=occ, res=1.0)
    assert not swept_clear(grid, (3.0, 3.0), (8.0, 8.0), 0.4)  # straight through
    assert swept_clear(grid, (3.0, 3.0), (8.0, 3.0), 0.4)
    # y = x + 1.9 meets the grown box only if x >= 4.6 and x <= 4.5: never, though its bounding box overlaps the cell
    assert swept_clear(grid, (3.0, 4.9), (4.8, 6.7), 0.4)
    assert not swept_clear(grid, (3.0, 4.7), (4.8, 6.5), 0.4)  # y = x + 1.7: inside it for x in [4.6, 4.7]
    assert not swept_clear(grid, (0.3, 3.0), (2.0, 3.0), 0.4)  # leaves the map


def test_cli_writes_a_suite_and_the_same_seed_writes_the_same_files(cli, tmp_path):
    args = ["scenes", "generate", "--kind", "blocks", "--count", "2", "--seed", "7", "-q",
            *[a for s in SMALL for a in ("--set", s)]]
    for name in ("a", "b"):
        code, _, err = cli(*args, "--out", str(tmp_path / name))
        assert code == 0, err
    a = tmp_path / "a"
    assert sorted(p.name for p in a.iterdir()) == ["blocks-0000.json", "blocks-0000.pgm", "blocks-0000.yaml",
                                                   "blocks-0001.json", "blocks-0001.pgm", "blocks-0001.yaml",
                                                   "index.json"]
    index = json.loads((a / "index.json").read_text())
    assert index["kind"] == "blocks" and [s["scene_seed"] for s in index["scenes"]] == [7, 8]
    assert all(s["obstacles"] == 4 for s in index["scenes"])
    for p in a.iterdir():
        assert p.read_bytes() == (tmp_path / "b" / p.name).read_bytes(), p.name
    scene = json.loads((a / "blocks-0001.json").read_text())
    assert scene["map"]["file"] == "blocks-0001.yaml" and len(scene["obstacles"]) == 4


@pytest.mark.parametrize("bad,names", [
    (["scene.params.obstacles_min=5", "scene.params.obstacles_max=2"], "obstacles_max"),
    (['scene.params.shapes=["hexagon"]'], "scene.params.shapes"),
    (["scene.params.speed_min=-1"], "scene.params.speed_min"),
])
def test_cli_refuses_bad_parameters_in_one_line(cli, tmp_path, bad, names):
    out = tmp_path / "suite"
    code, _, err = cli("scenes", "generate", "--kind", "blocks", "--count", "2", "--out", str(out),
                       *[a for s in bad for a in ("--set", s)])
    assert code == 2 and len(err.strip().splitlines()) == 1 and names in err, err
    assert not (out / "index.json").exists()


def test_a_suite_that_fails_part_way_leaves_nothing_behind(cli, tmp_path, monkeypatch):
    """A generator error at the third scene (or Ctrl-C): the two scenes already written go, and the
    folder this command made; a file that was there before stays."""
    import eadfa_cli.world as world
    from eadfa_cli.errors import ConfigError

    real = world.scene_world

    def fails_at_2(scn, raw, i, base=None):
        if i == 2:
            raise ConfigError("scene 2: cannot be drawn")
        return real(scn, raw, i, base)

    monkeypatch.setattr(world, "scene_world", fails_at_2)
    args = ["scenes", "generate", "--kind", "blocks", "--count", "4", "--seed", "7", "-q",
            *[a for s in SMALL for a in ("--set", s)]]
    code, _, err = cli(*args, "--out", str(tmp_path / "new"))
    assert code == 2 and "scene 2: cannot be drawn" in err, err
    assert not (tmp_path / "new").exists()
    kept = tmp_path / "old"
    kept.mkdir()
    (kept / "notes.txt").write_text("mine")
    code, _, err = cli(*args, "--out", str(kept))
    assert code == 2, err
    assert sorted(p.name for p in kept.iterdir()) == ["notes.txt"]
