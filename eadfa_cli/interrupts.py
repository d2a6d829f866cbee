"""Ctrl-C and SIGTERM that Python would drop.

Python raises ``KeyboardInterrupt`` wherever the program happens to be when SIGINT arrives.
Raised inside a finaliser or a weak-reference callback (matplotlib's artists, freed during garbage
collection while a GIF's frames are drawn) or inside a ctypes callback, it is printed as
"Exception ignored" and lost: the command would carry on and write its outputs. So the command
line's signal handlers record every SIGINT and SIGTERM here (``record``), and the places that
commit work (``io.atomic_path``, before it renames a finished file into place) and the long loops
call ``check``, which raises the interrupt again. Outside the command line nothing is recorded and
``check`` does nothing.
"""

from __future__ import annotations

import signal


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is (a KeyboardInterrupt: whatever cleans up after
    Ctrl-C, a temporary output file, a sweep's workers, cleans up after it too)."""


_seen: list[int] = []


def record(signum: int) -> None:
    _seen.append(signum)


def reset() -> None:
    """Forget the signals of an earlier command run in this process."""
    _seen.clear()


def pending() -> bool:
    """Whether a SIGINT or SIGTERM was recorded."""
    return bool(_seen)


def terminated() -> bool:
    """Whether a SIGTERM was recorded."""
    return signal.SIGTERM in _seen


def check() -> None:
    """Raise the recorded interrupt (``Terminated`` for SIGTERM), if any."""
    if _seen:
        raise Terminated() if terminated() else KeyboardInterrupt


def on_sigint(signum, frame):
    """The command line's SIGINT handler: Python's own (raise KeyboardInterrupt), recorded."""
    record(signum)
    raise KeyboardInterrupt


def on_sigterm(signum, frame):
    """The command line's SIGTERM handler: raise ``Terminated``, recorded."""
    record(signum)
    raise Terminated()
