"""Corrupt artefacts (issue 15, class 4): a run record for ``render``/``metrics`` and a sweep folder
for ``report``/``sweep --resume`` that are broken in every way a disk, an editor or another
program breaks them. Each is exit 2 and one line naming the file and the key, nothing written.
A garbage line in the middle of runs.jsonl costs only that line.

The record is a real one (``simulate --out`` of a 5 x 3 m map), mutated; the cases run in this
process (``run_inprocess``).
"""

from __future__ import annotations

import copy
import json

import pytest
from bad_input_corpus import (
    DIR,
    FIFO,
    OK_TXT,
    TINY,
    Sparse,
    check_bad_input,
    check_table,
    run_cases_inprocess,
    run_inprocess,
    write_files,
)

SWEEP = 'name = "s"\nscenarios = ["tiny.toml"]\nruns = 2\n'


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A real run record and a real sweep folder (2 runs) of the tiny scenario."""
    folder = tmp_path_factory.mktemp("made")
    write_files(folder, {"m.txt": OK_TXT, "tiny.toml": TINY, "s.toml": SWEEP})
    r = run_inprocess(["simulate", "tiny.toml", "-q", "--json", "--out", "r.json"], folder)
    assert r.returncode == 0, r.stderr
    r = run_inprocess(["sweep", "s.toml", "--out", "o", "--jobs", "1", "-q", "--format", "json"], folder)
    assert r.returncode == 0, r.stderr
    rec = json.loads((folder / "r.json").read_text())
    return {"record": rec, "sweep_json": (folder / "o" / "sweep.json").read_text(),
            "runs": (folder / "o" / "runs.jsonl").read_text().splitlines(keepends=True), "map": OK_TXT}


def _mutated(rec, path, value):
    """``rec`` with the dotted ``path`` set to ``value`` (``DELETE``: removed)."""
    doc = copy.deepcopy(rec)
    *parents, last = path.split(".")
    node = doc
    for p in parents:
        node = node[int(p)] if isinstance(node, list) else node[p]
    if value is DELETE:
        del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return doc


DELETE = object()
# (id, dotted key, new value, regex); the record is r.json, rendered with --plot p.png
RECORD_EDITS = [
    ("no-steps", "steps", DELETE, r"the record has no steps table"),
    ("steps-a-list", "steps", [1, 2], r"the record has no steps table"),
    ("no-steps-x", "steps.x", DELETE, r"the record lacks steps\.x"),
    ("steps-x-strings", "steps.x", ["a", "b"], r"steps\.x is not a list of finite numbers"),
    ("steps-v-null", "steps.v.3", None, r"steps\.v is not a list of finite numbers"),
    ("steps-extra-strings", "steps.gap_static", "abc", r"steps\.gap_static is not a list of numbers"),
    ("steps-w-bool", "steps.w.0", True, r"steps\.w is not a list of finite numbers"),
    ("steps-theta-nested", "steps.theta", [[1, 2]], r"steps\.theta is not a list of finite numbers"),
    ("steps-y-short", "steps.y", [0.5], r"steps\.y has 1 values where steps\.t has"),
    ("steps-empty", "steps", {k: [] for k in ("t", "x", "y", "theta", "v", "w")}, r"the record has no step"),
    ("steps-t-number", "steps.t", 5, r"steps\.t is not a list"),
    ("no-obstacles", "obstacles", DELETE, r"the record lacks obstacles"),
    ("obstacles-strings", "obstacles", "abc", r"obstacles is not a list of numbers|obstacles must be"),
    ("obstacles-wrong-shape", "obstacles", [[1, 2, 3]], r"obstacles must be \d+ lists of \[x, y\] centres"),
    ("obstacle-sizes-strings", "obstacle_sizes", ["x"], r"obstacle_sizes is not a list of numbers"),
    ("no-global-paths", "global_paths", DELETE, r"the record lacks global_paths"),
    ("global-paths-empty", "global_paths", [], r"global_paths must be a non-empty list"),
    ("global-path-points-3d", "global_paths.0", [[1, 2, 3]], r"global_paths\.0 is not a list of (numbers|\[x, y\] points)"),
    ("global-path-strings", "global_paths.0", "abc", r"global_paths\.0 is not a list of (numbers|\[x, y\] points)"),
    ("events-not-list", "events", {"a": 1}, r"events must be a list of objects with a kind"),
    ("event-without-kind", "events", [{"t": 1}], r"events must be a list of objects with a kind"),
    ("no-seed", "seed", DELETE, r"seed must be an integer >= 0, got None"),
    ("seed-string", "seed", "7", r"seed must be an integer >= 0, got '7'"),
    ("seed-negative", "seed", -3, r"seed must be an integer >= 0, got -3"),
    ("seed-float", "seed", 1.5, r"seed must be an integer"),
    ("no-map-file", "map_file", DELETE, r"map_file must be the map's path"),
    ("map-file-number", "map_file", 3, r"map_file must be the map's path"),
    ("no-config", "config", DELETE, r"the record has no config table"),
    ("config-a-list", "config", [1], r"the record has no config table"),
    ("config-bad-radius", "config.robot.radius", -1, r"config: robot\.radius: .*greater than 0"),
    ("config-unknown-key", "config.robot.radiuss", 1, r"config: robot\.radiuss: unknown key"),
    ("config-bad-planner", "config.planner", "ea-dfx", r"config: planner: unknown planner 'ea-dfx'"),
    ("config-huge-time", "config.sim.max_time", 1e300, r"config: sim\.max_time"),
    ("format-missing", "format", DELETE, r"not an eadfa run record"),
    ("format-other", "format", "eadfa-run/99", r"not an eadfa run record \(expected format 'eadfa-run/1'"),
]


def record_cases(made_record) -> list:
    out = []
    for cid, path, value, pattern in RECORD_EDITS:
        text = json.dumps(_mutated(made_record, path, value))
        out.append((f"render-{cid}", {"r.json": text, "m.txt": OK_TXT}, ["render", "r.json", "--plot", "p.png"], 2,
                    r"r\.json: " + pattern))
    for cid in ("no-steps-x", "config-bad-radius", "seed-string"):
        _, path, value, pattern = next(e for e in RECORD_EDITS if e[0] == cid)
        out.append((f"render-step-{cid}", {"r.json": json.dumps(_mutated(made_record, path, value)), "m.txt": OK_TXT},
                    ["render", "r.json", "--step", "0", "--json"], 2, r"r\.json: " + pattern))
    return out


FILE_CASES = [
    ("render-binary", {"r.json": bytes(range(256)) * 4}, r"not a run record \(binary data, not JSON text\)"),
    ("render-deep-json", {"r.json": "[" * 100_000 + "]" * 100_000}, r"not a run record \(JSON nested too deep\)"),
    ("render-empty", {"r.json": ""}, r"not a run record \(JSON: Expecting value"),
    ("render-truncated", {"r.json": '{"format": "eadfa-run/1", "steps": {"t": [0.0, 0.1'},
     r"not a run record \(JSON: "),
    ("render-array", {"r.json": "[1, 2]"}, r"not an eadfa run record"),
    ("render-nan-token", {"r.json": '{"format": "eadfa-run/1", "steps": NaN}'}, r"the record has no steps table"),
    ("render-fifo", {"r.json": FIFO}, r"is not a file"),
    ("render-directory", {"r.json": DIR}, r"is not a file"),
    ("render-sparse-2gb", {"r.json": Sparse(2 << 30, b"{")}, r"2147483648 bytes is larger than the 1073741824-byte"),
]


def sweep_folder(made, runs_text=None, sweep_json=None) -> dict:
    return {"m.txt": OK_TXT, "tiny.toml": TINY, "s.toml": SWEEP,
            "o/sweep.json": made["sweep_json"] if sweep_json is None else sweep_json,
            "o/runs.jsonl": "".join(made["runs"]) if runs_text is None else runs_text}


def folder_cases(made) -> list:
    rec = json.loads(made["runs"][0])
    no_seed = json.dumps({k: v for k, v in rec.items() if k != "seed"}) + "\n"
    str_metric = json.dumps({**rec, "length": "long"}) + "\n"
    report, resume = ["report", "o"], ["sweep", "s.toml", "--out", "o", "--resume", "--jobs", "1"]
    return [
        ("report-runs-binary", sweep_folder(made, bytes(range(1, 256)).decode("latin-1") * 8), report,
         r"o/runs\.jsonl: no valid run record \(\d+ lines that are not run records\)"),
        ("report-runs-empty", sweep_folder(made, ""), report, r"o/runs\.jsonl: no valid run record \(the file is empty\)"),
        ("report-runs-only-garbage", sweep_folder(made, "hello\nworld\n"), report,
         r"o/runs\.jsonl: no valid run record \(2 lines that are not run records\)"),
        ("report-runs-without-seed", sweep_folder(made, no_seed * 2), report, r"no valid run record \(2 lines"),
        ("report-runs-string-metric", sweep_folder(made, str_metric), report, r"no valid run record \(1 lines"),
        ("report-runs-torn-only", sweep_folder(made, made["runs"][0][:40]), report,
         r"no valid run record \(the file is empty\)"),
        ("report-sweep-json-binary", sweep_folder(made, sweep_json="\x00\xff\x10"), report,
         r"o/sweep\.json: not a sweep config"),
        ("report-sweep-json-wrong-type", sweep_folder(made, sweep_json='{"sweep": [1, 2]}'), report,
         r"o/sweep\.json: not a sweep config"),
        ("report-sweep-json-missing-scenarios", sweep_folder(made, sweep_json='{"sweep": {"name": "s"}}'), report,
         r"o/sweep\.json: not a sweep config"),
        ("report-no-sweep-json", {k: v for k, v in sweep_folder(made).items() if k != "o/sweep.json"}, report,
         r"o/sweep\.json: not found: is this a sweep output folder\?"),
        ("resume-runs-binary", sweep_folder(made, bytes(range(1, 256)).decode("latin-1") * 8), resume,
         r"o/runs\.jsonl: not a runs\.jsonl: none of its \d+ lines is a run record"),
        ("resume-runs-without-seed", sweep_folder(made, no_seed * 3), resume,
         r"o/runs\.jsonl: not a runs\.jsonl: none of its 3 lines"),
    ]


def all_cases(made) -> list:
    return (record_cases(made["record"])
            + [(cid, {**files, "m.txt": OK_TXT}, ["render", "r.json", "--plot", "p.png"], 2, r"r\.json: " + pat)
               for cid, files, pat in FILE_CASES]
            + [(cid, files, argv, 2, pat) for cid, files, argv, pat in folder_cases(made)])


CASE_IDS = ([f"render-{e[0]}" for e in RECORD_EDITS] + [f"render-step-{c}" for c in
            ("no-steps-x", "config-bad-radius", "seed-string")] + [c[0] for c in FILE_CASES]
            + ["report-runs-binary", "report-runs-empty", "report-runs-only-garbage", "report-runs-without-seed",
               "report-runs-string-metric", "report-runs-torn-only", "report-sweep-json-binary",
               "report-sweep-json-wrong-type", "report-sweep-json-missing-scenarios", "report-no-sweep-json",
               "resume-runs-binary", "resume-runs-without-seed"])


@pytest.fixture(scope="module")
def corpus_runs(made, tmp_path_factory):
    cases = all_cases(made)
    assert [c[0] for c in cases] == CASE_IDS
    return {c[0]: (c, r) for c, r in zip(cases, run_cases_inprocess(tmp_path_factory, cases).values(), strict=True)}


def test_case_table_is_sane(made):
    check_table(all_cases(made), at_least=55)


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_bad_artefact(corpus_runs, case_id):
    case, run = corpus_runs[case_id]
    check_bad_input(run, case[3], case[4])


# ---------------------------------------------------------------------------------------------
# a garbage line in the middle of runs.jsonl costs that line only


def test_garbage_mid_runs_jsonl_keeps_the_records_after_it(made, tmp_path):
    from eadfa_cli.sweep import count_bad_lines, parse_runs, read_done

    first, second = made["runs"]
    text = first + "\x00\x01 garbage {\n" + '{"run_id": 3}\n' + second + second[:25]  # + a torn tail
    p = tmp_path / "runs.jsonl"
    p.write_text(text, encoding="latin-1")
    done, good_end = parse_runs(p.read_bytes())
    assert sorted(done) == sorted(json.loads(x)["run_id"] for x in (first, second))
    assert count_bad_lines(p.read_bytes()) == 2
    with pytest.warns(UserWarning, match="2 lines that are not run records skipped"):
        assert sorted(read_done(p)) == sorted(done)
    assert p.read_bytes() == text.encode("latin-1")[:good_end]  # only the torn tail was cut


def test_report_and_resume_over_a_garbage_line_keep_every_run(made, tmp_path):
    first, second = made["runs"]
    write_files(tmp_path, sweep_folder(made, first + "not json\n" + second))
    r = run_inprocess(["report", "o"], tmp_path)
    assert r.returncode == 0, r.stderr
    assert "eadfa: warning: o/runs.jsonl: 1 line that is not a run record skipped" in r.stderr
    assert "2 recorded of 2 expected" in (tmp_path / "o" / "report.md").read_text()
    r = run_inprocess(["sweep", "s.toml", "--out", "o", "--resume", "--jobs", "1", "-q", "--format", "json"],
                      tmp_path)
    assert r.returncode == 0, r.stderr
    assert [c["n"] for c in json.loads(r.stdout)["cells"]] == [2]
    lines = (tmp_path / "o" / "runs.jsonl").read_text().splitlines()
    assert len(lines) == 3  # nothing was run again: both runs were kept
