"""Every command the README shows runs as shown, from a fresh folder holding only `examples/`.

The commands run in the order the README gives them, in one temporary folder (a later one may
read what an earlier one wrote, as a reader following the README would), through the CLI's
entry point in this process. The Quick start's set-up commands are what CI itself runs: of those
only the part after `pip install ... &&` runs here, and the test command (pytest) not at all.
`mkdocs serve` is checked as `mkdocs build --strict`, which is what serving needs to succeed.
"""

from __future__ import annotations

import contextlib
import io
import os
import shlex
import shutil
from pathlib import Path

import pytest
from conftest import run_main
from doc_blocks import fenced_blocks

ROOT = Path(__file__).resolve().parents[1]


def readme_blocks(path: Path = ROOT / "README.md") -> list[tuple[str, str]]:
    """(language, text) of every fenced block of the README, in order."""
    return fenced_blocks(path.read_text(encoding="utf-8"))


def shell_commands(text: str) -> list[str]:
    """The commands of a bash block: one per line, `#` comments dropped, `a && b` split."""
    out = []
    for line in text.splitlines():
        line = line.split(" #")[0].strip()
        if line and not line.startswith("#"):
            out.extend(part.strip() for part in line.split("&&"))
    return out


def test_the_readme_has_the_two_quick_start_commands():
    blocks = readme_blocks()
    quick = shell_commands(blocks[0][1])
    assert blocks[0][0] == "bash" and len(blocks[0][1].strip().splitlines()) == 2
    assert quick[0] == "pip install -e ." and quick[1].startswith("eadfa simulate ")
    assert quick[2] == "pip install -e '.[test]'" and quick[3] == "python3 -m pytest -q"


def _run(cmd: str, cwd: Path, capsys) -> None:
    argv = shlex.split(cmd)
    target = None
    if ">" in argv:  # a redirect of stdout to a file, as in `eadfa sweep ... --format csv > cells.csv`
        i = argv.index(">")
        argv, target = argv[:i], argv[i + 1]
    if argv[0] == "eadfa":
        code, out, err = run_main(argv[1:], capsys)
        assert code == 0, f"{cmd}: exit {code}: {err.strip()[-300:]}"
        if target:
            (cwd / target).write_text(out)
            assert out.strip(), f"{cmd}: nothing on stdout"
    elif argv[:2] == ["mkdocs", "serve"]:
        pytest.importorskip("mkdocs")
        import subprocess
        import sys

        site = cwd / "site"
        # not --quiet: it hides the warnings, and then --strict lets them pass
        done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f",
                               str(ROOT / "mkdocs.yml"), "--site-dir", str(site)], capture_output=True, text=True,
                              env={**os.environ, "NO_MKDOCS_2_WARNING": "1"}, timeout=300)
        assert done.returncode == 0, done.stderr[-2000:]
    else:
        raise AssertionError(f"the README shows a command this test does not know how to run: {cmd}")


def test_every_readme_command_runs_as_shown(tmp_path, monkeypatch, capsys):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    ran = 0
    for lang, text in readme_blocks():
        if lang == "bash":
            for cmd in shell_commands(text):
                if cmd.startswith("pip install") or cmd == "python3 -m pytest -q":
                    continue  # the set-up: CI runs it on a fresh clone
                _run(cmd, tmp_path, capsys)
                ran += 1
        elif lang == "python":
            with contextlib.redirect_stdout(io.StringIO()) as out:
                exec(compile(text, "README.md", "exec"), {"__name__": "__readme__"})
            assert out.getvalue().strip()
            ran += 1
    assert ran >= 10
    # what the tours say they write is there
    for name in ("run.png", "office-plan.png", "office.json", "office.png", "office.gif",
                 "office-sweep/runs.jsonl", "office-sweep/report.md", "table5.csv"):
        assert (tmp_path / name).is_file() and (tmp_path / name).stat().st_size > 0, name
