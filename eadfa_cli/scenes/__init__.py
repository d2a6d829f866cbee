"""Seeded scene generators (``eadfa scenes generate``; a scenario's ``[scene]`` table).

A generator turns a scenario and a seed into a world: the map, the start and the goal (and
moving obstacles, for the kinds that have them), always the same for the same seed, checked
passable for the scenario's robot. A scenario with a ``[scene]`` table is such a family of
worlds: run i of a sweep (seed s + i) meets scene ``scene.seed + s + i``.

Kinds: ``clutter`` (a field of small round obstacles to cross, ``clutter.py``), ``pairs``
(start/goal pairs on the scenario's own map, ``pairs.py``) and ``blocks`` (a block world with
moving squares timed against the robot's path, ``blocks.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError

from ..errors import ConfigError
from ..types import Grid


@dataclass(frozen=True)
class Scene:
    grid: Grid
    start: tuple[float, float]
    goal: tuple[float, float]
    obstacles: list[dict[str, Any]]  # ObstacleConfig tables
    info: dict[str, Any]  # what the generator did (counts, tries), for the index


def _kinds():
    from . import blocks, clutter, pairs

    return {"clutter": clutter, "pairs": pairs, "blocks": blocks}


def params_of(scn):
    """The scene's validated parameters (the generator's ``Params`` model)."""
    module = _kinds()[scn.scene.kind]
    try:
        return module.Params.model_validate(scn.scene.params)
    except ValidationError as exc:
        e = exc.errors()[0]
        key = ".".join(str(p) for p in e["loc"])
        msg = "unknown key" if e["type"] == "extra_forbidden" else e["msg"]
        raise ConfigError(f"scene.params.{key}: {msg} (the {scn.scene.kind} generator's parameters: "
                          f"{', '.join(module.Params.model_fields)})") from None


def generate(scn, seed: int, grid: Grid | None = None) -> Scene:
    """The scene of ``scn`` for run seed ``seed`` (``grid``: the scenario's own map, for kinds that
    place things on one)."""
    module = _kinds()[scn.scene.kind]
    return module.generate(scn, params_of(scn), scn.scene.seed + seed, grid)


def write_ros_map(grid: Grid, yaml_path, what: str = "scene map") -> None:
    """``grid`` as a ROS map_server map: ``NAME.pgm`` (P5, 254 free, 0 blocked, top row first)
    beside ``yaml_path`` (resolution, origin, thresholds), each written atomically."""
    from pathlib import Path

    import numpy as np

    from ..io import atomic_path, atomic_write_text

    yaml_path = Path(yaml_path)
    pgm = yaml_path.with_suffix(".pgm")
    img = np.where(grid.occ[::-1] != 0, 0, 254).astype(np.uint8)
    rows, cols = img.shape
    with atomic_path(pgm, what) as tmp:
        tmp.write_bytes(f"P5\n{cols} {rows}\n255\n".encode() + img.tobytes())
    atomic_write_text(yaml_path, f"image: {pgm.name}\nresolution: {grid.res!r}\n"
                                 f"origin: [{grid.origin[0]!r}, {grid.origin[1]!r}, 0.0]\nnegate: 0\n"
                                 "occupied_thresh: 0.65\nfree_thresh: 0.196\n", what)
