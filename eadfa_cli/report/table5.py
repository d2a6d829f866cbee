"""Table 5 of the paper, the safety-weight strategies: its table beside ours and a verdict on every
claim of ``claims.toml`` for the sweep. The strategies' gains are calibrated on another scenario
(``table5-gain-scan``; docs/reproduction.md says which), so this sweep judges them held out."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..render.tables import text_table
from ..sweep import SweepConfig
from .cells import SAFETY_FORM, CellSum, find_cell, group_cells
from .claims import claims_of
from .judge import judge_all, mean_text, values
from .paper import paper_rows
from .plots import plots_against
from .text import MISSING, contacts_text
from .verdicts import Section, Verdict, sweep_section

SWEEP = "table5-strategies"
WEIGHTING = "local_planner.weighting"
STRATEGIES = ("fixed", "adaptive-1", "adaptive-2", "adaptive-3")
NO_PAPER_ROW = {"speed": MISSING, "time": MISSING, "collisions": MISSING, "note": ""}
CONTACT_CLAIMS = {"t5-fixed-collides": "fixed", "t5-a1-collides": "adaptive-1"}


@sweep_section(SWEEP)
def table5_section(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> Section:
    paper = paper_rows(SWEEP)
    sec = Section(["## Table 5: safety-weight strategies (paper vs ours)", "",
                   "Speed, length and travel time (the paper's planning time: its Table 5 times are its paths "
                   "at its speeds) are means over the runs that reached the Target; contacts count every run; "
                   "the closest gap is the minimum over the cell's runs.", ""])
    swept = [s for s in sums if WEIGHTING in s.key]
    if not swept:
        sec.lines += ["The sweep does not vary `local_planner.weighting`: no Table 5 comparison.", ""]
    groups = group_cells(swept, [WEIGHTING], sw)
    for label, grp in groups:
        body = []
        for w in dict.fromkeys([*STRATEGIES, *(str(s.key[WEIGHTING]) for s in grp)]):
            s = find_cell(grp, WEIGHTING, w)
            p = paper.get(w, NO_PAPER_ROW)
            if s is None:
                ours = [MISSING] * 8
            else:
                ours = [s.runs_text(), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}", contacts_text(s.contacts()),
                        *(_mean(s, m) for m in ("avg_speed", "length", "travel_time")),
                        f"{s.closest:.3f}" if s.closest is not None else MISSING]
            body.append([w, *ours, p["speed"], p["time"], p["collisions"], p["note"]])
        sec.lines += [f"### {label}", ""]
        sec.lines += text_table(["strategy", "runs", "reached", "clean", "contacts (total, mean/run)",
                                 "avg speed m/s (reached)", "length m (reached)", "travel time s (reached)",
                                 "closest gap m (min)", "paper: avg speed", "paper: planning time s",
                                 "paper: collisions", "paper: note"], body)
        sec.lines.append("")
    form = str(sw.base.get(SAFETY_FORM, "guarded"))
    verdicts = judge_all(claims_of(SWEEP), groups)
    cells = {label: {w: find_cell(grp, WEIGHTING, w) for w in STRATEGIES} for label, grp in groups}
    sec.verdicts = [_with_closest(v, cells.get(v.group, {}), form) for v in verdicts]
    if swept:
        order = [*(w for w in STRATEGIES if find_cell(swept, WEIGHTING, w)),
                 *(str(s.key[WEIGHTING]) for s in swept)]
        sec.plots = plots_against(out_dir, swept, WEIGHTING, ("avg_speed", "contacts", "clean_success"), "strategy",
                                  categories=list(dict.fromkeys(order)))
    return sec


def _mean(s: CellSum, metric: str) -> str:
    vals = values(s, metric)
    return mean_text(metric, vals).rsplit(" ", 1)[0] if vals else MISSING


def _with_closest(v: Verdict, cell: dict[str, CellSum | None], form: str) -> Verdict:
    """A "collides" claim that does not hold, with how close each strategy came (the sweep's own
    figures) and the rule of the safety form that kept the robot clear."""
    w = CONTACT_CLAIMS.get(v.id)
    s = cell.get(w) if w else None
    if s is None or v.holds is True or s.contacts_total or s.closest is None:
        return v
    others = ", ".join(f"{o} {c.closest:.3f} m" for o, c in cell.items()
                       if o != w and c is not None and c.closest is not None)
    rule = ("in the guarded form no chosen rollout may touch, so a contact needs a square to drive into the robot"
            if str(s.key.get(SAFETY_FORM, form)) != "endpoint"
            else "even the endpoint form's end-gap braking check chose no rollout that touched")
    return dataclasses.replace(v, reason=f"{v.reason}; its closest approach over {len(s.ok)} runs was "
                                         f"{s.closest:.3f} m (others: {others}): {rule}")
