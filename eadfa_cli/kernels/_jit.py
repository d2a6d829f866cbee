"""The one place jit flags are set. ``NUMBA_DISABLE_JIT=1`` turns every kernel into Python."""

import functools
import hashlib
from pathlib import Path

from numba.core import config, types
from numba.core.registry import CPUDispatcher

JIT_FLAGS = {"cache": True, "nogil": True, "fastmath": False}


class Kernel(CPUDispatcher):
    """numba's CPU dispatcher, but a call from another kernel is compiled for its arguments' plain
    types: a variable that holds a constant at one point of the caller (``k = 0`` before a loop)
    no longer compiles a second specialisation for ``Literal[int](0)`` beside the ``int64`` one
    (it did for ``stages._run_end`` and ``astar._sift_up``: 0.8 s and 0.3 s of a cold start).
    No kernel asks for a literal, so the machine code run is the same."""

    def get_call_template(self, args, kws):
        return super().get_call_template(tuple(types.unliteral(a) for a in args),
                                         {k: types.unliteral(v) for k, v in kws.items()})


def sources_digest(directory: Path) -> bytes:
    """A digest of every ``*.py`` file in ``directory`` (names and contents)."""
    h = hashlib.sha256()
    for path in sorted(Path(directory).glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.digest()


@functools.lru_cache(maxsize=1)
def kernels_digest() -> bytes:
    """``sources_digest`` of this package: part of every kernel's cache stamp."""
    return sources_digest(Path(__file__).parent)


def _stamp_with_all_kernels(disp):
    """numba stamps a cached kernel with its own file only, so machine code that inlined or
    linked a helper from another file outlived a change to that helper (a kernel kept running the
    old helper until its own file changed). The stamp also holds the digest of every kernel file:
    a change to any of them recompiles them all, once. (``_cache_file._source_stamp`` is numba's
    own attribute, compared with the stamp in the cache index on every load; a numba without it
    keeps its own stamp, and ``tests/test_warmup.py`` then fails.)"""
    cache_file = getattr(getattr(disp, "_cache", None), "_cache_file", None)
    if cache_file is not None and hasattr(cache_file, "_source_stamp"):
        cache_file._source_stamp = (cache_file._source_stamp, kernels_digest())


def _jit(fn, **options):
    if config.DISABLE_JIT:
        return fn
    options = {**JIT_FLAGS, **options}
    cache = options.pop("cache")
    disp = Kernel(py_func=fn, locals={}, targetoptions={"nopython": True, "boundscheck": None, **options})
    if cache:
        disp.enable_caching()
        _stamp_with_all_kernels(disp)
    return disp


def njit(fn):
    return _jit(fn)


def inner(fn):
    """``njit`` for a function only kernels call: no Python entry point and no C callback
    (``no_cpython_wrapper``, ``no_cfunc_wrapper``), whose argument unboxing and boxing numba
    otherwise generates and compiles for every function."""
    return _jit(fn, no_cpython_wrapper=True, no_cfunc_wrapper=True)


def helper(fn):
    """A kernel's helper that allocates nothing, compiled without numba's runtime (``_nrt=False``,
    an option numba's own tests use): the arrays it is passed are then not reference counted at
    every call. Those counts are calls to atomic increments and decrements, one pair per array
    argument and call, and were a third of the stage kernels' time on the paper's maps, whose
    visibility tests take 0.1 us each. Same machine arithmetic otherwise.

    Only kernels call it: it gets no Python entry point (``no_cpython_wrapper``, no C callback),
    whose argument unboxing was a tenth of the stages' compile time. A test reaches one through a
    kernel of its own."""
    return _jit(fn, _nrt=False, no_cpython_wrapper=True, no_cfunc_wrapper=True)
