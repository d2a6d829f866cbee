"""Output files are written to a temporary file beside the target and renamed into place, so an
interrupted command never leaves a half-written file."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import InputFileError


def check_output_path(path: str | os.PathLike, what: str = "output") -> Path:
    p = Path(path)
    if p.is_dir():
        raise InputFileError(f"{what} path is a directory", source=str(p))
    if not p.name or p.name in (".", ".."):
        raise InputFileError(f"{what} path names no file", source=str(p) or repr(str(path)))
    parent = p.parent if str(p.parent) else Path(".")
    if parent.exists() and not parent.is_dir():
        raise InputFileError(f"{what} folder {str(parent)!r} is not a folder", source=str(p))
    if not parent.is_dir():
        raise InputFileError(f"{what} folder {str(parent)!r} does not exist", source=str(p))
    if not os.access(parent, os.W_OK):
        raise InputFileError(f"{what} folder {str(parent)!r} is not writable", source=str(p))
    return p


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, what: str = "output") -> Iterator[Path]:
    """Yield a temporary path in the target's folder; on success rename it onto ``path``."""
    p = check_output_path(path, what)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part" + p.suffix, dir=p.parent or ".")
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        # mkstemp makes the file 0600; give the output the mode a plain open() would have
        # (an existing target's mode, else 0666 minus the umask)
        os.chmod(tmp_path, _target_mode(p))
        os.replace(tmp_path, p)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def _target_mode(p: Path) -> int:
    try:
        return p.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def atomic_write_text(path: str | os.PathLike, text: str, what: str = "output") -> None:
    with atomic_path(path, what) as tmp:
        tmp.write_text(text, encoding="utf-8")
