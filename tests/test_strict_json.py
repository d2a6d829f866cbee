"""Strict JSON (issue 15, class 5): everything eadfa writes as JSON, on stdout and in files, parses
with a strict parser (RFC 8259: no NaN, no Infinity). A non-finite number is refused where it
comes in (a config value), or written as null and counted under ``"non_finite"``.
"""

from __future__ import annotations

import json
import math

import pytest
from bad_input_corpus import OK_TXT, TINY, check_bad_input, run_cases_inprocess, run_inprocess, write_files

WALL = ".#...\n.#...\n.#...\n"


def strict(text: str):
    """json.loads that refuses NaN, Infinity and -Infinity."""
    def refuse(token):
        raise ValueError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def test_finite_json_writes_null_and_says_where():
    from eadfa_cli.io import finite_json

    doc = {"a": [1.0, math.nan, math.inf], "b": {"c": -math.inf, "d": 2}, "e": "x"}
    assert strict(finite_json(doc)) == {"a": [1.0, None, None], "b": {"c": None, "d": 2}, "e": "x",
                                        "non_finite": {"a": 2, "b.c": 1}}
    assert strict(finite_json({"a": 1.5})) == {"a": 1.5}  # nothing to say: no key added
    assert finite_json([math.nan]) == "[null]"


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """Every JSON a tiny run, plan, render, metrics and sweep write: {name: text}."""
    d = tmp_path_factory.mktemp("json")
    write_files(d, {"m.txt": OK_TXT, "w.txt": WALL, "tiny.toml": TINY,
                    "s.toml": 'name = "s"\nscenarios = ["tiny.toml"]\nruns = 2\n'})
    texts = {}
    for name, argv, code in [
        ("simulate --json", ["simulate", "tiny.toml", "-q", "--json", "--out", "r.json"], 0),
        ("render --step --json", ["render", "r.json", "--step", "5", "--json", "-q"], 0),
        ("metrics --json", ["metrics", "r.json", "--json", "-q"], 0),
        ("plan --json", ["plan", "tiny.toml", "--json", "-q"], 0),
        ("plan --json, no path", ["plan", "--map", "w.txt", "--start", "0.5,0.5", "--goal", "4.5,0.5", "--json", "-q"],
         3),
        ("sweep --format json", ["sweep", "s.toml", "--out", "o", "--jobs", "1", "-q", "--format", "json"], 0),
    ]:
        r = run_inprocess(argv, d)
        assert r.returncode == code, (name, r.stderr)
        texts[name] = r.stdout
    for f in ("r.json", "o/sweep.json", "o/cells.json"):
        texts[f] = (d / f).read_text()
    for i, line in enumerate((d / "o" / "runs.jsonl").read_text().splitlines()):
        texts[f"o/runs.jsonl line {i + 1}"] = line
    return texts


def test_every_json_written_is_strict(outputs):
    assert len(outputs) == 11
    for name, text in outputs.items():
        strict(text)  # raises on NaN / Infinity
        assert "NaN" not in text and "Infinity" not in text, name


def test_the_record_of_a_run_without_moving_obstacles_counts_its_undefined_gaps(outputs):
    rec = strict(outputs["r.json"])
    n = len(rec["steps"]["t"])
    # no moving obstacle: the gap to one is undefined at every step, written as null
    assert rec["non_finite"] == {"steps.gap_dynamic": n}
    assert rec["steps"]["gap_dynamic"] == [None] * n
    assert all(isinstance(v, float) for v in rec["steps"]["gap_static"])


NONFINITE_IN = [
    ("scenario-json-nan", {"s.json": '{"robot": {"radius": NaN}}', "m.txt": OK_TXT},
     ["plan", "s.json", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.json: robot\.radius: .*finite"),
    ("scenario-json-infinity", {"s.json": '{"sim": {"max_time": Infinity}}', "m.txt": OK_TXT},
     ["plan", "s.json", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2, r"s\.json: sim\.max_time"),
    ("scenario-yaml-inf", {"s.yaml": "robot:\n  radius: .inf\n", "m.txt": OK_TXT},
     ["plan", "s.yaml", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2, r"s\.yaml: robot\.radius"),
    ("scenario-toml-nan-obstacle", {"s.toml": '[[obstacles]]\nkind = "linear"\nstart = [1, 1]\nvelocity = [nan, 0]\n',
                                    "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.toml: obstacles\.0\.velocity"),
    ("set-minus-inf", {"m.txt": OK_TXT}, ["plan", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5",
                                          "--set", "map.origin=[-inf, 0]"], 2, r"--set map\.origin=\[-inf, 0\]: map\.origin"),
    ("sweep-base-nan", {"s.json": '{"scenarios": ["t.toml"], "base": {"robot.radius": NaN}}', "t.toml": TINY,
                        "m.txt": OK_TXT}, ["sweep", "s.json", "--out", "o"], 2, r"s\.json: cell 1 of 1 .*robot\.radius"),
    ("sweep-grid-inf", {"s.toml": 'scenarios = ["t.toml"]\n[grid]\n"local_planner.k_sat" = [1.0, inf]\n',
                        "t.toml": TINY, "m.txt": OK_TXT}, ["sweep", "s.toml", "--out", "o"], 2,
     r"s\.toml: cell 2 of 2 .*local_planner\.k_sat"),
]


@pytest.fixture(scope="module")
def nonfinite_runs(tmp_path_factory):
    return run_cases_inprocess(tmp_path_factory, NONFINITE_IN)


@pytest.mark.parametrize("case_id, files, argv, code, pattern", [pytest.param(*c, id=c[0]) for c in NONFINITE_IN])
def test_non_finite_input_is_refused(nonfinite_runs, case_id, files, argv, code, pattern):
    check_bad_input(nonfinite_runs[case_id], code, pattern)
