"""Files in and out, bounded and never destructive.

Outputs are checked before a command starts its work (``check_output_path``, ``check_output_dir``):
a path must be a regular file or a new name in a writable folder. A symbolic link is followed:
the file it points to is written (the link stays). A directory, a FIFO, a device or a socket is
refused. Outputs are then written to a temporary file beside the target and renamed into place
(``atomic_path``), so an interrupted command never leaves a half-written file; the temporary
file is named ``.NAME.eadfaPID-XXXX.partEXT`` and a later write into the same folder removes
the parts whose process is gone (a SIGKILL can leave one).

Inputs are read with a size cap (``read_limited``): the cap is checked on a regular file's size
before reading, and a FIFO or device is read no further than the cap. YAML goes through
``load_yaml``, which refuses a document whose aliases expand it beyond ``YAML_NODE_BUDGET``
nodes (a "billion laughs" bomb).
"""

from __future__ import annotations

import contextlib
import errno
import math
import os
import re
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from . import interrupts
from .errors import InputFileError

#: config files (scenarios, sweeps, presets) larger than this are refused
MAX_CONFIG_BYTES = 16 * 1024 * 1024
#: a YAML document that expands (its aliases followed) to more nodes than this is refused
YAML_NODE_BUDGET = 100_000

_KIND = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
         (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory"))


def file_kind(mode: int) -> str:
    """What a non-regular file is, in words ("a FIFO (named pipe)", ...)."""
    for test, name in _KIND:
        if test(mode):
            return name
    return "not a regular file"


# ---------------------------------------------------------------------------------------------
# outputs


def _follow(p: Path, what: str) -> Path:
    """The path an output is written to: ``p``, or the file a symbolic link ``p`` points to."""
    if not p.is_symlink():
        return p
    try:
        target = Path(os.path.realpath(p, strict=True)) if p.exists() else Path(os.path.realpath(p))
    except (OSError, RuntimeError):
        raise InputFileError(f"{what} path is a symbolic link that cannot be resolved (a loop?)",
                             source=str(p)) from None
    if target.is_symlink():  # realpath gave up inside a loop
        raise InputFileError(f"{what} path is a symbolic link that cannot be resolved (a loop?)", source=str(p))
    return target


def _probe(folder: Path, p: Path, what: str) -> None:
    """Create and remove a file in ``folder``: the one sure test that an output can be written
    there (permissions, read-only or virtual file systems). An unnamed ``O_TMPFILE`` where the
    file system has them (the folder is left untouched, even its modification time), else a
    named temporary file, removed at once."""
    def refuse(exc: OSError):
        raise InputFileError(f"{what} folder {str(folder)!r} is not writable ({exc.strerror or exc})",
                             source=str(p)) from None

    flag = getattr(os, "O_TMPFILE", 0)
    if flag:
        try:
            os.close(os.open(folder, flag | os.O_WRONLY, 0o600))
            return
        except OSError as exc:
            if exc.errno in (errno.EACCES, errno.EROFS, errno.EPERM, errno.ENOSPC, errno.EDQUOT):
                refuse(exc)
    try:
        fd, name = tempfile.mkstemp(prefix=".eadfa-probe-", dir=folder)
    except OSError as exc:
        refuse(exc)
    os.close(fd)
    os.unlink(name)


def check_output_path(path: str | os.PathLike, what: str = "output") -> Path:
    """Refuse an output path that cannot be written safely, before any work is done; return the
    path to write (the target of a symbolic link). One-line ``InputFileError`` naming ``path``."""
    if not str(path):
        raise InputFileError(f"{what} path is empty", source=repr(str(path)))
    p = Path(path)
    if not p.name or p.name in (".", "..") or str(path).endswith(os.sep):
        raise InputFileError(f"{what} path names no file", source=str(path))
    target = _follow(p, what)
    try:
        st = os.stat(target)
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as exc:
        raise InputFileError(f"{what} path cannot be examined ({exc.strerror or exc})", source=str(p)) from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise InputFileError(f"{what} path is a directory", source=str(p))
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise InputFileError(f"{what} path is {file_kind(st.st_mode)}, not a regular file: refused (the output "
                             "would replace it)", source=str(p))
    parent = target.parent if str(target.parent) else Path(".")
    shown = repr(str(p.parent)) if target is p else f"{str(parent)!r} (where the link points)"
    if parent.exists() and not parent.is_dir():
        raise InputFileError(f"{what} folder {shown} is not a folder", source=str(p))
    if not parent.is_dir():
        raise InputFileError(f"{what} folder {shown} does not exist", source=str(p))
    _probe(parent, p, what)
    return target


def check_output_dir(path: str | os.PathLike, what: str = "--out", files: tuple[str, ...] = (),
                     files_what: str = "output") -> Path:
    """An output folder: an existing folder (or a link to one) that is writable, or a new one
    whose nearest existing ancestor is a writable folder; ``files`` (names written in it) must
    each pass ``check_output_path`` (named ``files_what`` in the error). Returns the folder;
    creates nothing."""
    d = Path(path)
    if not str(path):
        raise InputFileError(f"{what} folder is empty", source=repr(str(path)))
    if d.exists() or d.is_symlink():
        try:
            st = os.stat(d)
        except OSError as exc:
            raise InputFileError(f"{what} cannot be examined ({exc.strerror or exc})", source=str(d)) from None
        if not stat.S_ISDIR(st.st_mode):
            raise InputFileError(f"{what} must be a folder, not {file_kind(st.st_mode)}"
                                 if not stat.S_ISREG(st.st_mode) else f"{what} must be a folder, not a file",
                                 source=str(d))
        _probe(d, d, what)
        for name in files:
            check_output_path(d / name, files_what)
        return d
    ancestor = d.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputFileError(f"{what}: {str(ancestor)!r} is not a folder", source=str(d))
    _probe(ancestor, d, what)
    return d


_PART = re.compile(r"^\..+\.eadfa(\d+)-[A-Za-z0-9_]+\.part")


def remove_stale_parts(folder: Path) -> list[Path]:
    """Remove the temporary files of ``atomic_path`` in ``folder`` left by a process that no
    longer runs (killed by SIGKILL or a power cut); return them."""
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = _PART.match(name)
        if m is None or int(m.group(1)) == os.getpid():
            continue
        try:
            os.kill(int(m.group(1)), 0)
            continue  # still running (or another user's): not ours to remove
        except ProcessLookupError:
            pass
        except (PermissionError, OverflowError):
            continue
        with contextlib.suppress(OSError):
            p = folder / name
            if stat.S_ISREG(os.lstat(p).st_mode):
                p.unlink()
                removed.append(p)
    return removed


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, what: str = "output") -> Iterator[Path]:
    """Yield a temporary path in the target's folder; on success rename it onto ``path`` (or onto
    the file a symbolic link ``path`` points to)."""
    p = check_output_path(path, what)
    folder = p.parent if str(p.parent) else Path(".")
    remove_stale_parts(folder)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.eadfa{os.getpid()}-", suffix=".part" + p.suffix, dir=folder)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        # mkstemp makes the file 0600; give the output the mode a plain open() would have
        # (an existing target's mode, else 0666 minus the umask)
        os.chmod(tmp_path, _target_mode(p))
        with contextlib.suppress(FileNotFoundError):  # replaced by something else meanwhile?
            mode = os.lstat(p).st_mode
            if not stat.S_ISREG(mode):
                raise InputFileError(f"{what} path became {file_kind(mode)} while the command ran: refused",
                                     source=str(path))
        interrupts.check()  # a Ctrl-C that Python dropped while the file was written: not committed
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


# ---------------------------------------------------------------------------------------------
# strict JSON


def finite_json(doc: Any, *, indent: int | None = None, **kwargs) -> str:
    """``doc`` as strict JSON (RFC 8259: no NaN, no Infinity tokens). A non-finite float is
    written as null; when ``doc`` is an object, its key ``"non_finite"`` then says where and how
    many: ``{"steps.gap_dynamic": 142}`` (list indices dropped), so that a reader can tell a
    value that was undefined or overflowed from one that is missing."""
    import json

    where: dict[str, int] = {}

    def clean(v, at):
        if isinstance(v, float) and not math.isfinite(v):
            key = re.sub(r"\[\d+\]", "", at) or "(value)"
            where[key] = where.get(key, 0) + 1
            return None
        if isinstance(v, dict):
            return {k: clean(x, f"{at}.{k}" if at else str(k)) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x, f"{at}[{i}]") for i, x in enumerate(v)]
        return v

    out = clean(doc, "")
    if where and isinstance(out, dict):
        out["non_finite"] = where
    return json.dumps(out, indent=indent, allow_nan=False, **kwargs)


# ---------------------------------------------------------------------------------------------
# inputs


def read_limited(path: Path, limit: int, what: str = "file") -> bytes:
    """The bytes of ``path``, refusing more than ``limit`` of them: a regular file by its size
    before reading it, anything else (a FIFO, a device) after reading ``limit + 1`` bytes."""
    if not path.exists():
        raise InputFileError("no such file", source=str(path))
    if path.is_dir():
        raise InputFileError(f"is a directory, not a {what}", source=str(path))
    try:
        st = os.stat(path)
        if stat.S_ISREG(st.st_mode) and st.st_size > limit:
            raise InputFileError(f"{st.st_size} bytes is larger than the {limit}-byte limit of a {what}",
                                 source=str(path))
        with open(path, "rb") as f:
            data = f.read(limit + 1)
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror or exc}", source=str(path)) from exc
    if len(data) > limit:
        raise InputFileError(f"more than the {limit}-byte limit of a {what} ({file_kind(st.st_mode)})"
                             if not stat.S_ISREG(st.st_mode) else
                             f"larger than the {limit}-byte limit of a {what}", source=str(path))
    return data


class YamlAliasBomb(ValueError):
    """A YAML document whose aliases expand to more than ``YAML_NODE_BUDGET`` nodes."""


def load_yaml(text: str) -> Any:
    """``yaml.safe_load`` that refuses a document whose aliases expand it to more than
    ``YAML_NODE_BUDGET`` nodes, or that refers to itself (``YamlAliasBomb``, a ``ValueError``):
    ten nested aliases of ten expand to billions of nodes for whoever walks the result. The node
    graph is measured before anything is built from it. A bad document raises ``yaml.YAMLError``."""
    import yaml

    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _expanded_size(node)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def _expanded_size(node) -> int:
    """Nodes in the document with every alias expanded (each node's size counted once, shared
    nodes by reference), refusing more than ``YAML_NODE_BUDGET`` or a node inside itself."""
    import yaml

    sizes: dict[int, int] = {}
    open_: set[int] = set()

    def size(n) -> int:
        key = id(n)
        if key in sizes:
            return sizes[key]
        if key in open_:
            raise YamlAliasBomb("a YAML alias refers to the node that contains it")
        open_.add(key)
        if isinstance(n, yaml.SequenceNode):
            total = 1 + sum(size(c) for c in n.value)
        elif isinstance(n, yaml.MappingNode):
            total = 1 + sum(size(k) + size(v) for k, v in n.value)
        else:
            total = 1
        open_.discard(key)
        if total > YAML_NODE_BUDGET:
            raise YamlAliasBomb(f"YAML aliases expand the document to more than {YAML_NODE_BUDGET} nodes "
                                "(an alias bomb?)")
        sizes[key] = total
        return total

    return size(node)
