"""Sweeps that would fail late (issue 15, classes 2 and 7): every cell's configuration is checked
before the first run (exit 2 naming the cell and the key, nothing written); a grid too large is
refused without being listed; ``--resume`` runs an error record again, refuses a folder whose
sweep changed (unless ``--force``) and a folder another sweep holds.

Corpus cases run in this process (``run_inprocess``); the contract is
``bad_input_corpus.check_bad_input``. The runs are of a 5 x 3 m map without obstacles (a few
hundred control steps each).
"""

from __future__ import annotations

import json
import shutil

import pytest
from bad_input_corpus import (
    OK_TXT,
    TINY,
    check_bad_input,
    check_table,
    run_cases_inprocess,
    run_inprocess,
    write_files,
)

HEAD = 'name = "s"\nscenarios = ["tiny.toml"]\n'
FILES = {"m.txt": OK_TXT, "tiny.toml": TINY}


def sweep_case(cid, body, pattern, *extra, files=None):
    return (cid, {**FILES, "s.toml": body, **(files or {})}, ["sweep", "s.toml", "--out", "o", "--jobs", "1", *extra],
            2, pattern)


BIG = "".join(f'"g{i}" = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n' for i in range(7))  # 10^7 cells
CELL = r"s\.toml: cell (\d+) of (\d+) \("
CASES = [
    sweep_case("grid-key-typo", HEAD + '[grid]\n"local_planer.k_sat" = [1.0, 2.0]\n',
               CELL + r".*local_planer\.k_sat=1\.0\): sweep key local_planer\.k_sat=1\.0: local_planer: unknown key; did you mean 'local_planner'"),
    sweep_case("grid-leaf-typo", HEAD + '[grid]\n"local_planner.k_satt" = [1.0]\n',
               CELL + r".*local_planner\.k_satt: unknown key; did you mean 'k_sat'"),
    sweep_case("grid-wrong-type-second-value", HEAD + '[grid]\n"local_planner.k_sat" = [1.0, "abc"]\n',
               r"s\.toml: cell 2 of 2 \(.*local_planner\.k_sat=abc\): sweep key local_planner\.k_sat=\"abc\": local_planner\.k_sat: .*valid number"),
    sweep_case("grid-out-of-range", HEAD + '[grid]\n"robot.radius" = [0.3, -1.0]\n',
               r"cell 2 of 2 .*robot\.radius: .*greater than 0"),
    sweep_case("grid-bool-for-number", HEAD + '[grid]\n"local_planner.dt" = [true]\n', r"local_planner\.dt"),
    sweep_case("grid-table-for-number", HEAD + '[grid]\n"robot.radius" = [{a = 1}]\n', r"robot\.radius"),
    sweep_case("grid-unknown-weighting", HEAD + '[grid]\n"local_planner.weighting" = ["fixed", "adaptive-9"]\n',
               r"cell 2 of 2 .*unknown weighting plugin 'adaptive-9'"),
    sweep_case("grid-dt-ge-horizon", HEAD + '[grid]\n"local_planner.predict_time" = [3.0, 0.1]\n',
               r"cell 2 of 2 .*predict_time"),
    sweep_case("zip-wrong-type", HEAD + '[zip]\n"robot.radius" = [0.3, "x"]\n"robot.v_max" = [0.5, 0.6]\n',
               r"cell 2 of 2 .*robot\.radius"),
    sweep_case("base-typo", HEAD + '[base]\n"robot.radiuss" = 0.3\n',
               CELL + r".*\): sweep key robot\.radiuss=0\.3: robot\.radiuss: unknown key; did you mean 'radius'"),
    sweep_case("base-wrong-type", HEAD + '[base]\n"sim.max_time" = "long"\n', CELL + r".*sim\.max_time"),
    sweep_case("base-index-out-of-range", HEAD + '[base]\n"obstacles.3.speed" = 1.0\n',
               r"cell 1 of 1 .*obstacles"),
    sweep_case("unknown-scenario", 'name = "s"\nscenarios = ["tiny.toml", "paper-20x20-s9"]\n',
               r"cell 2 of 2 \(scenario=paper-20x20-s9, planner=ea-dfa\): .*paper-20x20-s9"),
    sweep_case("scenario-file-missing", 'name = "s"\nscenarios = ["nope.toml"]\n', r"cell 1 of 1 .*nope\.toml"),
    sweep_case("scenario-file-malformed", 'name = "s"\nscenarios = ["bad.toml"]\n', r"bad\.toml: malformed TOML",
               files={"bad.toml": "name = \n"}),
    sweep_case("unknown-planner", HEAD + 'planners = ["ea-dfa", "ea-dfx"]\n',
               r"cell 2 of 2 \(scenario=tiny\.toml, planner=ea-dfx\): .*unknown planner 'ea-dfx'"),
    sweep_case("cell-map-missing", 'name = "s"\nscenarios = ["tiny.toml", "other.toml"]\n',
               r"cell 2 of 2 .*nomap\.txt: no such file", files={"other.toml": TINY.replace("m.txt", "nomap.txt")}),
    sweep_case("cell-map-malformed", 'name = "s"\nscenarios = ["other.toml"]\n', r"cell 1 of 1 .*bad\.txt: line 2",
               files={"other.toml": TINY.replace("m.txt", "bad.txt"), "bad.txt": ".....\n..x..\n"}),
    sweep_case("cell-map-over-max-cells", HEAD + '[base]\n"map.max_cells" = 2\n',
               r"cell 1 of 1 .*exceeds the limit of 2"),
    sweep_case("grid-of-ten-million", HEAD + "[grid]\n" + BIG,
               r"s\.toml: 10000000 runs \(10000000 cells x 1 runs each\) is more than the limit of 100000"),
    sweep_case("runs-too-many", HEAD, r"200000 runs \(1 cells x 200000 runs each\) is more than the limit", "--runs",
               "200000"),
    sweep_case("runs-in-file-too-many", HEAD + "runs = 100001\n", r"100001 runs .* more than the limit"),
    sweep_case("force-without-resume", HEAD, r"--force: --force only applies with --resume", "--force"),
    sweep_case("set-a-grid-key", HEAD + '[grid]\n"robot.radius" = [0.3]\n',
               r"--set: robot\.radius is swept by the file's \[grid\]: --set cannot fix it", "--set", "robot.radius=0.2"),
    sweep_case("set-planner", HEAD, r"--set: the planners are the sweep file's 'planners' list", "--set", "planner=dwa"),
    sweep_case("set-key-typo", HEAD, CELL + r".*sweep key robot\.radiuss=0\.2: robot\.radiuss: unknown key; did you mean 'radius'",
               "--set", "robot.radiuss=0.2"),
    sweep_case("set-not-a-pair", HEAD, r"--set: expected dotted\.key=value, got 'robot'", "--set", "robot"),
    sweep_case("runs-jsonl-exists", HEAD, r"o/runs\.jsonl exists: pass --resume", files={"o/runs.jsonl": ""}),
    sweep_case("resume-changed-grid", HEAD + '[grid]\n"robot.radius" = [0.3]\n',
               r"o/sweep\.json: the sweep's configuration changed since these runs \(grid\).*--force", "--resume",
               files={"o/runs.jsonl": "", "o/sweep.json": json.dumps({"sweep": {"name": "s", "scenarios": ["tiny.toml"]}})}),
    sweep_case("resume-changed-seed-and-scenarios", 'name = "s"\nscenarios = ["tiny.toml", "tiny.toml"]\nseed = 5\n',
               r"changed since these runs \(scenarios, seed\)", "--resume",
               files={"o/runs.jsonl": "", "o/sweep.json": json.dumps({"sweep": {"name": "s", "scenarios": ["tiny.toml"]}})}),
    sweep_case("resume-sweep-json-garbage", HEAD, r"o/sweep\.json: not a sweep config \(pass --force", "--resume",
               files={"o/runs.jsonl": "", "o/sweep.json": "\x00\x01garbage"}),
]


def test_case_table_is_sane():
    check_table(CASES, at_least=25)


@pytest.fixture(scope="module")
def corpus_runs(tmp_path_factory):
    return run_cases_inprocess(tmp_path_factory, CASES)


@pytest.mark.parametrize("case_id, files, argv, code, pattern", [pytest.param(*c, id=c[0]) for c in CASES])
def test_bad_sweep(corpus_runs, case_id, files, argv, code, pattern):
    check_bad_input(corpus_runs[case_id], code, pattern)


def test_a_grid_of_ten_million_cells_is_counted_not_listed():
    from eadfa_cli.sweep import SweepConfig, count_cells, run_specs

    sw = SweepConfig(scenarios=["a", "b"], planners=["ea-dfa"], grid={f"g{i}": list(range(10)) for i in range(7)},
                     zip={"z1": [1, 2], "z2": [3, 4]})
    assert count_cells(sw) == 2 * 10**7 * 2
    from eadfa_cli.errors import ConfigError

    with pytest.raises(ConfigError, match="40000000 runs"):
        run_specs(sw)  # refused before the first cell is built: this returns at once


# ---------------------------------------------------------------------------------------------
# resume, changed configs, the folder lock: on a real sweep of 2 cells x 2 runs


SWEEP = HEAD + 'runs = 2\n[grid]\n"local_planner.k_sat" = [1.0, 2.0]\n'


@pytest.fixture(scope="module")
def done_sweep(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    write_files(folder, {**FILES, "s.toml": SWEEP})
    r = run_inprocess(["sweep", "s.toml", "--out", "o", "--jobs", "1", "-q", "--format", "json"], folder)
    assert r.returncode == 0, r.stderr
    return folder


def test_set_changes_every_run_and_is_kept_with_the_sweep(tmp_path):
    write_files(tmp_path, {**FILES, "s.toml": HEAD + "runs = 2\n"})
    r = run_inprocess(["sweep", "s.toml", "--out", "o", "--jobs", "1", "-q", "--format", "json", "--set",
                       "sim.max_time=0.5"], tmp_path)
    assert r.returncode == 0, r.stderr
    runs = _lines(tmp_path)
    assert [x["outcome"] for x in runs] == ["timeout", "timeout"] and all(x["travel_time"] <= 0.5 for x in runs)
    saved = json.loads((tmp_path / "o" / "sweep.json").read_text())["sweep"]
    assert saved["base"]["sim.max_time"] == 0.5  # so --resume sees a sweep with another --set as changed


def test_a_run_record_names_the_obstacles_its_contacts_were_with(tmp_path):
    # dwa does not see the corridor's squares: it drives into cross-1 at 11 s (cross-2 only at 19 s)
    write_files(tmp_path, {"s.toml": 'name = "s"\nscenarios = ["paper-corridor"]\nplanners = ["dwa", "ea-dfa+"]\n'
                                     '[base]\n"sim.max_time" = 15.0\n'})
    r = run_inprocess(["sweep", "s.toml", "--out", "o", "--jobs", "1", "-q", "--format", "json"], tmp_path)
    assert r.returncode == 0, r.stderr
    runs = {x["planner"]: x for x in _lines(tmp_path)}
    assert runs["dwa"]["touched"] == ["cross-1"] and runs["dwa"]["collisions"]["dynamic"] == 1
    assert runs["ea-dfa+"]["touched"] == [] and runs["ea-dfa+"]["collisions"]["dynamic"] == 0


def _copy(done_sweep, tmp_path):
    shutil.copytree(done_sweep, tmp_path / "w")
    return tmp_path / "w"


def _lines(folder):
    return [json.loads(ln) for ln in (folder / "o" / "runs.jsonl").read_text().splitlines()]


def test_resume_runs_an_error_record_again(done_sweep, tmp_path):
    w = _copy(done_sweep, tmp_path)
    recs = _lines(w)
    assert len(recs) == 4 and all(r["error"] is None for r in recs)
    bad = {k: recs[1][k] for k in ("run_id", "cell_id", "scenario", "planner", "local_planner.k_sat", "seed")}
    (w / "o" / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in [recs[0], {
        **bad, "error": "a worker was lost", "outcome": "error", "reached": False}, recs[2], recs[3]]))
    r = run_inprocess(["sweep", "s.toml", "--out", "o", "--jobs", "1", "--resume", "-q", "--format", "json"], w)
    assert r.returncode == 0, r.stderr
    after = _lines(w)
    assert len(after) == 5 and after[-1]["run_id"] == bad["run_id"] and after[-1]["error"] is None
    cells = json.loads(r.stdout)["cells"]
    assert [c["n"] for c in cells] == [2, 2] and all(c["errors"] == 0 for c in cells)
    # the same numbers as the first time: the re-run is the same run
    assert after[-1]["length"] == recs[1]["length"]


def test_resume_with_more_runs_is_allowed_and_runs_only_the_new_ones(done_sweep, tmp_path):
    w = _copy(done_sweep, tmp_path)
    r = run_inprocess(["sweep", "s.toml", "--out", "o", "--jobs", "1", "--resume", "--runs", "3", "-q"], w)
    assert r.returncode == 0, r.stderr
    ids = [x["run_id"] for x in _lines(w)]
    assert len(ids) == 6 == len(set(ids))


def test_resume_after_a_changed_grid_refuses_then_force_continues(done_sweep, tmp_path):
    w = _copy(done_sweep, tmp_path)
    (w / "s.toml").write_text(SWEEP.replace("[1.0, 2.0]", "[1.0, 3.0]"))
    argv = ["sweep", "s.toml", "--out", "o", "--jobs", "1", "--resume", "-q"]
    r = run_inprocess(argv, w)
    assert r.returncode == 2 and "configuration changed since these runs (grid)" in r.stderr
    assert len(_lines(w)) == 4
    r = run_inprocess([*argv, "--force"], w)
    assert r.returncode == 0, r.stderr
    assert len(_lines(w)) == 6  # the two runs of the new cell (k_sat 3) only


def test_resume_after_a_changed_scenario_file_refuses_then_force_keeps_the_runs(done_sweep, tmp_path):
    from eadfa_cli.config import config_hash
    from eadfa_cli.loading import load_scenario

    w = _copy(done_sweep, tmp_path)
    (w / "tiny.toml").write_text(TINY.replace("radius = 0.3", "radius = 0.25"))
    argv = ["sweep", "s.toml", "--out", "o", "--jobs", "1", "--resume", "-q", "--runs", "3"]
    r = run_inprocess(argv, w)
    assert r.returncode == 2, r.stderr
    old = _lines(w)[0]["config_hash"]
    now = config_hash(load_scenario(str(w / "tiny.toml"), ['planner="ea-dfa"', "local_planner.k_sat=1.0"])[0])
    assert old != now
    assert r.stderr.splitlines() == [
        f"eadfa: error: o/runs.jsonl: 4 of its runs were made with another configuration than their cell has now "
        f"(first: scenario=tiny.toml, planner=ea-dfa, local_planner.k_sat=1.0, config hash {old}, now {now}): a "
        "scenario file, preset or default changed; choose another --out, or pass --force"]
    assert len(_lines(w)) == 4
    r = run_inprocess([*argv, "--force"], w)
    assert r.returncode == 0, r.stderr
    assert len(_lines(w)) == 6  # the old runs kept, the third seed of each cell added


def test_a_locked_folder_is_refused_naming_the_holder(done_sweep, tmp_path):
    from eadfa_cli.sweepguard import folder_lock

    w = _copy(done_sweep, tmp_path)
    before = (w / "o" / "runs.jsonl").read_bytes()
    pid = json.loads((w / "o" / "sweep.json").read_text())["pid"]
    with folder_lock(w / "o"):
        r = run_inprocess(["sweep", "s.toml", "--out", "o", "--jobs", "1", "--resume", "--runs", "3"], w)
    assert r.returncode == 2
    assert r.stderr.splitlines() == [f"eadfa: error: o: another sweep is writing to this folder (pid {pid}); wait "
                                     "for it to finish, or choose another --out"]
    assert (w / "o" / "runs.jsonl").read_bytes() == before
