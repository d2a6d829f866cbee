"""Where a sweep's runs execute: this process (one job), local worker processes, or a Dask
distributed scheduler. Each yields the runs' records as they finish.

Interruption: the workers never see Ctrl-C (SIGINT is blocked while the fork server starts, and
everything forked from it inherits that), so one Ctrl-C is one line from the parent, never a
traceback per process; on Ctrl-C, SIGTERM or any error the parent terminates its workers before it
exits, so nothing waits on a worker that is still running.
"""

from __future__ import annotations

import contextlib
import re
import signal
from collections.abc import Callable, Iterator
from typing import Any

from .errors import ConfigError

DASK_TIMEOUT_S = 10.0
_SCHEMES = ("tcp", "tls", "ws", "wss", "inproc", "ucx")


def check_dask_address(address: str) -> str:
    """A scheduler address: ``[scheme://]host[:port]``, the port 1..65535; else a ``ConfigError``
    naming ``--dask`` (checked before anything is imported or connected)."""
    m = re.fullmatch(r"(?:(?P<scheme>[a-z]+)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+)(?::(?P<port>[^:/]*))?/?",
                     address.strip())
    if not m or (m["scheme"] and m["scheme"] not in _SCHEMES):
        raise ConfigError(f"not a scheduler address: {address!r} (expected tcp://HOST:PORT)", source="--dask")
    port = m["port"]
    if port is not None and (not port.isdigit() or not 1 <= int(port) <= 65535):
        raise ConfigError(f"port {port!r} of {address!r} is not a port number 1..65535", source="--dask")
    return address.strip()


def connect_dask(address: str, timeout: float = DASK_TIMEOUT_S):
    """A ``distributed.Client`` of the scheduler at ``address``, waiting at most ``timeout`` s;
    unreachable: a one-line ``ConfigError`` (exit 2), before the sweep writes anything."""
    check_dask_address(address)
    try:
        from distributed import Client
    except ImportError:
        raise ConfigError("--dask needs the optional extra: pip install 'eadfa[dask]'") from None
    import logging

    # distributed logs every failed connection attempt; the one line below says it all
    quiet = [logging.getLogger(n) for n in ("distributed", "distributed.comm", "distributed.client")]
    levels = [lg.level for lg in quiet]
    for lg in quiet:
        lg.setLevel(logging.CRITICAL)
    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(f"cannot reach the scheduler {address} within {timeout:g} s ({why})",
                          source="--dask") from None
    finally:
        for lg, level in zip(quiet, levels, strict=True):
            lg.setLevel(level)


def run_all(todo: list, execute: Callable[[Any], dict], jobs: int, client=None) -> Iterator[dict]:
    """The records of ``execute(spec)`` for every spec of ``todo``, in the order they finish: on
    ``client`` (a Dask client) if given, else in ``jobs`` local processes (1: this process)."""
    if not todo:
        return
    if client is not None:
        from distributed import as_completed

        futures = client.map(execute, todo, pure=False)
        try:
            for fut in as_completed(futures):
                yield fut.result()
        except BaseException:
            client.cancel(futures)
            raise
        return
    if jobs <= 1:
        for spec in todo:
            yield execute(spec)
        return
    yield from _local_pool(todo, execute, jobs)


def _local_pool(todo: list, execute, jobs: int) -> Iterator[dict]:
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # not fork (the parent runs a progress thread); a fork server that has imported eadfa and
    # loaded the cached kernels once, so each worker forked from it starts warm
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(["eadfa_cli._worker_warm"])
        with _sigint_blocked():  # the fork server, and every worker forked from it, never see Ctrl-C
            from multiprocessing import forkserver

            forkserver.ensure_running()
    else:  # pragma: no cover - Windows, macOS without forkserver
        ctx = mp.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=ctx)
    try:
        futs = [pool.submit(execute, s) for s in todo]
        for fut in as_completed(futs):
            yield fut.result()
    except BaseException:  # Ctrl-C, SIGTERM, an error, or a reader that stopped early
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            with contextlib.suppress(Exception):
                proc.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


@contextlib.contextmanager
def _sigint_blocked():
    """SIGINT held back (not lost: delivered when the block ends) in this thread; what starts
    meanwhile inherits the blocked mask."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - Windows
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
