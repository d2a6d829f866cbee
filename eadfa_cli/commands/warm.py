"""Compile every numba kernel ahead, so no later command pauses to compile.

Examples:

  # after installing or upgrading eadfa, or in a Docker image's build
  eadfa warm

  # one process at a time (default: every core)
  eadfa warm --jobs 1

The machine code goes to numba's cache (NUMBA_CACHE_DIR if set, else __pycache__ beside the kernels), where every later eadfa process loads it. Each kernel group is reported on stderr, compiled or already cached, with its time. Exit codes: 0 done.
"""

from __future__ import annotations

import time
from typing import Annotated

import typer

from ._common import Quiet, Verbose


def warm(
    jobs: Annotated[int | None, typer.Option(min=1, metavar="N", help="Compile in N processes at once "
                                                                      "(default: every core).")] = None,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> int:
    """Compile every numba kernel ahead, so no later command pauses to compile."""
    from .. import warmup
    from ._common import info, note, set_verbosity

    set_verbosity(quiet, verbose)
    jobs = warmup.default_jobs() if jobs is None else jobs
    units = list(warmup.UNITS)
    info(f"numba cache: {warmup.cache_dir() or 'none (caching is off)'}; {jobs} process(es)")
    todo = warmup.cold(units)
    if todo:
        note(f"compiling kernels, once, ~{warmup.estimate_s(todo, jobs)} s")
    t0 = time.perf_counter()
    report = warmup.ensure(units, jobs=jobs)
    total = time.perf_counter() - t0
    for name, (how, seconds) in report.items():
        kernels = ", ".join(warmup.UNITS[name].kernels)
        note(f"{name}: {'compiled' if how == 'compiled' else 'already compiled, loaded'} in {seconds:.2f} s "
             f"({kernels})")
    compiled = sum(1 for how, _ in report.values() if how == "compiled")
    note(f"{len(report)} kernel groups ready in {total:.1f} s ({compiled} compiled, "
         f"{len(report) - compiled} already cached)")
    return 0
