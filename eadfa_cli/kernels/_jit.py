"""The one place jit flags are set. ``NUMBA_DISABLE_JIT=1`` turns every kernel into Python."""

from numba import njit as _njit

JIT_FLAGS = {"cache": True, "nogil": True, "fastmath": False}


def njit(fn):
    return _njit(**JIT_FLAGS)(fn)
