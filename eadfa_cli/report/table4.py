"""Table 4 of the paper, the saturation threshold k_sat: its table beside ours and its claims."""

from __future__ import annotations

from pathlib import Path

from ..render.tables import text_table
from ..sweep import SweepConfig
from .cells import CellSum, find_cell, group_cells
from .paper import paper_claim, paper_rows
from .plots import plots_against
from .text import (
    MISSING,
    axis_value_text,
    contacts_text,
    mean_ci_text,
    missing_cell,
    outcomes_text,
    percent_change,
    value_text,
)
from .verdicts import Section, Verdict, sweep_section

SWEEP = "table4-saturation"
K_SAT = "local_planner.k_sat"
NO_PAPER_ROW = {"length": MISSING, "collisions": MISSING, "note": ""}


@sweep_section(SWEEP)
def table4_section(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> Section:
    paper = {float(k): row for k, row in paper_rows(SWEEP).items()}
    sec = Section(["## Table 4: saturation threshold k_sat (paper vs ours)", ""])
    swept = [s for s in sums if K_SAT in s.key]
    if not swept:
        sec.lines += ["The sweep does not vary `local_planner.k_sat`: no Table 4 comparison.", ""]
    for label, grp in group_cells(swept, [K_SAT], sw):
        body = []
        for k in sorted({float(s.key[K_SAT]) for s in grp} | set(paper)):
            s = find_cell(grp, K_SAT, k)
            p = paper.get(k, NO_PAPER_ROW)
            if s is None:
                ours = [MISSING] * 6
            else:
                ours = [str(s.n), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}", contacts_text(s.contacts()),
                        mean_ci_text(*s.reached_metric("travel_time")), mean_ci_text(*s.reached_metric("length"))]
            body.append([f"{axis_value_text(k)}×", *ours, p["length"], p["collisions"], p["note"]])
        sec.lines += [f"### {label}", ""]
        sec.lines += text_table(["k_sat", "runs", "reached", "clean", "contacts (total, mean/run)",
                                 "travel time s (reached)", "length m (reached)", "paper: length m",
                                 "paper: collisions", "paper: note"], body)
        sec.lines.append("")
        sec.verdicts += table4_claims(grp, label)
    if swept:
        sec.plots = plots_against(out_dir, swept, K_SAT, ("contacts", "success", "travel_time", "length"), "k_sat")
    return sec


def table4_claims(grp: list[CellSum], label: str) -> list[Verdict]:
    """The claims of Table 4 on one group of cells (one cell per k_sat)."""
    cell = {k: find_cell(grp, K_SAT, k) for k in (0.5, 1.0, 2.0, 3.0, 4.0, 5.0)}
    return [_contacts_at_half(cell[0.5], label), _clean_and_faster_at_2(cell[2.0], cell[1.0], label),
            _never_reaches_at_5(cell[5.0], label), _length_grows_2_to_4(cell[2.0], cell[3.0], cell[4.0], label)]


def _contacts_at_half(s: CellSum | None, label: str) -> Verdict:
    claim, paper = "0.5× has contacts", paper_claim(SWEEP, "contacts-at-half")
    if s is None:
        return Verdict(claim, label, None, missing_cell("k_sat = 0.5"), paper)
    return Verdict(claim, label, s.contacts_total > 0,
                   f"{s.contacts_total} contact events in {s.n} runs ({s.runs_with_contact}/{s.n} runs with a "
                   f"contact; static {s.kind_total('static')}, dynamic {s.kind_total('dynamic')})", paper)


def _clean_and_faster_at_2(s2: CellSum | None, s1: CellSum | None, label: str) -> Verdict:
    claim = "2× has none and is faster (shorter travel time) than 1×"
    paper = paper_claim(SWEEP, "clean-and-faster-at-2")
    if s2 is None or s1 is None:
        return Verdict(claim, label, None, missing_cell("k_sat = 2" if s2 is None else "k_sat = 1"), paper)
    clean = s2.n > 0 and s2.clean == s2.n
    t2, ci2 = s2.reached_metric("travel_time")
    t1, ci1 = s1.reached_metric("travel_time")
    if t2 is None:
        faster, times = False, "2× never reaches, so it has no travel time"
    elif t1 is None:
        faster, times = True, f"2× travel time {mean_ci_text(t2, ci2)} s while 1× never reaches"
    else:
        faster = t2 < t1
        times = (f"travel time 2× {mean_ci_text(t2, ci2)} s vs 1× {mean_ci_text(t1, ci1)} s "
                 f"({percent_change(t2, t1)})")
    return Verdict(claim, label, clean and faster,
                   f"2×: {s2.clean}/{s2.n} runs reached with 0 contacts ({s2.contacts_total} contact events, "
                   f"{s2.reached}/{s2.n} reached); {times} — none: {'yes' if clean else 'no'}, "
                   f"faster: {'yes' if faster else 'no'}", paper)


def _never_reaches_at_5(s: CellSum | None, label: str) -> Verdict:
    claim, paper = "5× never reaches", paper_claim(SWEEP, "never-reaches-at-5")
    if s is None:
        return Verdict(claim, label, None, missing_cell("k_sat = 5"), paper)
    return Verdict(claim, label, s.reached == 0,
                   f"5×: reached {s.reached}/{s.n}; outcomes {outcomes_text(s.outcomes)}", paper)


def _length_grows_2_to_4(s2: CellSum | None, s3: CellSum | None, s4: CellSum | None, label: str) -> Verdict:
    claim, paper = "length grows from 2× to 4×", paper_claim(SWEEP, "length-grows-2-to-4")
    if s2 is None or s4 is None:
        return Verdict(claim, label, None, missing_cell("k_sat = 2" if s2 is None else "k_sat = 4"), paper)
    basis = "reached runs"
    metric = CellSum.reached_metric
    l2, ci2 = s2.reached_metric("length")
    l4, ci4 = s4.reached_metric("length")
    if l2 is None or l4 is None:  # a never-reaching cell: compare the executed lengths of all runs
        basis, metric = "all runs (a cell has no reached run)", CellSum.all_runs_metric
        l2, ci2 = s2.all_runs_metric("length")
        l4, ci4 = s4.all_runs_metric("length")
    if l2 is None or l4 is None:
        return Verdict(claim, label, None, "no length recorded", paper)
    middle = f" → 3× {value_text(metric(s3, 'length')[0], 2)}" if s3 is not None else ""
    overlap = "CIs do not overlap" if l2 + (ci2 or 0) < l4 - (ci4 or 0) else "CIs overlap"
    return Verdict(claim, label, l4 > l2,
                   f"mean length over {basis}: 2× {mean_ci_text(l2, ci2)}{middle} → 4× {mean_ci_text(l4, ci4)} m "
                   f"({percent_change(l4, l2)}; {overlap})", paper)
