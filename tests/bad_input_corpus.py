"""The bad-input corpus's machinery, shared by the ``test_bad_*.py`` files.

Every bad input must give the documented exit code (eadfa_cli/errors.py: 2 usage/config/input
error, 3 planned but no path), exactly one stderr line ``eadfa: error: ...`` naming the offending
file / key / option and the problem, no traceback anywhere, nothing on stdout, and no file left
behind in the working folder (no output, no ``.OUT.png.*.part`` temp file).

A case is (id, files, argv, exit code, regex for the one stderr line after "eadfa: error: "), or a
``pytest.param`` of those. Its fixture files are generated in a tmp folder of its own; besides
text and bytes they can be folders, FIFOs, devices, sockets, links, sparse files and endless
streams (the builders below). The cases run in this process (``run_inprocess``: the CLI's entry
point ``main``, as the console script calls it, without an interpreter start-up per case;
``test_bad_inputs.py`` checks that the console script says the same).
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import signal
import socket
import stat
import subprocess
import threading
from pathlib import Path

import pytest
from conftest import eadfa_cmd

# ---------------------------------------------------------------------------------------------
# running the CLI


CLI = eadfa_cmd()


def run_cli(*args: str, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "120", "NO_COLOR": "1"}
    env.pop("EADFA_DEBUG", None)
    return subprocess.run([*CLI, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def snapshot(folder: Path) -> set[str]:
    """Every path below ``folder`` (hidden ones too), relative."""
    out = set()
    for root, dirs, files in os.walk(folder):
        for n in dirs + files:
            out.add(os.path.relpath(os.path.join(root, n), folder))
    return out


def snapshot_full(folder: Path) -> dict[str, tuple]:
    """Every path below ``folder`` with what would show it was replaced or changed: its type,
    inode, size, modification time, and a link's target (devices, FIFOs, sockets and links are
    never followed)."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for n in dirs + files:
            p = os.path.join(root, n)
            st = os.lstat(p)
            link = os.readlink(p) if stat.S_ISLNK(st.st_mode) else None
            size = st.st_size if stat.S_ISREG(st.st_mode) else 0
            # a FIFO's time changes when the test's own writer thread (``Feed``) writes to it
            mtime = 0 if stat.S_ISFIFO(st.st_mode) else st.st_mtime_ns
            out[os.path.relpath(p, folder)] = (stat.S_IFMT(st.st_mode), st.st_ino, size, mtime, link)
    return out


class CaseTimeout(BaseException):
    """An in-process case ran over its time limit (a BaseException: the CLI does not catch it)."""


def run_inprocess(argv: list[str], cwd: Path, timeout: float = 60) -> subprocess.CompletedProcess:
    """The CLI's ``main(argv)`` in this process, in folder ``cwd``: its exit code, stdout and
    stderr, as ``run_cli`` gives them, without an interpreter start-up per case. An exception
    that escapes ``main`` is returned as its traceback on stderr with exit code None."""
    import traceback

    from eadfa_cli.cli import main

    out, err = io.StringIO(), io.StringIO()
    old_cwd, old_env = os.getcwd(), {k: os.environ.get(k) for k in ("COLUMNS", "NO_COLOR", "EADFA_DEBUG")}
    os.environ.update(COLUMNS="120", NO_COLOR="1")
    os.environ.pop("EADFA_DEBUG", None)

    def alarm(signum, frame):
        raise CaseTimeout(f"over {timeout} s")

    old_alarm = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    code = None
    try:
        os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main(list(argv))
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            except BaseException:  # noqa: BLE001 - a CaseTimeout, or a bug: shown as a traceback
                err.write(traceback.format_exc())
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old_alarm)
        os.chdir(old_cwd)
        for k, v in old_env.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return subprocess.CompletedProcess(argv, code, out.getvalue(), err.getvalue())


@contextlib.contextmanager
def feeding(folder: Path, files: dict):
    """Writer threads for the ``Feed`` FIFOs of ``files`` while the block runs; each waits for a
    reader (polling, so that a command that never opens its FIFO does not hang the test)."""
    stop = threading.Event()

    def feed(path: Path, chunk: bytes):
        fd = None
        while not stop.is_set() and fd is None:
            try:
                fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
            except OSError:  # ENXIO: no reader yet
                stop.wait(0.01)
        if fd is None:
            return
        os.set_blocking(fd, True)
        try:
            while not stop.is_set():
                os.write(fd, chunk)
        except OSError:  # the reader closed it (EPIPE)
            pass
        finally:
            os.close(fd)

    threads = [threading.Thread(target=feed, args=(folder / n, c.chunk), daemon=True)
               for n, c in files.items() if isinstance(c, Feed)]
    for t in threads:
        t.start()
    try:
        yield
    finally:
        stop.set()
        for t in threads:
            t.join(5)


def warm_kernels() -> None:
    """Every kernel compiled (a fresh clone) or loaded, once per process, before any case: a case
    that reaches the control step would otherwise also print the first run's "compiling kernels"
    note beside its error line, and could outlast its time limit while it compiles."""
    from eadfa_cli import warmup

    warmup.ensure(warmup.UNITS, jobs=warmup.default_jobs())


def run_cases_inprocess(tmp_path_factory, cases: list) -> dict:
    """Every case in this process, one after the other: {case id: (CompletedProcess, full
    snapshot before, after)} (``snapshot_full``: devices, FIFOs and links included)."""
    warm_kernels()
    results = {}
    for case in cases:
        cid, files, argv, _code, _pattern = case_values(case)
        folder = tmp_path_factory.mktemp(cid)
        write_files(folder, files)
        before = snapshot_full(folder)
        with feeding(folder, files):
            r = run_inprocess(argv, folder)
        results[cid] = (r, before, snapshot_full(folder))
    return results


# ---------------------------------------------------------------------------------------------
# fixture builders


class DIR:
    """A directory in place of a file."""


class Unreadable:
    def __init__(self, content: str | bytes):
        self.content = content


class FIFO:
    """A named pipe nobody writes to (as an output path: a command that opened it would hang)."""


class CharDevice:
    """A character device node made with mknod (1, 3: the null device, harmless if written)."""


class Socket:
    """A Unix socket bound in the folder."""


class Link:
    """A symbolic link to ``target`` (relative to the link's folder; need not exist)."""

    def __init__(self, target: str):
        self.target = target


class Sparse:
    """A sparse file of ``size`` bytes that begins with ``head`` (no disk used for the rest)."""

    def __init__(self, size: int, head: bytes = b""):
        self.size, self.head = size, head


class Feed:
    """A FIFO a writer thread fills with ``chunk`` over and over while the case runs (an endless
    stream, like /dev/zero, without touching /dev)."""

    def __init__(self, chunk: bytes = b"\0" * 65536):
        self.chunk = chunk


SPECIAL = (FIFO, CharDevice, Socket, Link, Sparse, Feed)


def write_files(folder: Path, files: dict) -> None:
    for name, content in files.items():
        p = folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if content is DIR:
            p.mkdir()
            continue
        if content is FIFO or isinstance(content, Feed):
            os.mkfifo(p)
            continue
        if content is CharDevice:
            os.mknod(p, 0o600 | stat.S_IFCHR, os.makedev(1, 3))
            continue
        if content is Socket:
            sock = socket.socket(socket.AF_UNIX)
            sock.bind(str(p))
            _SOCKETS.append(sock)
            continue
        if isinstance(content, Link):
            os.symlink(content.target, p)
            continue
        if isinstance(content, Sparse):
            with open(p, "wb") as f:
                f.write(content.head)
                f.truncate(content.size)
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
# a scenario on OK_TXT (as m.txt): a 0.3 m robot crossing the map's middle row
TINY = 'name = "tiny"\nstart = [0.5, 1.5]\ngoal = [4.5, 1.5]\n[map]\nfile = "m.txt"\n[robot]\nradius = 0.3\n'


_SOCKETS: list = []  # bound sockets stay open until the session ends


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
    """Run every case of this module that the session selected once, in this process
    (``run_inprocess``: the CLI's entry point, without an interpreter start-up per case):
    {case id: (CompletedProcess, files before, files after)}."""
    selected = {item.callspec.params["case_id"] for item in request.session.items
                if getattr(item, "originalname", None) == test_name and hasattr(item, "callspec")
                and item.module is request.module}
    warm_kernels()
    is_root = hasattr(os, "geteuid") and os.geteuid() == 0
    results = {}
    for case in cases:
        cid, files, argv, _code, _pattern = case_values(case)
        if cid not in selected or (is_root and any(isinstance(v, Unreadable) for v in files.values())):
            continue
        folder = tmp_path_factory.mktemp(cid)
        write_files(folder, files)
        before = snapshot(folder)
        results[cid] = (run_inprocess(argv, folder), before, snapshot(folder))
    return results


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
    if isinstance(before, dict):
        changed = sorted(k for k in before.keys() & after.keys() if before[k] != after[k])
        assert not changed, f"files replaced or changed: {changed}"
        before, after = set(before), set(after)
    assert after == before, f"files appeared/disappeared: +{sorted(after - before)} -{sorted(before - after)}"
