"""Messages that name the culprit (issue 15, class 8): a ``--set`` that breaks a key is named,
not the file that set the key first; a file is named with its real format; a UTF-8 byte-order
mark (as Windows editors write) is accepted in maps and configs. In this process
(``run_inprocess``); the contract of the refusals is ``bad_input_corpus.check_bad_input``.
"""

from __future__ import annotations

import json

import pytest
from bad_input_corpus import (
    OK_MAI,
    OK_TXT,
    check_bad_input,
    check_table,
    plan,
    run_cases_inprocess,
    run_inprocess,
    write_files,
)

BOM = "\ufeff"
PLAN_S = ["--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"]

CASES = [
    ("set-below-a-number", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.v_max.x=1"), 2,
     r"^--set robot\.v_max\.x=1: robot\.v_max: "),
    ("set-weight-negative", {"m.txt": OK_TXT}, plan("m.txt", "--set", "local_planner.weights.heading=-1"), 2,
     r"^--set local_planner\.weights\.heading=-1: local_planner\.weights: weight 'heading' must be a finite number"),
    ("set-below-a-string", {"m.txt": OK_TXT}, plan("m.txt", "--set", "planner.x=1"), 2, r"^--set planner\.x=1: planner"),
    ("set-below-a-list", {"m.txt": OK_TXT}, plan("m.txt", "--set", "global_planner.optimizers.x=1"), 2,
     r"^--set global_planner\.optimizers\.x=1: global_planner\.optimizers"),
    ("set-second-of-two-blamed", {"m.txt": OK_TXT},
     plan("m.txt", "--set", "robot.radius=0.3", "--set", "robot.radius=-2"), 2, r"^--set robot\.radius=-2: robot\.radius"),
    ("set-over-a-scenario-file", {"m.txt": OK_TXT, "s.toml": "[robot]\nradius = 0.3\n"},
     ["plan", "s.toml", *PLAN_S, "--set", "robot.radius.inner=1"], 2, r"^--set robot\.radius\.inner=1: robot\.radius"),
    ("scenario-file-blamed-not-default", {"m.txt": OK_TXT, "s.toml": "[robot]\nradius = -1\n"},
     ["plan", "s.toml", *PLAN_S], 2, r"^s\.toml: robot\.radius"),
    ("json-malformed-named-json", {"m.txt": OK_TXT, "s.json": '{"robot": }'}, ["plan", "s.json", *PLAN_S], 2,
     r"^s\.json: malformed JSON: Expecting value at line 1"),
    ("json-deep-named-json", {"m.txt": OK_TXT, "s.json": "[" * 100_000}, ["plan", "s.json", *PLAN_S], 2,
     r"^s\.json: JSON nested too deep"),
    ("toml-deep-named-toml", {"m.txt": OK_TXT, "s.toml": "a = " + "[" * 100_000}, ["plan", "s.toml", *PLAN_S], 2,
     r"^s\.toml: (TOML nested too deep|malformed TOML)"),
    ("toml-deep-table-named-toml", {"m.txt": OK_TXT, "s.toml": "a = " + "{b = " * 50 + "1" + "}" * 50},
     ["plan", "s.toml", *PLAN_S], 2, r"^s\.toml: TOML nested deeper than 32 levels"),
    ("yaml-malformed-named-yaml", {"m.txt": OK_TXT, "s.yaml": "robot: [\n"}, ["plan", "s.yaml", *PLAN_S], 2,
     r"^s\.yaml: malformed YAML"),
    ("json-top-level-list", {"m.txt": OK_TXT, "s.json": "[1]"}, ["plan", "s.json", *PLAN_S], 2,
     r"^s\.json: top level must be a table/mapping"),
    ("bom-then-bad-key", {"m.txt": OK_TXT, "s.toml": BOM + "[robto]\nradius = 1\n"}, ["plan", "s.toml", *PLAN_S], 2,
     r"^s\.toml: robto: unknown key; did you mean 'robot'"),
    ("bom-movingai-bad-row", {"m.map": BOM + OK_MAI.replace(".....\n", "..X..\n", 1)}, ["plan", "m.map", "--start",
                                                                                       "0.5,0.5", "--goal", "4.5,2.5"],
     2, r"m\.map: row 0 column 2: unknown terrain 'X'"),
]


def test_case_table_is_sane():
    check_table(CASES, at_least=15)


@pytest.fixture(scope="module")
def corpus_runs(tmp_path_factory):
    return run_cases_inprocess(tmp_path_factory, CASES)


@pytest.mark.parametrize("case_id, files, argv, code, pattern", [pytest.param(*c, id=c[0]) for c in CASES])
def test_bad_message(corpus_runs, case_id, files, argv, code, pattern):
    check_bad_input(corpus_runs[case_id], code, pattern)


@pytest.mark.parametrize("name, text", [
    ("m.map", BOM + OK_MAI),
    ("m.txt", BOM + OK_TXT),
    ("m.map", (BOM + OK_MAI).replace("\n", "\r\n")),
])
def test_a_map_with_a_byte_order_mark_plans(tmp_path, name, text):
    write_files(tmp_path, {name: text})
    r = run_inprocess(["plan", "--map", name, "--start", "0.5,0.5", "--goal", "4.5,2.5", "--json", "-q"], tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert (doc["map"]["cols"], doc["map"]["rows"]) == (5, 3)
    assert doc["path"][0] == [0.5, 0.5] and doc["path"][-1] == [4.5, 2.5]


@pytest.mark.parametrize("name, text", [
    ("s.toml", BOM + "[robot]\nradius = 0.25\n"),
    ("s.yaml", BOM + "robot:\n  radius: 0.25\n"),
    ("s.json", BOM + '{"robot": {"radius": 0.25}}'),
])
def test_a_config_with_a_byte_order_mark_is_read(tmp_path, name, text):
    write_files(tmp_path, {name: text, "m.txt": OK_TXT})
    r = run_inprocess(["plan", name, *PLAN_S, "--json", "-q"], tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["config"]["robot"]["radius"] == 0.25
