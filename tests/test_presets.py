"""Planner presets as data (configs/planners/NAME.toml): what each switches (SPEC §5), where they
sit in the resolution order, and that an installed package ships them."""

from __future__ import annotations

import fnmatch
import re
import tomllib

import pytest
from conftest import ROOT

from eadfa_cli.bundled import bundled_planners
from eadfa_cli.config import LocalPlannerConfig
from eadfa_cli.errors import ConfigError
from eadfa_cli.loading import load_scenario, planner_preset

# SPEC §5: the traditional DWA, the paper's method (its four improvements), and ours
PIECES = {
    "dwa": {"guidance": "target", "weighting": "fixed", "saturation": False, "dynamic_obstacles": "ignore",
            "initial_heading": "fixed", "replan": False},
    "ea-dfa": {"guidance": "path", "weighting": "adaptive-2", "saturation": True, "dynamic_obstacles": "current",
               "initial_heading": "path", "replan": False},
    "ea-dfa+": {"guidance": "path", "weighting": "adaptive-2", "saturation": True,
                "dynamic_obstacles": "predictive", "initial_heading": "path", "replan": True,
                "goal_visibility": True, "turn_in_place_deg": 90.0, "replan_around_obstacles": True,
                "max_replans": 5, "face_goal_deg": 45.0, "brake_for_oncoming": False,
                "goal_visibility_near": True, "weights": {"progress": 0.1}},
}


def test_the_planners_are_the_files():
    assert list(bundled_planners()) == ["dwa", "ea-dfa", "ea-dfa+"]


@pytest.mark.parametrize("name", sorted(PIECES))
def test_each_preset_switches_exactly_its_pieces(name):
    preset = planner_preset(name)
    assert list(preset) == ["local_planner"]
    assert preset["local_planner"] == PIECES[name]
    lp = load_scenario(None, [f'planner="{name}"'])[0].local_planner
    for key, value in PIECES[name].items():
        if key != "weights":
            assert getattr(lp, key) == value, key
    # the paper's three weights stay default.toml's; ea-dfa+ adds its progress term to them
    paper = {"heading": 0.05, "safety": 0.1, "velocity": 0.2}
    assert lp.weights == {**paper, **PIECES[name].get("weights", {})} and lp.safety_form == "guarded"


@pytest.mark.parametrize("name", sorted(PIECES))
def test_every_preset_key_is_a_local_planner_key_with_a_comment(name):
    lines = [ln for ln in bundled_planners()[name].read_text(encoding="utf-8").splitlines()
             if ln.strip() and not ln.lstrip().startswith("#") and not ln.startswith("[")]
    assert len(lines) == len(PIECES[name])
    for ln in lines:
        key = ln.split("=", 1)[0].strip()
        assert key in LocalPlannerConfig.model_fields, key
        assert "#" in ln.split("=", 1)[1], f"{name}: {key} has no comment"


def test_no_planner_named_means_ea_dfa():
    scn, raw = load_scenario()
    assert scn.planner == "ea-dfa" and scn.local_planner.dynamic_obstacles == "current"
    assert raw["_sources"]["local_planner.dynamic_obstacles"].endswith("ea-dfa.toml")


def test_resolution_order_default_preset_scenario_extra_set(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('planner = "dwa"\n[local_planner]\nsaturation = true\nweighting = "adaptive-3"\n'
                 'k_sat = 3.0\n', encoding="utf-8")
    scn, raw = load_scenario(str(f), ['local_planner.k_sat=4.0'], {"local_planner": {"weighting": "adaptive-1",
                                                                                      "k_sat": 5.0}})
    lp = scn.local_planner
    assert lp.guidance == "target"           # the dwa preset, over default.toml's "path"
    assert lp.saturation is True             # the scenario, over the preset's false
    assert lp.weighting == "adaptive-1"      # extra, over the scenario
    assert lp.k_sat == 4.0                   # --set, over extra and the scenario
    assert lp.predict_time == 3.0            # default.toml, set by nobody else
    src = raw["_sources"]
    assert src["local_planner.guidance"].endswith("dwa.toml") and src["local_planner.saturation"] == str(f)
    assert src["local_planner.k_sat"] == "--set local_planner.k_sat=4.0"


def test_the_planner_named_last_picks_the_preset_and_the_scenario_still_wins(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('planner = "dwa"\n[local_planner]\nreplan = false\n', encoding="utf-8")
    scn, _ = load_scenario(str(f), ['planner="ea-dfa+"'])
    lp = scn.local_planner
    assert scn.planner == "ea-dfa+" and lp.dynamic_obstacles == "predictive" and lp.goal_visibility
    assert lp.replan is False  # the scenario's key sits over the preset the --set chose
    scn, _ = load_scenario(str(f), [], {"planner": "ea-dfa"})
    assert scn.local_planner.guidance == "path" and scn.local_planner.dynamic_obstacles == "current"


def test_an_unknown_planner_names_the_file_and_the_close_preset(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('planner = "ea_dfa"\n', encoding="utf-8")
    with pytest.raises(ConfigError, match=rf"^{f}: planner: .*unknown planner 'ea_dfa'; did you mean 'ea-dfa'\? "
                                          r"\(one of dwa, ea-dfa, ea-dfa\+\)"):
        load_scenario(str(f))
    with pytest.raises(ConfigError, match="unknown planner 'astar'"):
        planner_preset("astar")


def test_the_package_ships_every_bundled_config():
    """Each file under configs/ matches a package-data pattern, so a wheel installs it."""
    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    patterns = data["tool"]["setuptools"]["package-data"]["eadfa_configs"]
    files = [p.relative_to(ROOT / "configs").as_posix() for p in (ROOT / "configs").rglob("*") if p.is_file()]
    assert any(f.startswith("planners/") for f in files)
    missing = [f for f in files if not any(fnmatch.fnmatch(f, pat) and f.count("/") == pat.count("/")
                                           for pat in patterns)]
    assert missing == []


def test_a_set_key_indexes_into_a_list():
    scn, _ = load_scenario("paper-30x30-s2", ["obstacles.2.start_time=3.5",
                                              "obstacles.3.points=[[15.6, 12.0], [15.6, 13.0]]"])
    assert scn.obstacles[2].start_time == 3.5 and scn.obstacles[3].points == [(15.6, 12.0), (15.6, 13.0)]
    assert scn.obstacles[1].start_time == 0.0 and scn.obstacles[2].name == "corr-1"  # the rest as the file has it
    for bad, says in (("obstacles.8.start_time=1", "'8' is not an index of its 8 entries (0..7)"),
                      ("obstacles.first.start_time=1", "'first' is not an index"),
                      ("obstacles.2.start_tim=1", "obstacles.2.start_tim: unknown key")):
        with pytest.raises(ConfigError, match=re.escape(says)) as err:
            load_scenario("paper-30x30-s2", [bad])
        assert f"--set {bad}" in str(err.value)
