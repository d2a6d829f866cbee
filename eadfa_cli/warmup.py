"""The numba kernels a command needs, whether their machine code is cached, and compiling them
ahead of the work that is timed.

A kernel compiles on its first call in a process unless numba's cache (``NUMBA_CACHE_DIR``, else
``__pycache__`` beside the kernels) holds its machine code for this source and this machine; then
it loads in milliseconds. Kernels are grouped in *units*: the kernels one warm-up call reaches,
compiled together (``stages.path_stage`` with its helpers, or the whole control step); a command
loads only the units it uses. ``ensure`` loads or compiles units once per process before
anything is timed, so a run's ``compute_s`` and its stages' times never include compilation;
with ``jobs > 1`` the cold units compile at once in forked worker processes (Linux), a *group*
of units that share helpers in one worker, and this process then loads them from the cache.

``cold`` answers from numba's own cache index (its source stamp, this machine's code generator
and the function's bytecode hash), so it is right before anything compiles: a command prints its
"compiling kernels" note only when there is something to compile.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass


@dataclass(frozen=True)
class Unit:
    name: str
    kernels: tuple[str, ...]  # "module.function" in eadfa_cli/kernels/
    #: units of one group share helpers (numba compiles a helper once per process): they compile
    #: in one worker, in UNITS order, or each worker would compile the helpers again
    group: str
    #: its cold compile time on the reference machine, after the units before it in UNITS
    #: (``eadfa warm --jobs 1``; benchmarks/cli_latency.py prints it)
    cost_s: float
    warm: Callable[[], None]  # calls each kernel once, with tiny arguments of the types the core passes
    #: Python functions that only call the unit's kernels ("stages.relax"): a plugin may name them
    entries: tuple[str, ...] = ()


def _map():
    import numpy as np

    occ = np.zeros((2, 2), np.uint8)
    return np, occ, np.full((2, 2), 0.5)


def _astar() -> None:
    from .kernels.astar import astar_grid

    np, occ, _ = _map()
    astar_grid(occ, 0, 3)


def _astar_large() -> None:
    from .kernels.astar import astar_grid

    np, occ, _ = _map()
    astar_grid(occ, 0, 3, packed=False)


def _field() -> None:
    from .kernels.field import square_distance_sq

    np, occ, _ = _map()
    square_distance_sq(occ)


def _clearance() -> None:
    from .kernels.geometry import path_min_clearance, point_clearance

    np, occ, _ = _map()
    point_clearance(occ, 1.0, 0.0, 0.0, 0.5, 0.5, 1.0)
    path_min_clearance(occ, 1.0, 0.0, 0.0, np.array([[0.5, 0.5], [1.5, 1.5]]), 1.0)


def _path_shape() -> None:
    from .kernels.path_stats import path_shape

    np, _, field = _map()
    path_shape(np.array([[0.5, 0.5], [1.5, 1.5]]), field, 1.0, 0.0, 0.0)


_CORNER = [[0.5, 0.5], [1.5, 0.5], [1.5, 1.5]]


def _stages() -> None:
    from .kernels.stages import redundant_deletion, relax

    np, occ, field = _map()
    redundant_deletion(occ, field, 1.0, 0.0, 0.0, np.array(_CORNER), 0.1)
    relax(occ, field, 1.0, 0.0, 0.0, np.array(_CORNER), 0.1, 0.1, False)


def _line_of_sight() -> None:
    from .kernels.geometry import first_clear_candidate, segment_clear

    np, occ, field = _map()
    segment_clear(occ, field, 1.0, 0.0, 0.0, 0.5, 0.5, 1.5, 1.5, 0.1)
    first_clear_candidate(occ, field, 1.0, 0.0, 0.0, 0.5, 0.5, 1.5, 1.5, 0.5, 1.5, 0.1, 0.1)


def _control_step() -> None:
    """Two control steps of ea-dfa+ (predictive: both footprints) on a 3x3 map with a moving
    square, the squares' track and a line of sight: every kernel of the loop but the planner's,
    called as the loop calls them."""
    import numpy as np

    from .loading import load_scenario
    from .local_planner import LocalPlanner
    from .obstacles import build_obstacles
    from .sim.stepper import Stepper
    from .types import Grid

    scn = load_scenario(None, ['planner="ea-dfa+"', 'obstacles=[{kind="pingpong", points=[[2.5, 0.5], '
                                                    '[2.5, 1.5]], speed=0.2}]'])[0]
    grid = Grid(occ=np.zeros((3, 3), np.uint8))
    planner = LocalPlanner(scn.local_planner, scn.robot, grid, np.full((3, 3), 0.5))  # the field: a unit of its own
    obstacles = build_obstacles(scn.obstacles, 0, False, 0.0, 0.0)
    stepper = Stepper(planner, grid, obstacles, 0.5, 0.5, 0.0, 2, scn.sim.pause_radius)
    for _ in range(2):
        stepper.step((2.5, 2.5), 1, (2.5, 2.5))
    obstacles.track(np.arange(3) * scn.local_planner.dt)
    obstacles.position(0, 0.0)
    from dataclasses import replace

    from .sim.perturb import motion_warp  # perturbed true motion (sim.motion_stop / motion_speed)

    warped = replace(obstacles, warp=motion_warp(scn.sim.model_copy(update={"motion_stop": 0.5}), 0, 1, 10.0))
    Stepper(planner, grid, warped, 0.5, 0.5, 0.0, 2, scn.sim.pause_radius).step((2.5, 2.5), 1, (2.5, 2.5))
    warped.track(np.arange(3) * scn.local_planner.dt)
    warped.position(0, 0.0)
    from .kernels.geometry import point_clearance  # a recovery's free directions (sim/recovery.py)

    point_clearance(grid.occ, 1.0, 0.0, 0.0, 0.5, 0.5, 1.0)
    from .kernels.geometry import segment_clearance  # the local goal's line of sight (sim/goals.py)

    segment_clearance(grid.occ, 1.0, 0.0, 0.0, 0.5, 0.5, 2.5, 2.5, 1e-6, 1e-6)


UNITS: dict[str, Unit] = {u.name: u for u in (
    Unit("astar", ("astar._astar_packed",), "astar", 1.5, _astar),
    Unit("clearance-field", ("field.square_distance_sq",), "field", 0.65, _field),
    Unit("path-shape", ("path_stats.path_shape",), "path-shape", 0.3, _path_shape),
    Unit("stages", ("stages.path_stage",), "stages", 2.5, _stages, ("stages.redundant_deletion", "stages.relax")),
    Unit("clearance", ("geometry.point_clearance", "geometry.path_min_clearance"), "geometry", 0.7, _clearance),
    Unit("line-of-sight", ("geometry.segment_clear", "geometry.first_clear_candidate"), "geometry", 0.4,
         _line_of_sight),
    Unit("control-step", ("rollout.dwa_rollouts", "rollout.combine_footprints", "scoring.assess", "scoring.choose",
                          "world.advance", "world.obstacle_states", "world.obstacle_track", "world.obstacle_position",
                          "world.advance_warped", "world.warped_states", "world.warped_track", "world.obstacle_clock",
                          "geometry.segment_clearance", "geometry.point_clearance"),
         "geometry", 11.0, _control_step),
    Unit("astar-large", ("astar._astar_general",), "astar-large", 3.2, _astar_large),
)}
#: what planning needs before its optimiser chain (A*, the clearance field, the stage statistics)
PLAN = ("astar", "clearance-field", "clearance", "path-shape")
#: the control loop's own kernels, beside the planner's
LOOP = ("control-step",)
#: numba's own start (its typing and target contexts), paid once by the first compile of a process
NUMBA_START_S = 0.5

_done: set[str] = set()


def unit_of(kernel: str) -> str:
    """The unit that compiles ``kernel`` ("stages.relax")."""
    for u in UNITS.values():
        if kernel in u.kernels or kernel in u.entries:
            return u.name
    raise KeyError(f"no warm-up unit compiles kernel {kernel!r}")


def chain_units(chain) -> tuple[str, ...]:
    """The units of the kernels an optimiser chain (``global_planner.build_chain``) declares."""
    return tuple(dict.fromkeys(unit_of(k) for link in chain for k in link.optimizer.kernels))


def units_for(scn, loop: bool = False) -> tuple[str, ...]:
    """The units a plan (``loop``: a run) of scenario ``scn`` needs."""
    from .global_planner import build_chain

    chain = chain_units(build_chain(scn.global_planner))
    return tuple(dict.fromkeys(PLAN + chain + (LOOP if loop else ())))


def _jit_enabled() -> bool:
    from numba.core import config

    return not config.DISABLE_JIT


def _dispatcher(kernel: str):
    import importlib

    module, _, name = kernel.rpartition(".")
    return getattr(importlib.import_module(f"eadfa_cli.kernels.{module}"), name)


def _cached(kernel: str) -> bool:
    """Whether numba holds machine code of ``kernel`` for this process: compiled or loaded here,
    or in the cache for this source (stamp), this machine (code generator) and bytecode."""
    disp = _dispatcher(kernel)
    if disp.overloads:
        return True
    try:
        cache = disp._cache
        index = cache._cache_file._load_index()  # {} when absent or stale (another source stamp)
        probe = cache._index_key(None, disp.targetctx.codegen())  # (sig, machine, bytecode hashes)
    except Exception:  # no cache for this function, or an index numba could not read either
        return False
    return any(key[1:] == probe[1:] for key in index)


def cache_dir() -> str | None:
    """Where numba keeps the kernels' machine code (None without the JIT or its cache)."""
    if not _jit_enabled():
        return None
    try:
        return str(_dispatcher(UNITS["astar"].kernels[0])._cache.cache_path)
    except AttributeError:
        return None


def cold(units: Iterable[str]) -> list[str]:
    """The units with a kernel that would compile now (none without numba's JIT)."""
    todo = [u for u in dict.fromkeys(units) if u not in _done]
    if not todo or not _jit_enabled():
        return []
    return [u for u in todo if not all(_cached(k) for k in UNITS[u].kernels)]


def default_jobs() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _can_fork() -> bool:
    import multiprocessing as mp

    return sys.platform.startswith("linux") and "fork" in mp.get_all_start_methods()


def _batches(units: list[str]) -> list[tuple[str, ...]]:
    """``units`` by group (UNITS order within each): one worker's task each, costliest first."""
    groups: dict[str, list[str]] = {}
    for name in UNITS:
        if name in units:
            groups.setdefault(UNITS[name].group, []).append(name)
    return sorted((tuple(g) for g in groups.values()), key=lambda g: -sum(UNITS[u].cost_s for u in g))


def _schedule(units: list[str], jobs: int) -> list[float]:
    """Each worker's reference compile seconds when the costliest batch goes first to the least
    loaded worker (what the pool's queue does)."""
    batches = _batches(units)
    loads = [0.0] * max(1, min(jobs, len(batches)))
    for batch in batches:
        loads[loads.index(min(loads))] += sum(UNITS[u].cost_s for u in batch)
    return loads


def estimate_s(units: list[str], jobs: int = 1) -> int:
    """Seconds (rounded up) that compiling ``units`` takes on the reference machine."""
    if not units:
        return 0
    if jobs <= 1 or not _can_fork():
        jobs = 1
    return math.ceil(NUMBA_START_S + max(_schedule(units, jobs)))


def _compile_in_worker(batch: tuple[str, ...]) -> list[tuple[str, float, str | None]]:
    out: list[tuple[str, float, str | None]] = []
    for name in batch:
        t0 = time.perf_counter()
        try:
            UNITS[name].warm()
        except Exception as exc:  # this process compiles it again, and reports the error if it recurs
            out.append((name, time.perf_counter() - t0, f"{type(exc).__name__}: {exc}"))
        else:
            out.append((name, time.perf_counter() - t0, None))
    return out


def _worker_signals() -> None:
    """A forked worker's signals: the default SIGTERM (the pool ends its idle workers with it,
    and the parent's handler would print a traceback for each), and Ctrl-C left to the parent."""
    import signal

    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _compile_in_workers(units: list[str], jobs: int) -> dict[str, float]:
    """Compile ``units`` in forked workers, a group per task; returns each unit's seconds (one
    that failed in its worker is left out: the caller compiles it again, and sees the error if
    it recurs)."""
    import multiprocessing as mp

    from numba.core.registry import cpu_target

    # numba's typing and target contexts are built on a process's first compile (~0.4 s): build
    # them here, once, for every worker forked below
    cpu_target.typing_context.refresh()
    cpu_target.target_context.refresh()
    done: dict[str, float] = {}
    batches = _batches(units)
    with mp.get_context("fork").Pool(min(jobs, len(batches)), _worker_signals) as pool:
        for results in pool.imap_unordered(_compile_in_worker, batches):
            done.update((name, seconds) for name, seconds, error in results if error is None)
    return done


def ensure(units: Iterable[str], jobs: int = 1, load: bool = True) -> dict[str, tuple[str, float]]:
    """Load or compile the kernels of ``units``, each unit once per process. With ``jobs > 1``
    and more than one cold unit, the cold ones compile at once in up to ``jobs`` forked worker
    processes (Linux; elsewhere one after the other here), which leave their machine code in
    numba's cache for this process to load. ``load=False``: only fill the cache (a process whose
    work runs in other processes, such as a sweep's parent): warm units are left alone, and what
    the workers compiled is not loaded here.

    Returns, for each unit done now, ("compiled" or "loaded", seconds): a unit compiled by a
    worker reports the worker's compile time."""
    todo = [u for u in dict.fromkeys(units) if u not in _done]
    if not todo:
        return {}
    unknown = [u for u in todo if u not in UNITS]
    if unknown:
        raise KeyError(f"unknown warm-up unit(s) {', '.join(unknown)} (known: {', '.join(UNITS)})")
    compiling = set(cold(todo))
    by_worker = {}
    if jobs > 1 and len(_batches(sorted(compiling))) > 1 and _can_fork():
        by_worker = _compile_in_workers(sorted(compiling), jobs)
    report = {}
    for name in todo:
        if not load and (name not in compiling or name in by_worker):
            if name in by_worker:
                report[name] = ("compiled", by_worker[name])
            continue
        t0 = time.perf_counter()
        UNITS[name].warm()
        seconds = time.perf_counter() - t0
        if name in by_worker:
            report[name] = ("compiled", by_worker[name])
        else:
            report[name] = ("compiled" if name in compiling else "loaded", seconds)
        _done.add(name)
    return report
