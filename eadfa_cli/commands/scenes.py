"""Generate seeded scenes as scenario files: a benchmark suite of your own (docs/scenes.md).

Examples:

  # 100 clutter fields for a Jackal
  eadfa scenes generate --kind clutter --count 100 --out suite/ --robot jackal

  # 200 block worlds, moving squares and discs timed against the path
  eadfa scenes generate --kind blocks --count 200 --seed 2000 --out blocks/ --set 'scene.params.shapes=["square","disc"]'

  # 50 start/goal pairs on your own map
  eadfa scenes generate --kind pairs --map office.yaml --count 50 --out office-pairs/

  # run one: every file is a plain scenario
  eadfa simulate suite/clutter-0007.json

Each scene i (seed + i) is written as DIR/KIND-NNNN.json, a scenario with its start, goal and obstacles, beside its map (a ROS map, NAME.yaml + NAME.pgm, for a generated map), and DIR/index.json lists them with what the generator did. Exit codes: 0 written, 2 bad input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..io import finite_json
from ._common import Quiet, Verbose, complete

KINDS = ("clutter", "pairs", "blocks")


def generate(
    kind: Annotated[str | None, typer.Option(metavar="KIND", help=f"Required: the generator, {' | '.join(KINDS)} "
                                                                  "(docs/scenes.md, docs/dynamic-scenes.md).")] = None,
    out: Annotated[str | None, typer.Option(metavar="DIR", help="Folder to write the suite to (created; must "
                                                                "not hold a suite yet).")] = None,
    count: Annotated[int, typer.Option(min=1, max=100_000, metavar="N", help="Scenes to write.")] = 10,
    seed: Annotated[int, typer.Option(min=0, metavar="N", help="Scene i uses seed + i.")] = 0,
    scenario: Annotated[str | None, typer.Option(metavar="SCENARIO", autocompletion=complete("scenarios"),
                                                 help="Start from this scenario, bundled (see --list) or a "
                                                      "file: its planner, robot, sim settings.")] = None,
    map_file: Annotated[str | None, typer.Option("--map", metavar="FILE", help="The map to place start/goal "
                                                                               "pairs on (kind pairs).")] = None,
    robot: Annotated[str | None, typer.Option(metavar="NAME", autocompletion=complete("robots"),
                                              help="A bundled robot model (see `eadfa robots`); the gaps and "
                                                   "the passability check are for it.")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", metavar="KEY=VALUE",
                                                   help="Override any config key, e.g. "
                                                        "scene.params.density=0.1 (repeatable).")] = None,
    list_: Annotated[bool, typer.Option("--list", help="List the bundled scenarios and exit.")] = False,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> int:
    """Write seeded scenes as scenario files plus an index."""

    from ..errors import ConfigError
    from ..io import atomic_write_text, check_output_dir
    from ..scenes import write_ros_map
    from ..world import prepare_scenario, scene_world
    from ._common import info, prepare_kernels, print_list, set_verbosity, wrote
    from .robots import robot_override

    set_verbosity(quiet, verbose)
    if list_:
        return print_list("scenarios")
    for opt, val in (("--kind", kind), ("--out", out)):
        if val is None:
            raise ConfigError(f"missing option {opt} (see eadfa scenes generate --help)")
    if kind not in KINDS:
        raise ConfigError(f"unknown scene kind {kind!r} (one of {', '.join(KINDS)})", source="--kind")
    folder = Path(out)
    if (folder / "index.json").exists():
        raise ConfigError(f"{folder / 'index.json'} exists: choose another --out", source="--out")
    check_output_dir(folder, "--out", ("index.json",), "scenes output")
    extra: dict = {"scene": {"kind": kind, "seed": seed}}
    if map_file:
        extra["map"] = {"file": str(Path(map_file).resolve())}
    scn, raw = prepare_scenario(scenario, robot_override(robot) + list(set_ or []), extra)
    from ..warmup import units_for

    info(f"{count} {kind} scenes from seed {seed}: scenario {scn.name}, robot {scn.robot.model}")
    prepare_kernels(units_for(scn))
    created = not folder.exists()
    folder.mkdir(parents=True, exist_ok=True)
    new_files: list[Path] = []  # written by this command where nothing was: removed if it fails

    def claim(*paths: Path) -> None:
        new_files.extend(p for p in paths if not p.exists() and not p.is_symlink())

    base = None
    index = []
    try:
        for i in range(count):
            world = scene_world(scn, raw, i, base)
            base = world.grid if kind == "pairs" else None  # the same map for every pair
            name = f"{kind}-{i:04d}"
            doc = world.scenario.model_dump(mode="json", exclude={"scene"})
            doc.update(name=name, description=f"scene {seed + i} of the {kind} generator ({scn.name})")
            if kind != "pairs":
                claim(folder / f"{name}.yaml", folder / f"{name}.pgm")
                write_ros_map(world.grid, folder / f"{name}.yaml")
                doc["map"] = {**doc["map"], "file": f"{name}.yaml", "format": "ros", "resolution": None}
            claim(folder / f"{name}.json")
            atomic_write_text(folder / f"{name}.json", finite_json(doc, indent=1), "scene")
            index.append({"file": f"{name}.json", "scene_seed": seed + i, **world.raw["_scene"]})
        atomic_write_text(folder / "index.json", finite_json({"kind": kind, "seed": seed, "count": count,
                                                             "scenes": index}, indent=1), "index")
    except BaseException:  # an error, Ctrl-C: no suite without its index, nothing of it left behind
        for p in new_files:
            p.unlink(missing_ok=True)
        if created:
            try:
                folder.rmdir()
            except OSError:
                pass
        raise
    maps = "" if kind == "pairs" else ", each with its ROS map NAME.yaml + NAME.pgm"
    last = "" if count == 1 else f" … {kind}-{count - 1:04d}.json"
    wrote(f"{folder / f'{kind}-0000.json'}{last}", f"{count} scenes{maps}")
    wrote(folder / "index.json", "the index")
    return 0
