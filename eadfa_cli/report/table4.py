"""Table 4 of the paper, the saturation threshold k_sat: its table beside ours and a verdict on
every claim of ``claims.toml`` for the sweep. The paper's time column is its planning (compute)
time, so ours is the run's compute time; its 4× row (23.46 m in 18.2 s, 1.29 m/s, above v_max)
cannot be a travel time."""

from __future__ import annotations

from pathlib import Path

from ..render.tables import text_table
from ..sweep import SweepConfig, run_specs
from .cells import CellSum, find_cell, group_cells
from .claims import claims_of
from .judge import judge_all, mean_text, values
from .paper import paper_rows
from .plots import plots_against
from .text import MISSING, axis_value_text, contacts_text
from .verdicts import Section, sweep_section

SWEEP = "table4-saturation"
K_SAT = "local_planner.k_sat"
NO_PAPER_ROW = {"length": MISSING, "collisions": MISSING, "time": MISSING, "note": ""}


@sweep_section(SWEEP)
def table4_section(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> Section:
    paper = {float(k): row for k, row in paper_rows(SWEEP).items()}
    sec = Section(["## Table 4: saturation threshold k_sat (paper vs ours)", "",
                   "Compute time (the paper's planning time), travel time and length are means over the runs "
                   "that reached the Target; contacts count every run. d_sat is the gap at which the safety "
                   "term saturates in this configuration.", ""])
    swept = [s for s in sums if K_SAT in s.key]
    if not swept:
        sec.lines += ["The sweep does not vary `local_planner.k_sat`: no Table 4 comparison.", ""]
    groups = group_cells(swept, [K_SAT], sw)
    for label, grp in groups:
        d_sat = {s.key[K_SAT]: _d_sat(sw, s) for s in grp}
        body = []
        for k in sorted({float(s.key[K_SAT]) for s in grp} | set(paper)):
            s = find_cell(grp, K_SAT, k)
            p = paper.get(k, NO_PAPER_ROW)
            if s is None:
                ours = [MISSING] * 8
            else:
                d = d_sat.get(s.key[K_SAT])
                ours = [s.runs_text(), f"{d:.3f}" if d is not None else MISSING, f"{s.reached}/{s.n}",
                        f"{s.clean}/{s.n}", contacts_text(s.contacts()),
                        *(_mean(s, m) for m in ("compute_s", "travel_time", "length"))]
            body.append([f"{axis_value_text(k)}×", *ours, p["time"], p["length"], p["collisions"], p["note"]])
        sec.lines += [f"### {label}", ""]
        sec.lines += text_table(["k_sat", "runs", "d_sat m", "reached", "clean", "contacts (total, mean/run)",
                                 "compute time s (reached)", "travel time s (reached)", "length m (reached)",
                                 "paper: planning time s", "paper: length m", "paper: collisions", "paper: note"],
                                body)
        sec.lines.append("")
        sec.lines += _identical(grp, d_sat)
    sec.verdicts = judge_all(claims_of(SWEEP), groups)
    if swept:
        sec.plots = plots_against(out_dir, swept, K_SAT, ("contacts", "success", "travel_time", "length"), "k_sat")
    return sec


def _mean(s: CellSum, metric: str) -> str:
    vals = values(s, metric)
    return mean_text(metric, vals).rsplit(" ", 1)[0] if vals else MISSING


def _identical(grp: list[CellSum], d_sat: dict) -> list[str]:
    """A line for each set of cells that are the same runs, seed by seed."""
    classes: list[list[CellSum]] = []
    for s in sorted(grp, key=lambda s: float(s.key[K_SAT])):
        for c in classes:
            if c[0].identical_to(s):
                c.append(s)
                break
        else:
            classes.append([s])
    lines = []
    for c in (c for c in classes if len(c) > 1):
        ks = [axis_value_text(s.key[K_SAT]) + "×" for s in c]
        gaps = [d_sat.get(s.key[K_SAT]) for s in c]
        why = f" (d_sat = {' / '.join(f'{g:.3f}' for g in gaps)} m)" if None not in gaps else ""
        lines += [f"**Identical cells:** {', '.join(ks[:-1])} and {ks[-1]} are the same runs, seed by seed{why}; "
                  "a claim comparing them is indistinguishable.", ""]
    return lines


def _d_sat(sw: SweepConfig, s: CellSum) -> float | None:
    """The cell's saturation gap, from its own configuration (None when it does not load)."""
    from ..errors import EadfaError
    from ..local_planner import LocalPlanner
    from ..world import load_world

    spec = next((r for r in run_specs(sw) if r.cell.key == s.key), None)
    if spec is None:
        return None
    try:
        scn, _, grid = load_world(spec.source, list(spec.overrides), {})
        return float(LocalPlanner(scn.local_planner, scn.robot, grid).d_sat)
    except EadfaError:
        return None
