"""The one place jit flags are set. ``NUMBA_DISABLE_JIT=1`` turns every kernel into Python.

Four decorators: ``njit`` for a kernel Python calls, ``twin`` for one that kernels call and only
tests call from Python, ``inner`` for a function only kernels call, ``helper`` for one of those
that allocates nothing. The last three are compiled into their callers with no machine code of
their own (``_LinkOnlyLibrary``), which is most of what a cold start saves."""

import functools
import hashlib
from pathlib import Path

from numba.core import config, types
from numba.core.codegen import JITCodeLibrary
from numba.core.compiler import Compiler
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


class _LinkOnlyLibrary(JITCodeLibrary):
    """The machine code library of a function only kernels call (``inner``, ``helper``): its LLVM
    module is linked into each kernel that calls it, and optimised and emitted there, with the
    kernel. numba's own library also optimises the function's module and emits machine code for it
    alone, which nothing calls: that was half of the LLVM time of a cold ``eadfa plan``'s stage
    kernel (0.75 of 1.0 s), its helpers being optimised and emitted once per level of nesting;
    without it that kernel compiles in 0.77 of the time (medians of interleaved cold compiles).

    The kernel's module is optimised at the same level with the helpers in it, as before (numba
    links every helper's module into its caller and optimises the whole); no floating-point
    flag changes, so the arithmetic is the same (``tests/test_jit.py``)."""

    def _optimize_final_module(self):
        pass  # the kernel that links this module optimises it with its own

    def _finalize_final_module(self):
        self._finalize_dynamic_globals()
        self._finalized = True  # ready to link; never added to the execution engine


def _no_entry_point(library, fndesc, env):
    """``get_executable`` for a link-only function: the function object numba keys its
    implementation on, with no machine code behind it (as for any function without a Python
    wrapper, whose entry address numba finds to be 0), and no execution environment set in an
    engine that does not hold the function."""
    from numba import _dynfunc

    return _dynfunc.make_function(fndesc.lookup_module(), fndesc.qualname.split(".")[-1], "", 0, env, (library,))


class _LinkOnlyCompiler(Compiler):
    """numba's compiler, building a ``_LinkOnlyLibrary``. ``targetctx`` is this compilation's own
    copy of the target context (numba's ``subtarget``), so only this function's executable is
    replaced."""

    def compile_extra(self, func):
        ctx = self.state.targetctx
        self.state.library = _LinkOnlyLibrary(ctx.codegen(), func.__qualname__)
        ctx.get_executable = _no_entry_point
        return super().compile_extra(func)


def _memoise_call_types() -> None:
    """numba types each call of a builtin or operator (``a + b``, ``math.sqrt(x)``) by trying its
    typing templates in turn, at every call site: 2,450 of the 2,540 such resolutions in a cold
    ``eadfa plan``'s stage kernel repeated one already made, each failed template formatting an
    error message. Keep each function type's answer per (typing context, argument types): the
    templates answer from the types alone, and the first resolution's side effects (the
    implementation key, an overload compiled) are kept by numba as before. A function type whose
    templates change is a new type with an empty memo; a resolution that fails is not kept.
    About 15 % less compile time for A*, the clearance field and checks, 7 % for the stages."""
    from numba.core.types.functions import BaseFunction

    resolve = BaseFunction.get_call_type
    if getattr(resolve, "_eadfa_memo", False):
        return

    def get_call_type(self, context, args, kws):
        try:
            memo = self.__dict__.setdefault("_call_type_memo", {})
            key = (id(context), args, tuple(sorted(kws.items())))
            sig = memo.get(key)
        except TypeError:  # an unhashable argument type
            return resolve(self, context, args, kws)
        if sig is None:
            sig = resolve(self, context, args, kws)
            memo[key] = sig
        return sig

    get_call_type._eadfa_memo = True
    get_call_type.__wrapped__ = resolve
    BaseFunction.get_call_type = get_call_type


if not config.DISABLE_JIT:
    _memoise_call_types()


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
    pipeline = options.pop("pipeline_class", Compiler)
    cls = options.pop("dispatcher", Kernel)
    disp = cls(py_func=fn, locals={}, targetoptions={"nopython": True, "boundscheck": None, **options},
               pipeline_class=pipeline)
    if cache:
        disp.enable_caching()
        _stamp_with_all_kernels(disp)
    return disp


def njit(fn):
    return _jit(fn)


class _Twin(Kernel):
    """A kernel's dispatcher for Python calls whose calls from other kernels go to its link-only
    twin (``twin``)."""

    _linked = None

    def get_call_template(self, args, kws):
        return self._linked.get_call_template(args, kws)

    def get_overload(self, sig):  # the implementation a calling kernel links (numba's impl key)
        return self._linked.get_overload(sig)


def twin(fn):
    """``njit`` for a function that kernels call and that only tests or scripts call from Python:
    a call from Python compiles and caches it as ``njit`` does, and a call from a kernel compiles
    it as ``inner`` (no wrappers, no machine code of its own, linked into the caller). In a
    command only the kernels call it, so only the second compiles. The two are the same source
    and the same flags otherwise."""
    disp = _jit(fn, dispatcher=_Twin)
    if isinstance(disp, _Twin):
        disp._linked = inner(fn)
    return disp


def inner(fn):
    """``njit`` for a function only kernels call: no Python entry point and no C callback
    (``no_cpython_wrapper``, ``no_cfunc_wrapper``), whose argument unboxing and boxing numba
    otherwise generates and compiles for every function, and no machine code of its own
    (``_LinkOnlyLibrary``). Nothing of it is cached: each kernel that calls it is, with it."""
    return _jit(fn, no_cpython_wrapper=True, no_cfunc_wrapper=True, cache=False, pipeline_class=_LinkOnlyCompiler)


def helper(fn):
    """A kernel's helper that allocates nothing, compiled without numba's runtime (``_nrt=False``,
    an option numba's own tests use): the arrays it is passed are then not reference counted at
    every call. Those counts are calls to atomic increments and decrements, one pair per array
    argument and call, and were a third of the stage kernels' time on the paper's maps, whose
    visibility tests take 0.1 us each. Same machine arithmetic otherwise.

    Only kernels call it: it gets no Python entry point (``no_cpython_wrapper``, no C callback),
    whose argument unboxing was a tenth of the stages' compile time, and no machine code of its own
    (``_LinkOnlyLibrary``). A test reaches one through a kernel of its own."""
    return _jit(fn, _nrt=False, no_cpython_wrapper=True, no_cfunc_wrapper=True, cache=False,
                pipeline_class=_LinkOnlyCompiler)
