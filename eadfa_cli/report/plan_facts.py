"""The global plan of each scenario of a sweep (Tables 7-10): the A* path and its three stages,
planned again when the report is written, with the sweep's own configuration.

The plan is deterministic (from the scenario's nominal start), so its lengths and points are
exact; its times are the median of ``REPEATS`` warm plans on the machine that writes the report.
"""

from __future__ import annotations

import statistics
from typing import Any

from ..sweep import SweepConfig, run_specs

REPEATS = 9
STAGES = 3  # the paper's chain: redundant-point deletion, forward and reverse relaxation

PlanFacts = dict[str, float]  # quantity -> value (lengths m, points, times s)


def plan_facts(sw: SweepConfig, scenarios: list[str]) -> dict[str, PlanFacts | str]:
    """For each scenario: its plan quantities, or a string saying why there are none."""
    from ..errors import EadfaError
    from ..global_planner import plan
    from ..world import load_world

    specs = {}
    for spec in run_specs(sw):  # the first cell of each scenario, an ea-dfa one if there is one
        sc = spec.cell.scenario
        if sc not in specs or (spec.cell.planner == "ea-dfa" and specs[sc].cell.planner != "ea-dfa"):
            specs[sc] = spec
    out: dict[str, PlanFacts | str] = {}
    for sc in scenarios:
        if sc not in specs:
            out[sc] = f"the sweep has no {sc} cell"
            continue
        try:
            scn, _, grid = load_world(specs[sc].source, list(specs[sc].overrides), {})
            runs = [plan(grid, scn.start, scn.goal, scn.global_planner, scn.robot, map_cfg=scn.map)
                    for _ in range(REPEATS)]
        except EadfaError as exc:
            out[sc] = f"the scenario does not plan: {exc}"
            continue
        if len(runs[0].stages) != STAGES + 1:
            out[sc] = f"its chain has {len(runs[0].stages) - 1} stages, not the paper's {STAGES}"
            continue
        out[sc] = _facts(runs, float(scn.robot.v_max), int(grid.occ.size))
    return out


def _facts(runs: list[Any], v_max: float, cells: int) -> PlanFacts:
    stages = runs[0].stages
    t = [statistics.median(r.stages[i].stats.time_s for r in runs) for i in range(len(stages))]
    a, once, final = stages[0].stats, stages[1].stats, stages[-1].stats
    return {
        "astar_length": a.length, "once_length": once.length, "thrice_length": final.length,
        "astar_points": float(a.transition_points), "once_points": float(once.transition_points),
        "thrice_points": float(final.transition_points),
        "astar_time": t[0], "stage1_time": t[1], "relax_time": sum(t[2:]), "stages_time": sum(t[1:]),
        "total_time": sum(t), "saved_motion_s": (a.length - final.length) / v_max, "cells": float(cells),
    }


QUANTITY_TEXT = {
    "astar_length": "A* {:.4f} m", "once_length": "once {:.4f} m", "thrice_length": "thrice {:.4f} m",
    "astar_points": "A* {:.0f} points", "once_points": "once {:.0f} points", "thrice_points": "thrice {:.0f} points",
    "astar_time": "A* {}", "stage1_time": "stage 1 {}", "relax_time": "stages 2 + 3 {}",
    "stages_time": "the three stages {}", "total_time": "A* + stages {}",
    "saved_motion_s": "motion saved at v_max {:.2f} s",
}


def quantity_text(name: str, value: float) -> str:
    fmt = QUANTITY_TEXT.get(name, name + " {}")
    if name.endswith("_time"):
        return fmt.format(f"{value * 1e6:.1f} µs")
    return fmt.format(value)
