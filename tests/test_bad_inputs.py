"""Bad-input corpus, everything but map files: scenario files, ``--set`` overrides, start and goal,
optimisers and plugins, ``--scen``, ``--plot``, usage errors, and ``simulate`` / ``render`` /
``sweep``, each run through the real CLI. The contract each case is held to is in
``bad_input_corpus.py``; malformed maps are in ``test_bad_maps.py``.
"""

from __future__ import annotations

import json
import os
import stat

import pytest
from bad_input_corpus import (
    DIR,
    OK_MAI,
    OK_SCEN,
    OK_TXT,
    WALL_TXT,
    G,
    S,
    as_params,
    check_bad_input,
    check_table,
    plan,
    run_cases,
    run_cli,
    snapshot,
    write_files,
)


def _close_bundled(name: str) -> bool:
    import difflib

    from eadfa_cli.bundled import bundled_scenarios

    return bool(difflib.get_close_matches(name, list(bundled_scenarios()), n=1, cutoff=0.4))


SCEN9_RE = (r"paper-20x20-s9.*did you mean" if _close_bundled("paper-20x20-s9")
            else r"no scenario file or bundled scenario named 'paper-20x20-s9'")


# (id, files, argv, exit code, regex for the one stderr line after "eadfa: error: ")
CASES = [
    # -- scenario files ----------------------------------------------------------------------------
    ("scenario-malformed-toml", {"s.toml": "name = \"x\"\n[robot\nradius = 1\n", "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", S, "--goal", G], 2, r"s\.toml: malformed TOML"),
    ("scenario-unknown-top-key", {"s.toml": "[robto]\nradius = 0.3\n", "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", S, "--goal", G], 2,
     r"s\.toml: robto: unknown key; did you mean 'robot'\?"),
    ("scenario-is-directory", {"s.toml": DIR, "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", S, "--goal", G], 2, r"s\.toml: is a directory"),
    ("scenario-unknown-name", {"m.txt": OK_TXT},
     ["plan", "paper-20x20-s9", "--map", "m.txt", "--start", S, "--goal", G], 2, SCEN9_RE),
    ("no-map-at-all", {}, ["plan", "--start", S, "--goal", G], 2, r"map\.file is not set"),
    ("no-start", {"m.txt": OK_TXT}, ["plan", "--map", "m.txt", "--goal", G], 2, r"start is not set"),
    # -- --set overrides ---------------------------------------------------------------------------
    ("set-unknown-nested-key", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radiuss=0.3"), 2,
     r"--set robot\.radiuss=0\.3: robot\.radiuss: unknown key; did you mean 'radius'\?"),
    ("set-wrong-type", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=abc"), 2,
     r"--set robot\.radius=abc: robot\.radius: .*valid number.*'abc'"),
    ("set-nan", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=nan"), 2,
     r"--set robot\.radius=nan: robot\.radius: .*finite"),
    ("set-inf", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=inf"), 2,
     r"--set robot\.radius=inf: robot\.radius: .*finite"),
    ("set-negative-radius", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=-0.4"), 2,
     r"--set robot\.radius=-0\.4: robot\.radius: .*greater than 0"),
    ("set-without-equals", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius"), 2,
     r"--set: expected dotted\.key=value, got 'robot\.radius'"),
    pytest.param("set-resolution-subnormal", {"m.txt": OK_TXT}, plan("m.txt", "--set", "map.resolution=1e-320"),
                 2, r"map\.resolution", id="set-resolution-subnormal"),
    ("robot-does-not-fit-at-start", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=0.6"), 2,
     r"the robot \(inscribed radius 0\.6 m\) does not fit at start \(0\.5, 0\.5\): the nearest obstacle is 0\.5 m away"),
    ("robot-does-not-fit-at-goal", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=0.55", start="2.5,1.5"),
     2, r"does not fit at goal \(4\.5, 2\.5\)"),
    ("robot-larger-than-the-map", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=5", start="2.5,1.5"), 2,
     r"the robot \(inscribed radius 5 m\) does not fit at start"),
    ("footprint-not-simple", {"m.txt": OK_TXT},
     plan("m.txt", "--set", "robot.footprint=[[-0.2,-0.2],[0.2,0.2],[0.2,-0.2],[-0.2,0.2]]"), 2,
     r"--set robot\.footprint=.*robot\.footprint: .*not a simple polygon: edge 1 crosses edge 3"),
    ("footprint-without-the-origin", {"m.txt": OK_TXT},
     plan("m.txt", "--set", "robot.footprint=[[0.1,0.1],[0.3,0.1],[0.3,0.3]]"), 2,
     r"robot\.footprint: .*must contain the robot's origin"),
    ("robot-unknown", {"m.txt": OK_TXT}, plan("m.txt", "--robot", "jackl"), 2,
     r"--robot: unknown robot model 'jackl'; did you mean 'jackal'\?"),
    pytest.param("set-plugin-module-missing", {"m.txt": OK_TXT},
                 plan("m.txt", "--set", 'plugins.modules=["no_such_eadfa_plugin_mod"]'), 2,
                 r"plugins\.modules.*no_such_eadfa_plugin_mod", id="set-plugin-module-missing"),
    # -- --start / --goal --------------------------------------------------------------------------
    ("start-not-a-pair", {"m.txt": OK_TXT}, plan("m.txt", start="1"), 2, r"--start: expected X,Y in metres, got '1'"),
    ("start-letters", {"m.txt": OK_TXT}, plan("m.txt", start="a,b"), 2, r"--start: expected X,Y in metres, got 'a,b'"),
    ("start-nan", {"m.txt": OK_TXT}, plan("m.txt", start="nan,1"), 2, r"--start: coordinates must be finite"),
    ("start-outside-map", {"m.txt": OK_TXT}, plan("m.txt", start="10,1"), 2, r"start \(10, 1\) is outside the map"),
    ("goal-outside-map", {"m.txt": OK_TXT}, plan("m.txt", goal="4.5,3.0"), 2, r"goal \(4\.5, 3\) is outside the map"),
    ("start-in-wall", {"m.txt": WALL_TXT}, plan("m.txt", start="1.5,0.5"), 2, r"start \(1\.5, 0\.5\) lies in blocked cell"),
    ("goal-in-wall", {"m.txt": WALL_TXT}, plan("m.txt", goal="1.5,2.5"), 2, r"goal \(1\.5, 2\.5\) lies in blocked cell"),
    ("unreachable-goal-with-plot", {"m.txt": WALL_TXT}, plan("m.txt", "--plot", "out.png"), 3, r"no path"),
    # -- optimisers and plugins --------------------------------------------------------------------
    ("optimizer-unknown", {"m.txt": OK_TXT}, plan("m.txt", "--optimizers", "once,twise"), 2,
     r"unknown optimizer 'twise'; did you mean 'twice'"),
    ("optimizer-empty-chain", {"m.txt": OK_TXT}, plan("m.txt", "--optimizers", " , "), 2,
     r"--optimizers: empty optimiser chain"),
    pytest.param("instance-plugin-unknown", {"m.txt": OK_TXT},
                 plan("m.txt", "--set", "global_planner.instances.once.plugin=redundant-deletio"), 2,
                 r"global_planner\.instances\.once\.plugin.*'redundant-deletio'.*did you mean 'redundant-deletion'",
                 id="instance-plugin-unknown"),
    ("plugin-param-bad-value", {"m.txt": OK_TXT}, plan("m.txt", "--set", "global_planner.instances.twice.params.step=-1"),
     2, r"global_planner\.instances\.twice\.params\.step: .*greater than 0 \(got -1\)"),
    ("plugin-param-unknown", {"m.txt": OK_TXT}, plan("m.txt", "--set", "global_planner.instances.twice.params.stepp=1"),
     2, r"global_planner\.instances\.twice\.params\.stepp: "),
    ("plugins-unknown-kind", {}, ["plugins", "--kind", "nonsense"], 2, r"--kind: unknown plugin kind 'nonsense'"),
    # -- --scen / --limit --------------------------------------------------------------------------
    ("limit-without-scen", {"m.txt": OK_TXT}, plan("m.txt", "--limit", "3"), 2, r"--limit: --limit only applies with --scen"),
    ("scen-malformed", {"m.map": OK_MAI, "m.map.scen": "0\tm.map\t5\t3\t0\t0\t4\t2\t4.8\n"},
     ["plan", "m.map", "--scen", "m.map.scen"], 2, r"m\.map\.scen: first line must be 'version N'"),
    ("scen-without-map", {"m.map.scen": OK_SCEN}, ["plan", "--scen", "m.map.scen"], 2, r"--scen needs the Moving AI \.map"),
    pytest.param("scen-set-ignored", {"m.map": OK_MAI, "m.map.scen": OK_SCEN},
                 ["plan", "m.map", "--scen", "m.map.scen", "--set", "robto.radius=1"], 2, r"robto",
                 id="scen-set-ignored"),
    # -- --plot ------------------------------------------------------------------------------------
    ("plot-missing-folder", {"m.txt": OK_TXT}, plan("m.txt", "--plot", "nodir/out.png"), 2,
     r"nodir/out\.png: --plot folder 'nodir' does not exist"),
    ("plot-is-directory", {"m.txt": OK_TXT, "out.png": DIR}, plan("m.txt", "--plot", "out.png"), 2,
     r"out\.png: --plot path is a directory"),
    ("plot-parent-is-file", {"m.txt": OK_TXT}, plan("m.txt", "--plot", "m.txt/out.png"), 2,
     r"m\.txt/out\.png: --plot folder 'm\.txt' is not a folder"),
    ("plot-with-bad-map", {"m.txt": ".....\n..x..\n"}, plan("m.txt", "--plot", "out.png"), 2, r"m\.txt: line 2"),
    pytest.param("plot-empty-path", {"m.txt": OK_TXT}, plan("m.txt", "--plot", ""), 2, r"--plot",
                 id="plot-empty-path"),
    # -- usage errors (click/typer) ----------------------------------------------------------------
    pytest.param("usage-unknown-option", {}, ["plan", "--bogus"], 2, r"No such option: --bogus",
                 id="usage-unknown-option"),
    pytest.param("usage-option-needs-value", {"m.txt": OK_TXT}, ["plan", "--map", "m.txt", "--start"], 2,
                 r"--start.* requires an argument", id="usage-option-needs-value"),
    pytest.param("usage-limit-zero", {"m.map": OK_MAI, "m.map.scen": OK_SCEN},
                 ["plan", "m.map", "--scen", "m.map.scen", "--limit", "0"], 2, r"--limit",
                 id="usage-limit-zero"),
    pytest.param("usage-plugins-unknown-option", {}, ["plugins", "--bogus"], 2, r"No such option: --bogus",
                 id="usage-plugins-unknown-option"),
    # -- simulate / render / sweep -------------------------------------------------------------------
    ("sim-unknown-planner", {}, ["simulate", "paper-20x20-s2", "--planner", "ea-dfa++"], 2,
     r"--planner: unknown planner 'ea-dfa\+\+'; did you mean"),
    ("sim-negative-speed", {}, ["simulate", "paper-20x20-s2", "--set", "robot.v_max=-0.5"], 2,
     r"--set robot.v_max=-0.5: robot.v_max: .*greater than 0"),
    ("sim-negative-accel", {}, ["simulate", "paper-20x20-s2", "--set", "robot.a_v=-1"], 2, r"robot.a_v"),
    ("sim-dt-ge-predict", {}, ["simulate", "paper-20x20-s2", "--set", "local_planner.dt=0.5",
                               "--set", "local_planner.predict_time=0.5"], 2, r"dt 0.5 s must be smaller than predict_time"),
    ("sim-resolution-above-window", {}, ["simulate", "paper-20x20-s2", "--set", "local_planner.w_res_deg=30"], 2,
     r"w_res_deg 30.* larger than the turn window"),
    ("sim-pingpong-zero-speed", {}, ["simulate", "paper-20x20-s2", "--set",
                                     'obstacles=[{kind="pingpong", points=[[8.0, 1.5], [8.0, 7.5]], speed=0.0}]'], 2,
     r"obstacles.0.*needs a speed > 0"),
    ("sim-unknown-weighting", {}, ["simulate", "paper-20x20-s2", "--set", 'local_planner.weighting="adaptive-4"'], 2,
     r"local_planner.weighting: unknown weighting plugin 'adaptive-4'; did you mean"),
    ("sim-gif-missing-dir", {}, ["simulate", "paper-20x20-s2", "--gif", "no/such/dir/run.gif"], 2,
     r"--gif folder 'no/such/dir' does not exist"),
    ("render-not-a-record", {"r.json": "{\"a\": 1}"}, ["render", "r.json", "--step", "0"], 2,
     r"r.json: not an eadfa run record"),
    ("render-missing", {}, ["render", "nope.json", "--plot", "p.png"], 2, r"nope.json: no such run record"),
    ("sweep-empty-grid", {"s.toml": 'name = "s"\nscenarios = ["paper-20x20-s2"]\n[grid]\n"local_planner.k_sat" = []\n'},
     ["sweep", "s.toml", "--out", "o"], 2, r"s.toml: grid: .*non-empty list"),
    ("sweep-unknown-key", {"s.toml": 'name = "s"\nscenarios = ["paper-20x20-s2"]\nrunz = 3\n'},
     ["sweep", "s.toml", "--out", "o"], 2, r"s.toml: runz: unknown key; did you mean 'runs'"),
]


def test_case_table_is_sane():
    check_table(CASES, at_least=40)


@pytest.fixture(scope="module")
def corpus_runs(request, tmp_path_factory):
    return run_cases(request, tmp_path_factory, CASES)


@pytest.mark.parametrize("case_id, files, argv, code, pattern", as_params(CASES))
def test_bad_input(corpus_runs, case_id, files, argv, code, pattern):
    check_bad_input(corpus_runs[case_id], code, pattern)


def test_the_console_script_says_what_the_entry_point_says(tmp_path_factory):
    """The corpus runs the CLI's entry point in this process; the installed console script (a new
    interpreter) gives the same exit code and the same line, checked on two cases at once."""
    from concurrent.futures import ThreadPoolExecutor

    from bad_input_corpus import run_inprocess

    picked = [c for c in CASES if c[0] in ("set-unknown-nested-key", "plot-is-directory")]
    folders = []
    for cid, files, argv, _code, _pattern in picked:
        folder = tmp_path_factory.mktemp(f"script-{cid}")
        write_files(folder, files)
        folders.append((folder, argv))
    with ThreadPoolExecutor(2) as pool:
        scripts = list(pool.map(lambda fa: run_cli(*fa[1], cwd=fa[0]), folders))
    for (folder, argv), script in zip(folders, scripts, strict=True):
        here = run_inprocess(argv, folder)
        assert (script.returncode, script.stderr, script.stdout) == (here.returncode, here.stderr, here.stdout)


# ---------------------------------------------------------------------------------------------
# positive controls


def test_valid_plan_and_plot(tmp_path):
    write_files(tmp_path, {"m.txt": OK_TXT})
    r = run_cli(*plan("m.txt", "--json"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    doc = json.loads(r.stdout)
    assert doc["path"][0] == [0.5, 0.5] and doc["path"][-1] == [4.5, 2.5]

    r = run_cli(*plan("m.txt", "--plot", "out.png"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    out = tmp_path / "out.png"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert snapshot(tmp_path) == {"m.txt", "out.png"}, "temp files left behind"
    # the plot gets the usual permissions (umask), not mkstemp's 0600
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask
