"""The jit layer (``kernels/_jit.py``): helpers linked into their kernels without machine code of
their own, and the memo of numba's call typing. Both only change how long a cold start compiles;
these tests hold them to giving the same answers."""

from __future__ import annotations

import json
import math
import operator
import os
import subprocess
import sys

import pytest
from conftest import ROOT

from eadfa_cli.kernels import _jit

pytestmark = pytest.mark.skipif(bool(_jit.config.DISABLE_JIT), reason="numba's JIT is disabled")

# (segment a-b, box) -> the distance, by hand: apart along x, a point off a corner, crossing
CASES = [((0.0, 0.0, 1.0, 0.0, 2.0, -1.0, 3.0, 1.0), 1.0),
         ((0.0, 3.0, 0.0, 3.0, 1.0, 1.0, 2.0, 2.0), math.sqrt(2.0)),
         ((0.0, 1.5, 3.0, 1.5, 1.0, 1.0, 2.0, 2.0), 0.0),
         ((0.0, 4.0, 4.0, 0.0, 0.0, 0.0, 1.0, 1.0), 1.0 * math.sqrt(2.0))]


RUN = """
import json, sys
from eadfa_cli.kernels import _jit
from eadfa_cli.kernels.geometry import point_box_dist, segment_box_dist
values = [segment_box_dist(*a) for a in json.loads(sys.argv[1])]
helpers = []
for cres in point_box_dist.overloads.values():
    engine = cres.library.codegen._engine
    helpers.append([type(cres.library).__name__, engine.is_symbol_defined(cres.fndesc.mangled_name)])
print(json.dumps({"values": values, "cache_hits": len(segment_box_dist.stats.cache_hits), "helpers": helpers,
                  "helper_cache": type(point_box_dist._cache).__name__}))
"""


def test_helpers_are_linked_into_their_kernel_and_cached_only_with_it(tmp_path):
    """``segment_box_dist`` (a kernel) calls ``point_box_dist`` (``inner``), which calls
    ``axis_excess`` (``helper``). A cold process compiles the helpers into a link-only library (no
    machine code of their own in numba's engine, nothing of theirs cached) and the kernel gets the
    distances by hand; a second process loads the kernel from the cache, computes the same and
    compiles no helper."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    args = json.dumps([a for a, _ in CASES])
    outs = []
    for _ in range(2):
        r = subprocess.run([sys.executable, "-c", RUN, args], capture_output=True, text=True, cwd=ROOT, env=env,
                           timeout=300)
        assert r.returncode == 0, r.stderr
        outs.append(json.loads(r.stdout))
    cold, warm = outs
    assert cold["values"] == pytest.approx([w for _, w in CASES], abs=1e-12)
    assert warm["values"] == cold["values"]
    assert cold["cache_hits"] == 0 and cold["helpers"] == [["_LinkOnlyLibrary", False]]
    assert cold["helper_cache"] == "NullCache"
    assert warm["cache_hits"] == 1 and warm["helpers"] == []


def _fnty(fn):
    from numba.core.registry import cpu_target

    ctx = cpu_target.typing_context
    ctx.refresh()
    return ctx, ctx.resolve_value_type(fn)


@pytest.mark.parametrize("fn, args", [
    (operator.add, ("float64", "float64")),
    (operator.add, ("int64", "float64")),
    (operator.lt, ("uint64", "uint64")),
    (operator.floordiv, ("int64", "int64")),
    (math.sqrt, ("float64",)),
    (math.floor, ("float64",)),
    (abs, ("int64",)),
], ids=lambda v: getattr(v, "__name__", str(v)))
def test_the_call_type_memo_answers_what_numba_resolves(fn, args):
    from numba.core import types

    ctx, fnty = _fnty(fn)
    argtys = tuple(getattr(types, a) for a in args)
    fresh = type(fnty).get_call_type.__wrapped__(fnty, ctx, argtys, {})
    first = fnty.get_call_type(ctx, argtys, {})
    again = fnty.get_call_type(ctx, argtys, {})
    assert first == fresh and again is first
    assert fnty.get_impl_key(first) == fnty.get_impl_key(fresh)


def test_the_call_type_memo_keeps_literal_arguments_apart_and_no_failure():
    from numba.core import errors, types

    ctx, fnty = _fnty(operator.add)
    one, two = types.IntegerLiteral(1), types.IntegerLiteral(2)
    a = fnty.get_call_type(ctx, (one, types.int64), {})
    b = fnty.get_call_type(ctx, (two, types.int64), {})
    assert a == type(fnty).get_call_type.__wrapped__(fnty, ctx, (one, types.int64), {})
    assert b == type(fnty).get_call_type.__wrapped__(fnty, ctx, (two, types.int64), {})
    bad = (types.unicode_type, types.float64)
    for _ in range(2):  # a failed resolution raises every time: nothing is kept for it
        with pytest.raises(errors.TypingError):
            fnty.get_call_type(ctx, bad, {})
    assert (id(ctx), bad, ()) not in fnty.__dict__.get("_call_type_memo", {})


TWIN = """
import json
import numpy as np
from eadfa_cli.kernels.geometry import border_dist, point_clearance
occ = np.zeros((4, 4), np.uint8)
occ[2, 3] = 1  # the square [3, 4] x [2, 3]
d = point_clearance(occ, 1.0, 0.0, 0.0, 2.5, 1.5, 10.0)  # a kernel that calls border_dist
linked = [type(c.library).__name__ for c in border_dist._linked.overloads.values()]
before = len(border_dist.overloads)
e = border_dist(2.5, 1.5, 0.0, 0.0, 4.0, 4.0)  # from Python
print(json.dumps([d, linked, before, len(border_dist.overloads), e]))
"""


def test_a_twin_compiles_link_only_for_kernels_and_with_an_entry_point_for_python(tmp_path):
    """``border_dist`` (``twin``): a kernel's call compiles only its link-only twin; a call from
    Python then compiles the Python entry point, and both give the distances by hand (the point
    (2.5, 1.5) is 1.5 m from the map's border and 0.5 m off the blocked square in x and y)."""
    r = subprocess.run([sys.executable, "-c", TWIN], capture_output=True, text=True, cwd=ROOT,
                       env={**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}, timeout=300)
    assert r.returncode == 0, r.stderr
    d, linked, before, after, e = json.loads(r.stdout)
    assert d == pytest.approx(math.sqrt(0.5), abs=1e-12) and e == 1.5
    assert linked == ["_LinkOnlyLibrary"] and before == 0 and after == 1


def test_a_plugins_own_numba_kernel_can_call_the_geometry_kernels():
    """A plugin's loop compiled with plain ``numba.njit`` (docs/plugins.md) calls a twin
    (``border_dist``) and a kernel (``segment_box_dist``): 1.5 m to the border plus 1.0 m
    between the segment and the box."""
    import numba

    from eadfa_cli.kernels.geometry import border_dist, segment_box_dist

    @numba.njit(cache=False)
    def plugin_loop(x):
        return border_dist(x, 1.5, 0.0, 0.0, 4.0, 4.0) + segment_box_dist(0.0, 0.0, 1.0, 0.0, 2.0, -1.0, 3.0, 1.0)

    assert plugin_loop(2.5) == pytest.approx(2.5, abs=1e-12)
    assert border_dist(2.5, 1.5, 0.0, 0.0, 4.0, 4.0) == 1.5
