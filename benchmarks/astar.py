"""Benchmark 1: one A* query, eadfa's numba kernel against pyastar2d, scikit-image, networkx and the
plain-Python reference, on the same problems in the same run."""

from __future__ import annotations

import importlib.util
import math

import numpy as np

from . import maps
from .common import COMPILE_COLUMNS, ROOT, Table, compile_rows, compile_times, measure

SQRT2 = math.sqrt(2.0)
REF_LIMIT_S = 20.0  # the plain-Python reference runs only where one query is predicted below this
NX_MAX_CELLS = 1_100_000  # networkx: graph of 2000x2000 (16 M edges) needs ~10 GB and minutes to build

COLUMNS = [("map", "map", "s"), ("method", "method", "s"), ("median_s", "median ms", "ms"),
           ("range", "min–max ms", "range_ms"), ("ratio", "peer / eadfa", "x"), ("cost", "cost", "f"),
           ("our_len", "len (our rule)", "f"), ("cuts", "corner cuts", "d"), ("expansions", "expanded", "d"),
           ("exp_per_s", "exp/s", "M"), ("note", "note", "s")]

COMPILE_CODE = """
import json, time
t0 = time.perf_counter()
import numpy as np
from eadfa_cli.kernels.astar import astar_grid
t1 = time.perf_counter()
occ = np.zeros((8, 8), np.uint8)
astar_grid(occ, 0, 63)
t2 = time.perf_counter()
astar_grid(occ, 0, 63)
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_s": t2 - t1, "second_s": t3 - t2}))
"""


def _reference():
    spec = importlib.util.spec_from_file_location("eadfa_tests_reference", ROOT / "tests" / "reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def path_metrics(occ: np.ndarray, cells) -> tuple[float, int]:
    """(length under our rule: 1 / sqrt 2 per step, number of diagonal steps that cut a corner)."""
    p = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    if len(p) < 2:
        return 0.0, 0
    d = np.abs(np.diff(p, axis=0))
    diag = (d[:, 0] == 1) & (d[:, 1] == 1)
    a, b = p[:-1][diag], p[1:][diag]
    cuts = int(((occ[a[:, 0], b[:, 1]] != 0) | (occ[b[:, 0], a[:, 1]] != 0)).sum())
    return float(np.where(diag, SQRT2, 1.0).sum()), cuts


def nx_graph(occ: np.ndarray):
    """Our movement model as a networkx graph: 8-neighbour, 1 / sqrt 2, a diagonal needs both
    orthogonal neighbours free. Nodes are flat indices row*cols+col."""
    import networkx as nx

    rows, cols = occ.shape
    free = occ == 0
    idx = np.arange(occ.size).reshape(occ.shape)
    edges = []
    # E, N (orthogonal), NE, NW (diagonal with both orthogonals free)
    e = free[:, :-1] & free[:, 1:]
    edges.append((idx[:, :-1][e], idx[:, 1:][e], 1.0))
    nn = free[:-1, :] & free[1:, :]
    edges.append((idx[:-1, :][nn], idx[1:, :][nn], 1.0))
    ne = free[:-1, :-1] & free[1:, 1:] & free[:-1, 1:] & free[1:, :-1]
    edges.append((idx[:-1, :-1][ne], idx[1:, 1:][ne], SQRT2))
    edges.append((idx[:-1, 1:][ne], idx[1:, :-1][ne], SQRT2))
    g = nx.Graph()
    g.add_nodes_from(idx[free].tolist())
    for u, v, w in edges:
        g.add_weighted_edges_from(zip(u.tolist(), v.tolist(), [w] * len(u)))
    return g


def bench_problem(prob, table, peers, state, runs, ref_limit):
    """Every method on one problem; appends rows to ``table``."""
    from eadfa_cli.kernels.astar import astar_grid

    pyastar2d, MCP_Geometric, nx, ref = peers
    occ = prob.occ
    rows, cols = occ.shape
    s = prob.start[0] * cols + prob.start[1]
    t = prob.goal[0] * cols + prob.goal[1]
    label = prob.name

    tm, (path, cost, exp) = measure(lambda: astar_grid(occ, s, t), runs)
    base = tm.median
    note = "" if prob.optimal is None else (
        ".scen optimum matched" if abs(cost - prob.optimal) <= 1e-4 * max(1, prob.optimal)
        else f".scen optimum {prob.optimal} MISMATCH")
    table.rows.append({"map": label, "method": "eadfa (numba)", "median_s": base, "range": (tm.lo, tm.hi),
                       "ratio": 1.0, "cost": cost, "our_len": cost, "cuts": 0, "expansions": int(exp),
                       "exp_per_s": exp / base, "note": note, "timing": tm.as_dict()})

    def row(method, tm, cost=None, cells=None, expansions=None, note=""):
        our_len, cuts = path_metrics(occ, cells) if cells is not None else (None, None)
        table.rows.append({"map": label, "method": method, "median_s": tm.median, "range": (tm.lo, tm.hi),
                           "ratio": tm.median / base, "cost": cost, "our_len": our_len, "cuts": cuts,
                           "expansions": expansions,
                           "exp_per_s": expansions / tm.median if expansions else None,
                           "note": note, "timing": tm.as_dict()})

    if pyastar2d is not None:
        w = np.where(occ == 0, 1.0, np.inf).astype(np.float32)
        tp, pp = measure(lambda: pyastar2d.astar_path(w, prob.start, prob.goal, allow_diagonal=True), runs)
        row("pyastar2d (C++)", tp, cost=float(len(pp) - 1), cells=pp,
            note="own rule, see notes")

    if MCP_Geometric is not None:
        c = np.where(occ == 0, 1.0, np.inf)

        def mcp():
            m = MCP_Geometric(c, fully_connected=True)
            cum, _ = m.find_costs([prob.start], [prob.goal])
            return cum[prob.goal], m.traceback(prob.goal)

        tk, (kc, kp) = measure(mcp, runs)
        row("skimage MCP_Geometric", tk, cost=float(kc), cells=kp,
            note="cuts corners")

    if nx is not None:
        if occ.size <= NX_MAX_CELLS:
            tb, g = measure(lambda: nx_graph(occ), 1, warmup=0)

            def octile(u, v):
                dy, dx = abs(u // cols - v // cols), abs(u % cols - v % cols)
                return SQRT2 * min(dx, dy) + abs(dx - dy)

            seen = set()

            def counting(u, v, d):
                seen.add(u)
                return d["weight"]

            nx.astar_path(g, s, t, heuristic=octile, weight=counting)  # untimed: counts expansions
            tn, npath = measure(lambda: nx.astar_path(g, s, t, heuristic=octile, weight="weight"), runs)
            ncost = nx.path_weight(g, npath, "weight")
            same = abs(ncost - cost) <= 1e-9 * max(1.0, cost)
            row("networkx astar_path", tn, cost=ncost, cells=np.column_stack(np.divmod(np.asarray(npath), cols)),
                expansions=len(seen) + 1,
                note=f"cost {'= eadfa' if same else '≠ eadfa!'}; build {tb.median:.1f} s")
            table.rows[-1]["cost_equal"] = same
            del g
        else:
            table.rows.append({"map": label, "method": "networkx astar_path",
                               "note": f"skipped: > {NX_MAX_CELLS / 1e6:.1f} M cells"})

    predicted = exp / state["ref_rate"]
    if predicted <= ref_limit:
        lists = occ.tolist()
        tr, (rpath, rcost, rexp) = measure(lambda: ref.astar(lists, prob.start, prob.goal), runs)
        state["ref_rate"] = rexp / tr.median
        same = ([divmod(int(v), cols) for v in path] == [tuple(c) for c in rpath]
                and rexp == exp and (rcost == cost or not rpath))
        row("plain-Python reference", tr, cost=rcost, cells=rpath, expansions=rexp,
            note="same path, cost, expansions as eadfa" if same else "DIFFERS from eadfa!")
        table.rows[-1]["identical"] = same
    else:
        table.rows.append({"map": label, "method": "plain-Python reference",
                           "note": f"skipped: ~{predicted:.0f} s > {ref_limit:.0f} s"})


def run(quick: bool, out: dict) -> list[Table]:
    runs = 5
    table = Table("A*: one query (times in ms; ratio = peer median / eadfa median, same run)", COLUMNS)
    notes = table.notes
    try:
        import pyastar2d
    except ImportError as exc:
        pyastar2d = None
        notes.append(f"pyastar2d skipped: cannot import ({exc})")
    try:
        from skimage.graph import MCP_Geometric
    except ImportError as exc:
        MCP_Geometric = None
        notes.append(f"scikit-image skipped: cannot import ({exc})")
    try:
        import networkx as nx
    except ImportError as exc:
        nx = None
        notes.append(f"networkx skipped: cannot import ({exc})")
    ref = _reference()
    ref_limit = 5.0 if quick else REF_LIMIT_S

    state = {"ref_rate": 60_000.0}  # reference expansions/s: a guess until its first run measures it
    for prob in maps.problems(quick):
        bench_problem(prob, table, (pyastar2d, MCP_Geometric, nx, ref), state, runs, ref_limit)

    notes += [
        "pyastar2d: every move costs the weight of the cell entered, so a diagonal costs 1 like an orthogonal "
        "step (its 'cost' = steps); it cuts corners (no check of the orthogonal neighbours) and uses the "
        "Chebyshev heuristic; it does not report expansions. Its cost is NOT comparable with ours; "
        "'len (our rule)' is its path re-measured with 1/sqrt2 steps.",
        "skimage MCP_Geometric: Dijkstra (no heuristic) with sqrt2 diagonals that may cut corners, so its "
        "cost can be below ours; time includes building the MCP object (it has no reusable query API "
        "without re-running find_costs); expansions not reported.",
        f"networkx: graph of our movement model, built once outside the timing; only on maps ≤ {NX_MAX_CELLS:,} "
        "cells. Expansions counted in an untimed run (distinct expanded nodes + goal).",
        f"plain-Python reference: only where a query is predicted ≤ {ref_limit:.0f} s "
        "(from its measured expansions/s); its path, cost (bit for bit) and expansion count are "
        "compared with eadfa's.",
        f"{runs} timed runs after 1 warm-up for every method.",
    ]
    ct = compile_times(COMPILE_CODE, 2 if quick else 5)
    out["compile_astar"] = ct
    comp = Table("A* kernel: numba compile time (fresh processes; cold = empty NUMBA_CACHE_DIR)",
                 COMPILE_COLUMNS, compile_rows("astar_grid", ct))
    return [table, comp]
