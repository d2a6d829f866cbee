"""The conventions every command keeps (docs/cli-conventions.md): -q/-v, data on stdout and
messages on stderr, every written file confirmed, --list of the bundled names, one error prefix,
help that reads at 80 columns, shell completion, NO_COLOR."""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT, eadfa_cmd

COMMANDS = [("plan",), ("simulate",), ("render",), ("sweep",), ("report",), ("metrics",), ("plugins",),
            ("robots",), ("warm",), ("scenes", "generate")]
TINY = "......\n......\n......\n......\n"  # 6 x 4 free cells of 1 m


def run(*args: str, env: dict | None = None, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([*eadfa_cmd(), *args], capture_output=True, text=True, cwd=cwd or ROOT, timeout=120,
                          env={**os.environ, **(env or {})})


@pytest.mark.parametrize("command", COMMANDS, ids=" ".join)
def test_help_fits_80_columns_shows_no_type_placeholders_and_offers_q_and_v(cli, monkeypatch, command):
    monkeypatch.setenv("COLUMNS", "80")
    monkeypatch.setenv("NO_COLOR", "1")
    code, out, err = cli(*command, "--help")
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert not re.search(r"<(bool|str|int|float|list)", out), out  # a flag takes no value; names say the rest
    for option in ("--quiet", "-q", "--verbose", "-v", "--help", "-h"):
        assert re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", out), (option, out)


def test_the_command_list_gives_each_command_one_line(cli, monkeypatch):
    monkeypatch.setenv("COLUMNS", "100")
    monkeypatch.setenv("NO_COLOR", "1")
    code, out, _ = cli("--help")
    body = out[out.index("Commands"):]
    rows = [line for line in body.splitlines() if re.match(r"│ \w", line)]
    assert [r.split()[1] for r in rows] == ["plan", "simulate", "render", "sweep", "report", "metrics", "plugins",
                                            "robots", "warm", "scenes"]
    assert all(r.rstrip("│ ").endswith(".") for r in rows)  # one sentence each, on one line at 100 columns


def _bundled(folder: str) -> list[str]:
    return sorted(p.stem for p in (ROOT / "configs" / folder).glob("*.toml"))


@pytest.mark.parametrize("argv,folder", [(["plan", "--list"], "scenarios"), (["simulate", "--list"], "scenarios"),
                                         (["sweep", "--list"], "sweeps"),
                                         (["scenes", "generate", "--list"], "scenarios")])
def test_list_names_every_bundled_name_with_its_description(cli, argv, folder):
    code, out, err = cli(*argv)
    assert code == 0 and err == ""
    rows = [line.split("\t") for line in out.splitlines()]
    assert [r[0] for r in rows] == _bundled(folder)
    assert all(len(r) == 2 and r[1] for r in rows)  # every bundled file has a description


def test_list_as_json(cli):
    code, out, _ = cli("plan", "--list", "--json")
    doc = json.loads(out)
    assert [s["name"] for s in doc["scenarios"]] == _bundled("scenarios")


@pytest.mark.parametrize("argv,where", [(["plan", "--xyzzy"], "plan: "), (["scenes", "generate", "--xyzzy"],
                                                                          "scenes generate: "),
                                        (["--xyzzy"], "")])
def test_one_error_prefix_naming_the_command(cli, argv, where):
    code, out, err = cli(*argv)
    cmd = " ".join(["eadfa", *argv[:-1]])
    assert code == 2 and out == ""
    assert err == f"eadfa: error: {where}No such option: --xyzzy (see {cmd} --help)\n"


def test_quiet_and_verbose_together_is_a_usage_error(cli):
    code, out, err = cli("robots", "-q", "-v")
    assert code == 2 and out == "" and err == "eadfa: error: -q/-v: give --quiet or --verbose, not both\n"


@pytest.fixture
def tiny_map(tmp_path):
    m = tmp_path / "tiny.txt"
    m.write_text(TINY)
    return m


def test_plan_data_on_stdout_the_written_file_on_stderr(cli, tmp_path, tiny_map):
    png = tmp_path / "p.png"
    args = ["plan", "--map", str(tiny_map), "--start", "0.5,0.5", "--goal", "5.5,3.5", "--set", "robot.radius=0.3"]
    code, out, err = cli(*args, "--plot", str(png))
    assert code == 0 and "global path" in out and "wrote" not in out
    assert err.splitlines() == [f"eadfa: wrote {png} (the map with every stage's path)"]
    code, out, err = cli(*args, "--plot", str(png), "--json", "-q")
    assert code == 0 and err == "" and json.loads(out)["outcome"] == "planned"
    code, _, err = cli(*args, "-v")
    assert f"eadfa: scenario tiny (no scenario file: the defaults); map {tiny_map}, 6x4 cells of 1 m; robot custom" in err.splitlines()


def test_plan_json_reports_a_missing_path_and_exits_3(cli, tmp_path):
    m = tmp_path / "wall.txt"
    m.write_text("..#..\n..#..\n..#..\n")
    code, out, err = cli("plan", "--map", str(m), "--start", "0.5,0.5", "--goal", "4.5,0.5", "--json")
    assert code == 3
    doc = json.loads(out)
    assert doc["outcome"] == "no_path" and doc["path"] is None and doc["stages"] == []
    assert doc["start"] == [0.5, 0.5] and doc["goal"] == [4.5, 0.5] and doc["map"]["cols"] == 5
    # 6 cells reachable: the 2 x 3 left of the wall
    assert doc["error"] == "no path from (0.5, 0.5) to (4.5, 0.5) (6 cells reachable)"
    assert err == f"eadfa: error: {doc['error']}\n"


def test_simulate_and_render_confirm_every_file(cli, tmp_path, tiny_map):
    rec, png, gif = tmp_path / "r.json", tmp_path / "r.png", tmp_path / "r.gif"
    code, out, err = cli("simulate", "--map", str(tiny_map), "--start", "0.5,0.5", "--goal", "2.5,0.5", "--set",
                         "robot.radius=0.3", "--set", "sim.max_time=3", "--json", "--out", str(rec), "--plot",
                         str(png), "--gif", str(gif), "--stride", "100")
    assert code in (0, 3), err
    json.loads(out)  # stdout is the data alone
    assert err.splitlines() == [f"eadfa: wrote {rec} (the run record)", f"eadfa: wrote {png} (trajectory and speed)",
                                f"eadfa: wrote {gif} (the animation)"]
    assert rec.is_file() and png.is_file() and gif.is_file()
    png2 = tmp_path / "again.png"
    code, out, err = cli("render", str(rec), "--plot", str(png2))
    assert code == 0 and out == "" and err == f"eadfa: wrote {png2} (trajectory and speed)\n"
    code, out, err = cli("render", str(rec), "--plot", str(png2), "-q")
    assert code == 0 and out == "" and err == ""


def test_scenes_generate_confirms_its_files(cli, tmp_path, tiny_map):
    out_dir = tmp_path / "suite"
    code, out, err = cli("scenes", "generate", "--kind", "pairs", "--map", str(tiny_map), "--count", "2", "--out",
                         str(out_dir), "--set", "robot.radius=0.2")
    assert code == 0 and out == ""
    assert err.splitlines() == [f"eadfa: wrote {out_dir / 'pairs-0000.json'} … pairs-0001.json (2 scenes)",
                                f"eadfa: wrote {out_dir / 'index.json'} (the index)"]
    assert sorted(p.name for p in out_dir.iterdir()) == ["index.json", "pairs-0000.json", "pairs-0001.json"]


def test_shell_completion_script_and_bundled_names():
    import shlex

    # the shell is detected from the process's parents, as when a user types it: run it from bash
    # (a second command, so that bash does not exec eadfa in its own place)
    r = subprocess.run(["bash", "-c", shlex.join([*eadfa_cmd(), "--show-completion"]) + "; exit $?"],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0 and "_EADFA_COMPLETE=complete_bash" in r.stdout and "complete " in r.stdout
    assert "--install-completion" in run("--help", env={"COLUMNS": "100"}).stdout
    env = {"_EADFA_COMPLETE": "complete_bash", "COMP_WORDS": "eadfa plan paper-20", "COMP_CWORD": "2"}
    got = run(env=env).stdout.split()
    assert got == [n for n in _bundled("scenarios") if n.startswith("paper-20")] and len(got) == 2
    env = {"_EADFA_COMPLETE": "complete_bash", "COMP_WORDS": "eadfa sweep table5-", "COMP_CWORD": "2"}
    assert run(env=env).stdout.split() == [n for n in _bundled("sweeps") if n.startswith("table5-")]


_SGR = re.compile(r"\x1b\[([0-9;]*)m")


def _colour_codes(text: str) -> set[int]:
    """The colour parameters (foreground, background; 8, 16, 256 and true colour) of every SGR
    escape in ``text``; styles such as bold or dim are not colour."""
    found = set()
    for params in _SGR.findall(text):
        found |= {int(p) for p in params.split(";") if p and (30 <= int(p) <= 49 or 90 <= int(p) <= 107)}
    return found


def test_no_color_removes_colour_but_force_color_shows_it():
    coloured = run("plan", "--help", env={"FORCE_COLOR": "1", "COLUMNS": "80"})
    assert _colour_codes(coloured.stdout)  # the check can fail: colour is there when forced
    plain = run("plan", "--help", env={"FORCE_COLOR": "1", "NO_COLOR": "1", "COLUMNS": "80"})
    assert plain.returncode == 0 and not _colour_codes(plain.stdout)
    table = run("robots", env={"FORCE_COLOR": "1", "NO_COLOR": "1"})
    assert "jackal" in table.stdout and not _colour_codes(table.stdout)
