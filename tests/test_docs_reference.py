"""The reference pages (docs/reference/cli.md, config.md, plugins.md) are generated from the code by
docs/gen_reference.py: the committed pages must be what it writes today, and they must cover every
command, every option, every config key and every built-in plugin."""

from __future__ import annotations

import difflib
import os
import re
import subprocess
import sys

import pytest
import typer.main
from conftest import ROOT
from pydantic import BaseModel

from eadfa_cli import config, registry
from eadfa_cli.cli import app
from eadfa_cli.scenes import blocks, clutter, pairs
from eadfa_cli.sweep import SweepConfig

sys.path.append(str(ROOT / "docs"))
import gen_reference  # noqa: E402
from refgen.config import split_unit  # noqa: E402
from refgen.markdown import escape  # noqa: E402

# every table of a scenario file -> its model: written out here, not taken from the generator
SECTIONS = {"": config.Scenario, "map.": config.MapConfig, "robot.": config.RobotConfig,
            "global_planner.": config.GlobalPlannerConfig,
            "global_planner.instances.NAME.": config.OptimizerInstance,
            "local_planner.": config.LocalPlannerConfig, "sim.": config.SimConfig,
            "obstacles.N.": config.ObstacleConfig, "scene.": config.SceneConfig, "recovery.": config.RecoveryConfig,
            "plugins.": config.PluginsConfig}
OTHER_MODELS = (clutter.Params, pairs.Params, blocks.Params, SweepConfig)


@pytest.fixture(scope="module")
def pages() -> dict[str, str]:
    return gen_reference.render()


def _section(page: str, heading: str) -> str:
    """The text under ``heading`` up to the next heading of the same or a higher level."""
    level = len(heading.split(" ", 1)[0])
    body = page.index(heading + "\n") + len(heading) + 1
    fenced, pos = False, body
    for line in page[body:].splitlines(keepends=True):
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and re.match(rf"#{{1,{level}}} ", line):  # a '# comment' in a code block is no heading
            return page[body:pos]
        pos += len(line)
    return page[body:]


def _row(page: str, key: str) -> list[str]:
    m = re.search(r"^\| `" + re.escape(key) + r"` \|(.*)\|$", page, re.M)
    assert m, f"no row for {key}"
    return [c.strip() for c in m.group(1).split(" | ")]


def test_the_committed_pages_are_what_the_generator_writes(pages):
    stale = gen_reference.stale(pages)
    diff = []
    for name in stale:
        path = gen_reference.OUT / name
        old = path.read_text(encoding="utf-8").splitlines() if path.is_file() else []
        diff += list(difflib.unified_diff(old, pages[name].splitlines(), f"committed {name}", "generated", n=0,
                                          lineterm=""))[:20]
    assert not stale, (f"docs/reference/{', '.join(stale)} out of date: run python docs/gen_reference.py\n"
                       + "\n".join(diff))


def test_check_passes_whatever_the_hash_seed():
    """``python docs/gen_reference.py --check`` (what CI runs) in a fresh interpreter with another
    string-hash seed: nothing in the pages may follow the order of a set."""
    env = {**os.environ, "PYTHONHASHSEED": "12345", "COLUMNS": "50"}
    done = subprocess.run([sys.executable, str(ROOT / "docs" / "gen_reference.py"), "--check"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr


def test_stale_names_a_missing_or_edited_page(pages, tmp_path):
    for name, text in pages.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    assert gen_reference.stale(pages, tmp_path) == []
    (tmp_path / "cli.md").write_text(pages["cli.md"] + "hand edit\n", encoding="utf-8")
    (tmp_path / "plugins.md").unlink()
    assert gen_reference.stale(pages, tmp_path) == ["cli.md", "plugins.md"]


def test_the_pages_do_not_depend_on_the_terminal(pages, monkeypatch):
    monkeypatch.setenv("COLUMNS", "40")
    monkeypatch.setenv("FORCE_COLOR", "1")
    assert gen_reference.PAGES["cli.md"]() == pages["cli.md"]
    for name, text in pages.items():
        assert "\x1b" not in text and "\r" not in text, name
        # the docs are for users, who have the repository and nothing outside it
        assert "SPEC" not in text and "shared/" not in text, name


def test_every_model_of_the_config_module_has_its_section():
    # the models defined in the config modules (config_local holds the local planner's)
    modules = {config.__name__, f"{config.__package__}.config_local"}
    models = {cls for cls in vars(config).values()
              if isinstance(cls, type) and issubclass(cls, BaseModel) and cls.__module__ in modules
              and cls is not config._Model}
    assert models == set(SECTIONS.values())


@pytest.mark.parametrize("model", [*SECTIONS.values(), *OTHER_MODELS], ids=lambda m: f"{m.__module__}.{m.__name__}")
def test_every_field_has_a_description(model):
    assert [n for n, f in model.model_fields.items() if not (f.description or "").strip()] == []


def test_every_config_key_has_a_row(pages):
    page = pages["config.md"]
    for prefix, model in SECTIONS.items():
        for name in model.model_fields:
            _row(page, prefix + name)
    for model in (clutter.Params, pairs.Params, blocks.Params):
        for name in model.model_fields:
            _row(page, "scene.params." + name)
    sweep = _section(page, "## Sweep files")
    for name in SweepConfig.model_fields:
        _row(sweep, name)


def test_config_rows_carry_type_default_unit_range(pages):
    page = pages["config.md"]
    # columns: type, default, unit, allowed, description; values from config.py and configs/default.toml
    assert _row(page, "local_planner.dt")[:4] == ["float", "`0.1`", "s", "> 0 and ≤ 1.0"]
    assert _row(page, "robot.w_max_deg")[:4] == ["float", "`40.0`", "deg/s", "> 0 and ≤ 720"]
    assert _row(page, "sim.jitter_speed")[:4] == ["float", "`0.05`", "fraction", "≥ 0 and < 1"]
    assert _row(page, "map.format")[3] == '`"auto"`, `"text"`, `"image"`, `"ros"`, `"movingai"`'
    assert _row(page, "obstacles.N.kind")[1] == "required"
    assert _row(page, "local_planner.turn_in_place_deg")[1:3] == ["unset", "deg"]
    # the defaults a scenario starts from: configs/default.toml's instances, not the model's empty table
    assert _row(page, "global_planner.instances")[1] == "`once`, `twice`, `thrice`, `los`"
    assert _row(page, "local_planner.weights")[1] == "`{ heading = 0.05, safety = 0.1, velocity = 0.2 }`"
    assert _row(_section(page, "## Sweep files"), "scenarios")[1:4] == ["required", "", "at least 1 entry"]
    presets = _section(page, "## Planner presets")
    assert _row(presets, "local_planner.dynamic_obstacles") == ['`"ignore"`', '`"current"`', '`"predictive"`']


def test_the_units_are_those_of_default_toml():
    """A key whose comment in configs/default.toml starts with a unit has that unit in its
    description (and so in the reference), commented-out keys included."""
    units = sorted({"m", "s", "m/s", "m/s^2", "deg", "deg/s", "deg/s^2", "1/m", "cells", "fraction", "degrees",
                    "m per cell"}, key=len, reverse=True)
    table, checked = "", 0
    for line in (ROOT / "configs" / "default.toml").read_text(encoding="utf-8").splitlines():
        header = re.match(r"^#?\s*\[\[?([\w.]+)\]\]?", line)
        if header:
            table = header.group(1)
            continue
        m = re.match(r"^#?\s*(\w+)\s*=[^#]*#\s*(.*)$", line)
        prefix = {"obstacles": "obstacles.N."}.get(table, f"{table}." if table else "")
        if not m or prefix not in SECTIONS:
            continue
        key, comment = m.groups()
        word = next((u for u in units if re.match(re.escape(u) + r"([ ,;:(]|$)", comment)), None)
        if word:
            description = SECTIONS[prefix].model_fields[key].description
            assert split_unit(description)[0] == {"degrees": "deg"}.get(word, word), f"{prefix}{key}: {description}"
            checked += 1
    assert checked >= 44  # today 34 keys set in default.toml and 10 commented out there carry a unit


def _commands(cmd, path):
    yield path, cmd
    for name, sub in getattr(cmd, "commands", {}).items():
        yield from _commands(sub, f"{path} {name}")


def test_every_command_and_option_is_in_cli_md(pages):
    page = pages["cli.md"]
    found = list(_commands(typer.main.get_command(app), "eadfa"))
    assert {p for p, _ in found} >= {"eadfa", "eadfa plan", "eadfa simulate", "eadfa sweep", "eadfa scenes generate"}
    for path, cmd in found:
        section = _section(page, f"## {path}")
        for p in cmd.params:
            if getattr(p, "hidden", False):
                continue
            names = p.opts + p.secondary_opts if p.param_type_name == "option" else [p.metavar or p.name.upper()]
            for name in names:
                assert f"`{name}`" in section, f"{path}: {name}"
        assert "`-h`, `--help`" in section, path


def test_cli_rows_carry_type_and_default(pages):
    simulate = _section(pages["cli.md"], "## eadfa simulate")
    assert _row(simulate, "--stride")[:2] == ["integer, ≥ 1", "`5`"]
    assert _row(simulate, "--fps")[:2] == ["number, ≥ 0.5 and ≤ 60", "`10.0`"]
    assert _row(simulate, "--json")[:2] == ["flag", "off"]
    assert _row(simulate, "--set")[0] == "text, repeatable"
    assert "Usage: `eadfa simulate [OPTIONS] [SCENARIO]`" in simulate
    # --kind is checked by the command (so that --list runs without it); its help says it is required
    assert _row(_section(pages["cli.md"], "## eadfa scenes generate"), "--kind")[2].startswith("Required")
    assert "Usage: `eadfa report [OPTIONS] DIR...`" in pages["cli.md"]


def test_every_builtin_plugin_and_parameter_is_in_plugins_md(pages):
    page = pages["plugins.md"]
    shipped = [(k, n, c) for k, t in registry.available().items() for n, c in t.items()
               if c.__module__.startswith("eadfa_plugins.")]
    assert {k for k, _, _ in shipped} == set(registry.KINDS)
    for kind, name, cls in shipped:
        section = _section(page, f"### {kind} `{name}`")
        for pname in cls.Params.model_fields:
            _row(section, pname)
        for out in getattr(cls, "outputs", ()):
            _row(section, out.name)
    assert _row(_section(page, "### weighting `adaptive-2`"), "k")[:2] == ["float", "`2.0`"]
    assert _row(_section(page, "### metric `efficiency`"), "reference_speed")[1:3] == ["the run's `v_max`", "m/s"]


def test_markdown_escaping():
    assert escape("A* <x> | `a|b` _x and a_b", cell=True) == "A\\* &lt;x> \\| `a|b` \\_x and a_b"
    assert escape("``eadfa simulate --out RUN.json``", cell=False) == "`eadfa simulate --out RUN.json`"
    assert escape("two\nlines", cell=True) == "two lines"
    assert split_unit("m/s; the highest speed") == ("m/s", "the highest speed")
    assert split_unit("m per cell, the map's resolution") == ("m per cell", "the map's resolution")
    assert split_unit("m/s (linear)") == ("m/s", "(linear)")
    assert split_unit("metres matter") == ("", "metres matter")
