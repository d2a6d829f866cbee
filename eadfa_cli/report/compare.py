"""The paper's four scenarios, dwa vs EA-DFA (and our ea-dfa+): the paper's results beside ours and
a verdict per scenario on each planner's claim."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..render.tables import text_table
from ..stats import mean_ci95
from ..sweep import SweepConfig
from .cells import CellSum, group_cells
from .metrics import metric_columns, metric_head
from .paper import paper_rows
from .plots import scenario_plots
from .text import MISSING, contacts_text, mean_ci_text, missing_cell, outcomes_text, percent_change
from .verdicts import Section, Source, Verdict, sweep_section

SWEEP = "compare"
MaybeCell = CellSum | None  # None: the sweep has no such cell
PaperRow = dict[str, Any]  # the paper's results on one scenario ({} for a scenario of ours)
OUR_TARGET = "— (ours; the acceptance asks ≥ 95 %, 0 contacts)"
#: the smoothness and safety table beside the paper's metrics, per scenario
SMOOTH_SAFE = ("jerk_mean", "curvature_mean", "time_in_danger", "ttc_min", "near_misses", "clearance_dynamic_min")


@sweep_section(SWEEP)
def compare_section(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> Section:
    paper = paper_rows(SWEEP)
    sec = Section(["## The four scenarios: dwa, ea-dfa, ea-dfa+ (paper vs ours)", "",
                   "The paper's EA-DFA is our `ea-dfa`; `ea-dfa+` is ours (SPEC §5) and has no paper row.", ""])
    for label, grp in group_cells(sums, ["scenario", "planner"], sw):
        sec.lines += [f"### {label}", ""]
        for sc in dict.fromkeys(s.key["scenario"] for s in grp):
            p = paper.get(sc, {})
            here = [s for s in grp if s.key["scenario"] == sc]
            sec.lines += [f"#### {sc}", ""]
            if p:
                sec.lines += [f"Paper's global path: {p['global-path']}.", ""]
            body = []
            for s in here:
                planner = s.key["planner"]
                paper_text = {"ea-dfa": f"EA-DFA {p.get('ea-dfa', MISSING)}",
                              "dwa": f"DWA {p.get('dwa', MISSING)}"}.get(planner, "— (ours)") if p else MISSING
                body.append([planner, str(s.n), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}",
                             f"{s.kind_total('static')} / {s.kind_total('dynamic')}", contacts_text(s.contacts()),
                             mean_ci_text(*s.reached_metric("length")),
                             mean_ci_text(*s.reached_metric("travel_time"), 1), outcomes_text(s.outcomes),
                             paper_text])
            sec.lines += text_table(["planner", "runs", "reached", "clean", "contacts static / dynamic",
                                     "contacts (total, mean/run)", "length m (reached)", "travel time s (reached)",
                                     "outcomes", "paper"], body)
            sec.lines += ["", "Smoothness and safety of the same runs (mean ± 95 % CI over the runs; "
                          "`eadfa metrics --list` defines each):", ""]
            cols = metric_columns(here, list(SMOOTH_SAFE))
            sec.lines += text_table(["planner", "runs", *(metric_head(n) for n in SMOOTH_SAFE)],
                                    [[s.key["planner"], str(s.n), *(c[i] for c in cols)] for i, s in enumerate(here)])
            sec.lines.append("")
            sec.verdicts += compare_claims(here, sc, label, p)
    if sums:
        sec.plots = scenario_plots(out_dir, sums, ("length", "success", "contacts"))
    return sec


def compare_claims(grp: list[CellSum], sc: str, label: str, paper: PaperRow) -> list[Verdict]:
    """The claims on one scenario's cells (one per planner): ea-dfa+ and ea-dfa reach with 0
    contacts (ea-dfa+'s is our own target), and the scenario's claim about dwa."""
    group = f"{sc}, {label}" if label else sc
    by_planner = {s.key["planner"]: s for s in grp}
    out = [_reaches_clean(by_planner.get("ea-dfa+"), "ea-dfa+", group, OUR_TARGET, "ours"),
           _reaches_clean(by_planner.get("ea-dfa"), "ea-dfa", group, f"EA-DFA {paper.get('ea-dfa', MISSING)}",
                          "paper")]
    dwa_claim = DWA_CLAIMS.get(sc)
    if dwa_claim is not None:
        out.append(dwa_claim(by_planner.get("dwa"), by_planner.get("ea-dfa"), group, paper))
    return out


def _reaches_clean(s: MaybeCell, name: str, group: str, paper: str, source: Source) -> Verdict:
    claim = f"{name} ≥ 95 % success with 0 contacts"
    if s is None:
        return Verdict(claim, group, None, missing_cell(name), paper, source)
    holds = s.n > 0 and s.reached / s.n >= 0.95 and s.contacts_total == 0
    return Verdict(claim, group, holds,
                   f"{name}: reached {s.reached}/{s.n} ({100.0 * s.reached / max(1, s.n):.1f} %), "
                   f"{s.contacts_total} contact events ({s.runs_with_contact} runs with a contact)", paper, source)


def _dwa_paper(paper: PaperRow) -> str:
    return f"DWA {paper.get('dwa', MISSING)}"


def _dwa_deadlocks(dwa: MaybeCell, ea_dfa: MaybeCell, group: str, paper: PaperRow) -> Verdict:
    claim = "dwa deadlocks (most runs end in deadlock / no progress)"
    if dwa is None:
        return Verdict(claim, group, None, missing_cell("dwa"), _dwa_paper(paper))
    stuck = dwa.outcomes.get("deadlock", 0) + dwa.outcomes.get("no_progress", 0)
    return Verdict(claim, group, stuck > dwa.n / 2,
                   f"dwa: {stuck}/{dwa.n} runs stuck; outcomes {outcomes_text(dwa.outcomes)}", _dwa_paper(paper))


def _dwa_longer_and_clean(dwa: MaybeCell, ea_dfa: MaybeCell, group: str, paper: PaperRow) -> Verdict:
    claim = "dwa reaches with 0 contacts on a longer path than ea-dfa"
    if dwa is None or ea_dfa is None:
        return Verdict(claim, group, None, missing_cell("dwa" if dwa is None else "ea-dfa"), _dwa_paper(paper))
    ld, cid = dwa.reached_metric("length")
    le, cie = ea_dfa.reached_metric("length")
    if ld is None or le is None:
        return Verdict(claim, group, False,
                       f"dwa reached {dwa.reached}/{dwa.n}, ea-dfa {ea_dfa.reached}/{ea_dfa.n}: no length to compare",
                       _dwa_paper(paper))
    holds = dwa.reached > dwa.n / 2 and dwa.contacts_total == 0 and ld > le
    lengths = paper.get("length", {})
    paper_change = percent_change(lengths["dwa"], lengths["ea-dfa"])
    return Verdict(claim, group, holds, f"dwa reached {dwa.reached}/{dwa.n}, {dwa.contacts_total} contact events; "
                                        f"length dwa {mean_ci_text(ld, cid)} m vs ea-dfa {mean_ci_text(le, cie)} m "
                                        f"({percent_change(ld, le)}; paper {paper_change})", _dwa_paper(paper))


def _dwa_hits_static(dwa: MaybeCell, ea_dfa: MaybeCell, group: str, paper: PaperRow) -> Verdict:
    claim = "dwa hits static obstacles"
    if dwa is None:
        return Verdict(claim, group, None, missing_cell("dwa"), _dwa_paper(paper))
    runs_static = sum(1 for r in dwa.ok if int((r.get("collisions") or {}).get("static") or 0) > 0)
    return Verdict(claim, group, dwa.kind_total("static") > 0,
                   f"dwa: {dwa.kind_total('static')} static contact events, {runs_static}/{dwa.n} runs with one "
                   f"(dynamic {dwa.kind_total('dynamic')}); outcomes {outcomes_text(dwa.outcomes)}",
                   _dwa_paper(paper))


def _dwa_several_contacts(dwa: MaybeCell, ea_dfa: MaybeCell, group: str, paper: PaperRow) -> Verdict:
    claim = "dwa has several collisions (≥ 2 contact events per run on average)"
    if dwa is None:
        return Verdict(claim, group, None, missing_cell("dwa"), _dwa_paper(paper))
    m, ci = mean_ci95([float(x) for x in dwa.contacts()])
    return Verdict(claim, group, m is not None and m >= 2.0,
                   f"dwa: {mean_ci_text(m, ci)} contacts per run ({dwa.contacts_total} in {len(dwa.ok)} runs; "
                   f"static {dwa.kind_total('static')}, dynamic {dwa.kind_total('dynamic')})", _dwa_paper(paper))


# the paper's claim about dwa on each scenario: f(dwa cell, ea-dfa cell, group label, paper row)
DWA_CLAIMS: dict[str, Callable[[MaybeCell, MaybeCell, str, PaperRow], Verdict]] = {
    "paper-20x20-s1": _dwa_deadlocks,
    "paper-20x20-s2": _dwa_longer_and_clean,
    "paper-30x30-s1": _dwa_hits_static,
    "paper-30x30-s2": _dwa_several_contacts,
}
