"""What every command shares: ``-q``/``-v``, the one-line messages on stderr, ``--list`` of the
bundled names, their shell completion, and the first-run kernels note.

Streams: data (tables, JSON, CSV, lists) go to stdout; every other line goes to stderr as
``eadfa: ...``: ``wrote PATH`` for each file written, progress, notes; ``-q`` leaves only
errors and warnings, ``-v`` adds what was resolved, loaded and compiled.
"""

from __future__ import annotations

import contextlib
import sys
from typing import Annotated

import typer

QUIET, NORMAL, VERBOSE = 0, 1, 2
_level = NORMAL

Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="Only errors and warnings on stderr: no progress, "
                                                          "no 'wrote' lines, no notes.")]
Verbose = Annotated[bool, typer.Option("--verbose", "-v", help="Also say on stderr what was resolved, "
                                                              "loaded and compiled.")]


def set_verbosity(quiet: bool, verbose: bool) -> None:
    """The command's ``-q``/``-v`` (each command calls this first)."""
    global _level
    if quiet and verbose:
        from ..errors import ConfigError

        raise ConfigError("give --quiet or --verbose, not both", source="-q/-v")
    _level = QUIET if quiet else (VERBOSE if verbose else NORMAL)


def is_quiet() -> bool:
    return _level == QUIET


def note(message: str) -> None:
    """One line on stderr, unless ``-q``."""
    if _level >= NORMAL:
        print(f"eadfa: {message}", file=sys.stderr, flush=True)


def info(message: str) -> None:
    """One line on stderr with ``-v`` only."""
    if _level >= VERBOSE:
        print(f"eadfa: {message}", file=sys.stderr, flush=True)


def wrote(path, what: str = "") -> None:
    """The confirmation of a written file: ``eadfa: wrote PATH`` (``what`` it holds, if given)."""
    note(f"wrote {path}" + (f" ({what})" if what else ""))


def files_in(folder) -> dict:
    """The files directly in ``folder`` with their (modification time, size): call before and
    after a writer to confirm what it wrote (``wrote_since``)."""
    from pathlib import Path

    folder = Path(folder)
    if not folder.is_dir():
        return {}
    return {p: (p.stat().st_mtime_ns, p.stat().st_size) for p in sorted(folder.iterdir()) if p.is_file()}


def wrote_since(folder, before: dict, first=None) -> None:
    """``wrote`` for every file of ``folder`` that is new or changed since ``before``
    (``first``, if given and among them, comes first)."""
    changed = [p for p, stamp in files_in(folder).items() if before.get(p) != stamp]
    changed.sort(key=lambda p: (first is None or p != first, str(p)))
    for p in changed:
        wrote(p)


def scenario_source(raw: dict) -> str:
    """Where a loaded scenario came from, for ``-v``: its file, or the defaults."""
    source = str(raw.get("_source") or "")
    return "no scenario file: the defaults" if not source or source.startswith("<") else source


# ---------------------------------------------------------------------------------------------
# bundled names: --list and shell completion


def _bundled(kind: str) -> dict:
    from .. import bundled

    return {"scenarios": bundled.bundled_scenarios, "sweeps": lambda: bundled.bundled_configs("sweeps"),
            "planners": bundled.bundled_planners, "robots": bundled.bundled_robots}[kind]()


def complete(kind: str):
    """A shell-completion callback offering the bundled names of ``kind`` that start with what
    was typed (standard library only: it runs at every Tab)."""

    def names(incomplete: str) -> list[str]:
        return [n for n in _bundled(kind) if n.startswith(incomplete)]

    return names


def print_list(kind: str, as_json: bool = False) -> int:
    """``--list``: the bundled ``kind`` (scenarios or sweeps), one ``NAME<TAB>description`` line
    each on stdout (``--json``: one object)."""
    from ..loading import read_config_file

    rows = [(name, str(read_config_file(path).get("description", ""))) for name, path in _bundled(kind).items()]
    if as_json:
        import json

        print(json.dumps({kind: [{"name": n, "description": d} for n, d in rows]}))
    else:
        for name, desc in rows:
            print(f"{name}\t{desc}")
    return 0


# ---------------------------------------------------------------------------------------------
# kernels


def prepare_kernels(units, jobs: int | None = None, load: bool = True) -> None:
    """Load or compile the kernels ``units`` (``warmup.py``) before the command's work. When some
    must compile (numba's cache is cold for them: the first run after an install or an upgrade),
    say so first: ``eadfa: compiling kernels, once, ~N s``; the cold ones compile in parallel
    processes (``jobs``, default: every core). ``load=False``: only compile what is cold, for
    work that runs in other processes."""
    from .. import warmup

    jobs = warmup.default_jobs() if jobs is None else jobs
    todo = warmup.cold(units)
    if todo:
        note(f"compiling kernels, once, ~{warmup.estimate_s(todo, jobs)} s")
    with deferred_interrupt():
        report = warmup.ensure(units, jobs=jobs, load=load)
    for name, (how, seconds) in report.items():
        info(f"kernels {name}: {how} in {seconds:.2f} s")


@contextlib.contextmanager
def deferred_interrupt():
    """Ctrl-C held until the block ends, then raised: numba loads its cached machine code through
    ctypes callbacks, where a KeyboardInterrupt is printed as "Exception ignored" and lost."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    from .. import interrupts

    old = signal.signal(signal.SIGINT, lambda signum, frame: interrupts.record(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        interrupts.check()
