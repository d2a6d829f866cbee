"""The bad-input corpus's machinery, shared by ``test_bad_maps.py`` and ``test_bad_inputs.py``.

Every bad input must give the documented exit code (eadfa_cli/errors.py: 2 usage/config/input
error, 3 planned but no path), exactly one stderr line ``eadfa: error: ...`` naming the offending
file / key / option and the problem, no traceback anywhere, nothing on stdout, and no file left
behind in the working folder (no output, no ``.OUT.png.*.part`` temp file).

A case is (id, files, argv, exit code, regex for the one stderr line after "eadfa: error: "), or a
``pytest.param`` of those. Its fixture files are generated in a tmp folder of its own.

The cases run in this process through the CLI's entry point (``eadfa_cli.cli.main``, the function
the ``eadfa`` script calls), one after another, each in its own folder: a subprocess per case
costs ~0.5-1 s of interpreter start-up and imports, most of the corpus's time. A sample of cases
also runs as real processes and must give the same exit code, stdout and stderr
(``test_bad_inputs.py::test_in_process_runs_are_what_the_process_gives``);
``EADFA_CORPUS_SUBPROCESS=1`` runs every case as a process.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from conftest import eadfa_cmd

# ---------------------------------------------------------------------------------------------
# running the CLI


CLI = eadfa_cmd()


ENV = {"COLUMNS": "120", "NO_COLOR": "1"}


def run_cli(*args: str, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    env = {**os.environ, **ENV}
    env.pop("EADFA_DEBUG", None)
    return subprocess.run([*CLI, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def run_in_process(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """``run_cli`` without the process: the entry point called here, in ``cwd``, with the same
    environment, its streams captured."""
    from eadfa_cli.cli import main

    out, err = io.StringIO(), io.StringIO()
    saved_env = {k: os.environ.get(k) for k in (*ENV, "EADFA_DEBUG")}
    here = os.getcwd()
    os.environ.update(ENV)
    os.environ.pop("EADFA_DEBUG", None)
    code = 0
    try:
        os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main(list(args))
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    finally:
        os.chdir(here)
        for k, v in saved_env.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return subprocess.CompletedProcess(["eadfa", *args], code, out.getvalue(), err.getvalue())


def snapshot(folder: Path) -> set[str]:
    """Every path below ``folder`` (hidden ones too), relative."""
    out = set()
    for root, dirs, files in os.walk(folder):
        for n in dirs + files:
            out.add(os.path.relpath(os.path.join(root, n), folder))
    return out


# ---------------------------------------------------------------------------------------------
# fixture builders


class DIR:
    """A directory in place of a file."""


class Unreadable:
    def __init__(self, content: str | bytes):
        self.content = content


def write_files(folder: Path, files: dict) -> None:
    for name, content in files.items():
        p = folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if content is DIR:
            p.mkdir()
            continue
        unreadable = isinstance(content, Unreadable)
        if unreadable:
            content = content.content
        if isinstance(content, str):
            p.write_text(content, encoding="utf-8")
        else:
            p.write_bytes(content)
        if unreadable:
            p.chmod(0)


OK_TXT = ".....\n.....\n.....\n"  # 5 x 3 cells, all free
WALL_TXT = ".#...\n.#...\n.#...\n"  # column 1 blocked top to bottom: left and right never meet
S, G = "0.5,0.5", "4.5,2.5"  # lower-left and upper-right cell centres


def plan(map_file: str, *extra: str, start: str = S, goal: str = G) -> list[str]:
    return ["plan", "--map", map_file, "--start", start, "--goal", goal, *extra]


def mai(type_="octile", height="3", width="5", rows=(".....",) * 3, map_line=True) -> str:
    """A Moving AI .map text, 5 x 3 free cells unless told otherwise."""
    head = []
    if type_ is not None:
        head.append(f"type {type_}")
    if height is not None:
        head.append(f"height {height}")
    if width is not None:
        head.append(f"width {width}")
    if map_line:
        head.append("map")
    return "\n".join([*head, *rows]) + "\n"


OK_MAI = mai()
OK_SCEN = "version 1\n0\tm.map\t5\t3\t0\t0\t4\t2\t4.82842712\n"

ROOT_SKIP = pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0,
                               reason="running as root: chmod 000 does not stop root reading the file")


# ---------------------------------------------------------------------------------------------
# the table and its checks


def case_id(case) -> str:
    return case.id if hasattr(case, "id") else case[0]


def case_values(case) -> tuple:
    return tuple(case.values) if hasattr(case, "id") else tuple(case)


def as_params(cases: list) -> list:
    return [c if hasattr(c, "id") else pytest.param(*c, id=c[0]) for c in cases]


def check_table(cases: list, at_least: int) -> None:
    ids = [case_id(c) for c in cases]
    assert len(ids) == len(set(ids)), "duplicate case ids"
    assert len(ids) >= at_least


def run_cases(request, tmp_path_factory, cases: list, test_name: str = "test_bad_input") -> dict:
    """Run every case of this module that the session selected once, in parallel (each run is a
    subprocess of ~0.5-1 s, mostly interpreter start-up): {case id: (CompletedProcess, files
    before, files after)}."""
    selected = {item.callspec.params["case_id"] for item in request.session.items
                if getattr(item, "originalname", None) == test_name and hasattr(item, "callspec")
                and item.module is request.module}
    is_root = hasattr(os, "geteuid") and os.geteuid() == 0
    jobs = []
    for case in cases:
        cid, files, argv, _code, _pattern = case_values(case)
        if cid not in selected or (is_root and any(isinstance(v, Unreadable) for v in files.values())):
            continue
        folder = tmp_path_factory.mktemp(cid)
        write_files(folder, files)
        jobs.append((cid, folder, argv))

    as_process = os.environ.get("EADFA_CORPUS_SUBPROCESS") == "1"
    # every kernel compiled (a fresh clone) or loaded first: a case that reaches the control step
    # would otherwise also print the first run's "compiling kernels" note beside its error line
    from eadfa_cli import warmup

    warmup.ensure(warmup.UNITS, jobs=warmup.default_jobs())

    def one(job):
        cid, folder, argv = job
        before = snapshot(folder)
        r = (run_cli if as_process else run_in_process)(*argv, cwd=folder)
        return cid, (r, before, snapshot(folder))

    if not as_process:  # chdir and the streams are the process's own: one case at a time
        return dict(map(one, jobs))
    with ThreadPoolExecutor(max_workers=max(2, min(8, (os.cpu_count() or 2) + 1))) as pool:
        return dict(pool.map(one, jobs))


def check_bad_input(run: tuple, code: int, pattern: str) -> None:
    """The contract above, for one case's (CompletedProcess, files before, files after)."""
    r, before, after = run
    for stream in (r.stdout, r.stderr):
        assert "Traceback" not in stream, stream
    lines = r.stderr.splitlines()
    assert len(lines) == 1, f"expected one stderr line, got {len(lines)}:\n{r.stderr}"
    line = lines[0]
    assert line.startswith("eadfa: error: "), line
    assert "internal error" not in line, line
    assert re.search(pattern, line[len("eadfa: error: "):]), f"{pattern!r} not found in {line!r}"
    assert r.returncode == code, f"exit {r.returncode}, expected {code}: {line}"
    assert r.stdout == "", f"stdout not empty: {r.stdout!r}"
    assert after == before, f"files appeared/disappeared: +{sorted(after - before)} -{sorted(before - after)}"
