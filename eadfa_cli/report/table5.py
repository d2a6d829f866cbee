"""Table 5 of the paper, the safety-weight strategies: its table beside ours and its claims."""

from __future__ import annotations

from pathlib import Path

from ..render.tables import text_table
from ..stats import mean_ci95
from ..sweep import SweepConfig
from .cells import SAFETY_FORM, CellSum, find_cell, group_cells
from .paper import paper_claim, paper_rows
from .plots import plots_against
from .text import MISSING, contacts_text, mean_ci_text, missing_cell, percent_change
from .verdicts import Section, Verdict, sweep_section

SWEEP = "table5-strategies"
WEIGHTING = "local_planner.weighting"
STRATEGIES = ("fixed", "adaptive-1", "adaptive-2", "adaptive-3")
NO_PAPER_ROW = {"speed": MISSING, "collisions": MISSING, "note": ""}


@sweep_section(SWEEP)
def table5_section(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> Section:
    paper = paper_rows(SWEEP)
    sec = Section(["## Table 5: safety-weight strategies (paper vs ours)", ""])
    swept = [s for s in sums if WEIGHTING in s.key]
    if not swept:
        sec.lines += ["The sweep does not vary `local_planner.weighting`: no Table 5 comparison.", ""]
    for label, grp in group_cells(swept, [WEIGHTING], sw):
        body = []
        for w in dict.fromkeys([*STRATEGIES, *(str(s.key[WEIGHTING]) for s in grp)]):
            s = find_cell(grp, WEIGHTING, w)
            p = paper.get(w, NO_PAPER_ROW)
            if s is None:
                ours = [MISSING] * 7
            else:
                ours = [str(s.n), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}", contacts_text(s.contacts()),
                        mean_ci_text(*s.all_runs_metric("avg_speed"), 4),
                        mean_ci_text(*s.reached_metric("length")), mean_ci_text(*s.reached_metric("travel_time"))]
            body.append([w, *ours, p["speed"], p["collisions"], p["note"]])
        sec.lines += [f"### {label}", ""]
        sec.lines += text_table(["strategy", "runs", "reached", "clean", "contacts (total, mean/run)",
                                 "avg speed m/s", "length m (reached)", "travel time s (reached)",
                                 "paper: avg speed", "paper: collisions", "paper: note"], body)
        sec.lines.append("")
        sec.verdicts += table5_claims(grp, label, str(sw.base.get(SAFETY_FORM, "guarded")))
    if swept:
        order = [*(w for w in STRATEGIES if find_cell(swept, WEIGHTING, w)),
                 *(str(s.key[WEIGHTING]) for s in swept)]
        sec.plots = plots_against(out_dir, swept, WEIGHTING, ("avg_speed", "contacts", "clean_success"), "strategy",
                                  categories=list(dict.fromkeys(order)))
    return sec


def table5_claims(grp: list[CellSum], label: str, form: str = "guarded") -> list[Verdict]:
    """The claims of Table 5 on one group of cells (one cell per strategy); ``form`` is the safety
    form of cells that do not sweep it."""
    cell = {w: find_cell(grp, WEIGHTING, w) for w in STRATEGIES}
    return [_speed_order(cell, label), _adaptive_2_clean(cell["adaptive-2"], label),
            _fixed_has_contacts(cell, label, form), _adaptive_1_has_contacts(cell, label, form),
            _adaptive_2_and_3_clean(cell, label), _adaptive_2_longer(cell, label)]


def _speed_order(cell: dict[str, CellSum | None], label: str) -> Verdict:
    claim = "avg speed fixed > adaptive-1 > adaptive-2 > adaptive-3"
    paper = paper_claim(SWEEP, "speed-order")
    absent = [w for w in STRATEGIES if cell[w] is None]
    if absent:
        return Verdict(claim, label, None, missing_cell(" / ".join(absent)), paper)
    speeds = [cell[w].all_runs_metric("avg_speed") for w in STRATEGIES]
    if any(m is None for m, _ in speeds):
        return Verdict(claim, label, None, "a strategy has no recorded speed", paper)
    means = [m for m, _ in speeds]
    parts = [f"{w} {mean_ci_text(m, ci, 4)}" for w, (m, ci) in zip(STRATEGIES, speeds)]
    signs = [" > " if a > b else " ≤ " for a, b in zip(means, means[1:])]
    text = parts[0] + "".join(sign + part for sign, part in zip(signs, parts[1:]))
    return Verdict(claim, label, all(a > b for a, b in zip(means, means[1:])), text + " m/s (all runs)", paper)


def _clean_text(s: CellSum, w: str) -> str:
    return (f"{w}: {s.clean}/{s.n} runs reached with 0 contacts ({s.reached}/{s.n} reached, "
            f"{s.contacts_total} contact events)")


def _adaptive_2_clean(s: CellSum | None, label: str) -> Verdict:
    claim = "adaptive-2 reaches the Target in every run with 0 contacts"
    paper = paper_claim(SWEEP, "adaptive-2-clean")
    if s is None:
        return Verdict(claim, label, None, missing_cell("adaptive-2"), paper)
    return Verdict(claim, label, s.n > 0 and s.clean == s.n, _clean_text(s, "adaptive-2"), paper)


def _why_no_contact(cell: dict[str, CellSum | None], w: str, form: str) -> str:
    """For a strategy with no contact: how close it came, beside the others (the sweep's own
    figures), and the rule of its safety form that kept it clear."""
    s = cell[w]
    if s is None or s.contacts_total or s.closest is None:
        return ""
    others = ", ".join(f"{o} {c.closest:.3f} m" for o, c in cell.items()
                       if o != w and c is not None and c.closest is not None)
    rule = ("in the guarded form no chosen rollout may touch, so a contact needs a square to drive into the robot"
            if str(s.key.get(SAFETY_FORM, form)) != "endpoint"
            else "even the endpoint form's end-gap braking check chose no rollout that touched")
    return (f"; why none: its closest approach over {len(s.ok)} runs was {s.closest:.3f} m "
            f"(others: {others}) — the robot kept clear: {rule}")


def _fixed_has_contacts(cell: dict[str, CellSum | None], label: str, form: str) -> Verdict:
    claim = "fixed has ≥ 1 contact on average"
    paper = paper_claim(SWEEP, "fixed-has-contacts")
    s = cell["fixed"]
    if s is None:
        return Verdict(claim, label, None, missing_cell("fixed"), paper)
    m, ci = mean_ci95([float(x) for x in s.contacts()])
    return Verdict(claim, label, m is not None and m >= 1.0,
                   f"fixed: {mean_ci_text(m, ci)} contacts per run ({s.contacts_total} in {len(s.ok)} runs, "
                   f"{s.runs_with_contact} runs with a contact){_why_no_contact(cell, 'fixed', form)}", paper)


def _adaptive_1_has_contacts(cell: dict[str, CellSum | None], label: str, form: str) -> Verdict:
    claim = "adaptive-1 has some contacts"
    paper = paper_claim(SWEEP, "adaptive-1-has-contacts")
    s = cell["adaptive-1"]
    if s is None:
        return Verdict(claim, label, None, missing_cell("adaptive-1"), paper)
    return Verdict(claim, label, s.contacts_total > 0,
                   f"adaptive-1: {s.contacts_total} contact events in {s.n} runs "
                   f"({s.runs_with_contact} runs with a contact){_why_no_contact(cell, 'adaptive-1', form)}", paper)


def _adaptive_2_and_3_clean(cell: dict[str, CellSum | None], label: str) -> Verdict:
    claim = "adaptive-2 and adaptive-3 have none (every run reached, 0 contacts)"
    paper = paper_claim(SWEEP, "adaptive-2-and-3-clean")
    absent = [w for w in ("adaptive-2", "adaptive-3") if cell[w] is None]
    if absent:
        return Verdict(claim, label, None, missing_cell(" / ".join(absent)), paper)
    a2, a3 = cell["adaptive-2"], cell["adaptive-3"]
    clean = all(s.n > 0 and s.clean == s.n for s in (a2, a3))
    return Verdict(claim, label, clean, f"{_clean_text(a2, 'adaptive-2')}; {_clean_text(a3, 'adaptive-3')}", paper)


def _adaptive_2_longer(cell: dict[str, CellSum | None], label: str) -> Verdict:
    claim = "adaptive-2's path is longer than fixed's"
    paper = paper_claim(SWEEP, "adaptive-2-longer")
    a2, fx = cell["adaptive-2"], cell["fixed"]
    if a2 is None or fx is None:
        return Verdict(claim, label, None, missing_cell("fixed" if fx is None else "adaptive-2"), paper)
    l2, ci2 = a2.reached_metric("length")
    lf, cif = fx.reached_metric("length")
    if l2 is None or lf is None:
        return Verdict(claim, label, None, "a strategy has no reached run to measure", paper)
    return Verdict(claim, label, l2 > lf, f"reached runs: adaptive-2 {mean_ci_text(l2, ci2)} m vs fixed "
                                         f"{mean_ci_text(lf, cif)} m ({percent_change(l2, lf)})", paper)
