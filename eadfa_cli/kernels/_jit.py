"""The one place jit flags are set. ``NUMBA_DISABLE_JIT=1`` turns every kernel into Python."""

from numba import njit as _njit

JIT_FLAGS = {"cache": True, "nogil": True, "fastmath": False}


def njit(fn):
    return _njit(**JIT_FLAGS)(fn)


def helper(fn):
    """A kernel's helper that allocates nothing, compiled without numba's runtime (``_nrt=False``,
    an option numba's own tests use): the arrays it is passed are then not reference counted at
    every call. Those counts are calls to atomic increments and decrements, one pair per array
    argument and call, and were a third of the stage kernels' time on the paper's maps, whose
    visibility tests take 0.1 us each. Same machine arithmetic otherwise."""
    return _njit(_nrt=False, **JIT_FLAGS)(fn)


def inline(fn):
    """``helper`` inlined by numba itself into each caller (``inline="always"``): for a small
    helper probed in a loop, where a call costs as much as its work. Each inlined site adds
    compile time, so callers should have one site."""
    return _njit(inline="always", _nrt=False, **JIT_FLAGS)(fn)
