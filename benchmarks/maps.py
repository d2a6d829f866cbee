"""Benchmark problems: the Moving AI maps' longest problems and seeded generated maps.

A problem is (name, occ uint8 [rows, cols] row 0 at the bottom, start (row, col), goal (row, col),
known optimal cost in cells or None). Reachability under our movement model (8-neighbour, no corner
cutting) equals 4-connectivity, so generated start/goal pairs are checked with a 4-connected labelling.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

MOVINGAI_DIR = Path("/work/shared/data/movingai")
MOVINGAI = ("maze512-1-0", "random512-10-0", "8room_000", "AcrosstheCape")
GENERATED = ("random", "rooms", "maze")


@dataclass(frozen=True)
class Problem:
    name: str
    occ: np.ndarray
    start: tuple[int, int]  # (row, col)
    goal: tuple[int, int]
    optimal: float | None = None  # from the .scen file, cells

    @property
    def cells(self) -> int:
        return int(self.occ.size)


@cache
def movingai(name: str) -> Problem:
    """The longest problem of the .scen (last bucket, largest optimal length)."""
    from eadfa_cli.maps import load_map
    from eadfa_cli.movingai import read_scen

    grid = load_map(MOVINGAI_DIR / f"{name}.map")
    probs = read_scen(MOVINGAI_DIR / f"{name}.map.scen")
    last = max(p.bucket for p in probs)
    p = max((q for q in probs if q.bucket == last), key=lambda q: q.optimal)
    h = grid.occ.shape[0]
    start = (h - 1 - p.start[1], p.start[0])
    goal = (h - 1 - p.goal[1], p.goal[0])
    rows, cols = grid.occ.shape
    return Problem(f"{name} {cols}×{rows} (.scen line {p.line})", grid.occ, start, goal, p.optimal)


# ---------------------------------------------------------------------------------------------
# generators (deterministic: numpy default_rng(seed))


def gen_random(n: int, density: float = 0.2, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return (rng.random((n, n)) < density).astype(np.uint8)


def gen_rooms(n: int, room: int = 40, seed: int = 2) -> np.ndarray:
    """Square rooms of ``room`` cells behind 1-cell walls; every wall between two rooms has one door
    of 2-5 cells at a random place, and a quarter of them a second door."""
    rng = np.random.default_rng(seed)
    occ = np.zeros((n, n), np.uint8)
    lines = list(range(room, n - 1, room + 1))
    for w in lines:
        occ[w, :] = 1
        occ[:, w] = 1
    bounds = [0] + [w + 1 for w in lines]
    ends = lines + [n]
    for w in lines:  # doors through the wall at row w (and, transposed, column w)
        for lo, hi in zip(bounds, ends):
            for _ in range(1 + (rng.random() < 0.25)):
                width = int(rng.integers(2, 6))
                a = int(rng.integers(lo, max(lo + 1, hi - width)))
                occ[w, a:a + width] = 0
                width = int(rng.integers(2, 6))
                a = int(rng.integers(lo, max(lo + 1, hi - width)))
                occ[a:a + width, w] = 0
    return occ


def gen_maze(n: int, corridor: int = 2, seed: int = 3) -> np.ndarray:
    """A perfect maze (iterative depth-first backtracker) with ``corridor``-wide passages, 1-cell walls."""
    rng = np.random.default_rng(seed)
    p = corridor + 1
    m = (n - 1) // p  # maze cells per side
    occ = np.ones((n, n), np.uint8)
    visited = np.zeros((m, m), bool)
    moves = np.array([(0, 1), (1, 0), (0, -1), (-1, 0)])

    def carve(r, c):
        occ[1 + r * p:1 + r * p + corridor, 1 + c * p:1 + c * p + corridor] = 0

    stack = [(0, 0)]
    visited[0, 0] = True
    carve(0, 0)
    while stack:
        r, c = stack[-1]
        opts = [(r + dr, c + dc) for dr, dc in moves
                if 0 <= r + dr < m and 0 <= c + dc < m and not visited[r + dr, c + dc]]
        if not opts:
            stack.pop()
            continue
        nr, nc = opts[int(rng.integers(len(opts)))]
        visited[nr, nc] = True
        carve(nr, nc)
        r0, c0 = 1 + min(r, nr) * p, 1 + min(c, nc) * p  # knock out the wall between them
        if nr != r:
            occ[r0 + corridor, c0:c0 + corridor] = 0
        else:
            occ[r0:r0 + corridor, c0 + corridor] = 0
        stack.append((nr, nc))
    return occ


GENERATORS = {"random": gen_random, "rooms": gen_rooms, "maze": gen_maze}


def far_apart(occ: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]]:
    """The free cells of the largest 4-connected component nearest the two opposite corners."""
    from scipy.ndimage import label

    lab, _ = label(occ == 0)
    counts = np.bincount(lab.ravel())
    counts[0] = 0
    big = lab == int(np.argmax(counts))
    rr, cc = np.nonzero(big)
    n0, n1 = occ.shape
    i = int(np.argmin(rr + cc))
    j = int(np.argmax(rr + cc))
    return (int(rr[i]), int(cc[i])), (int(rr[j]), int(cc[j]))


@cache
def generated(kind: str, n: int) -> Problem:
    occ = GENERATORS[kind](n)
    start, goal = far_apart(occ)
    return Problem(f"{kind} {n}×{n}", occ, start, goal, None)


def problems(quick: bool) -> list[Problem]:
    if quick:
        return [movingai("maze512-1-0"), movingai("random512-10-0"), generated("rooms", 1000)]
    return ([movingai(m) for m in MOVINGAI]
            + [generated(k, n) for n in (1000, 2000) for k in GENERATED])
