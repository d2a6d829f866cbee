"""Ctrl-C while ``eadfa``'s command-line modules import (a few tenths of a second): one line,
exit 130, no traceback. Imported first by ``cli.py``, which calls ``release`` once its imports are
done (the usual KeyboardInterrupt handling takes over from there)."""

from __future__ import annotations

import signal
import sys
import threading


def _interrupted(signum, frame):
    print("eadfa: error: interrupted", file=sys.stderr)
    raise SystemExit(130)


_previous = (signal.signal(signal.SIGINT, _interrupted)
             if threading.current_thread() is threading.main_thread() else None)


def release() -> None:
    """Give SIGINT back to the handler it had before this module was imported."""
    global _previous
    if _previous is not None and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _previous)
        _previous = None
