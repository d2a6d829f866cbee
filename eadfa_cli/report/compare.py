"""The paper's four scenarios (§5.3, §5.4; Tables 7-10): the global plans and the runs of dwa,
EA-DFA (our ea-dfa) and our ea-dfa+, the paper's results beside ours, and a verdict on every
claim of ``claims.toml`` for the sweep."""

from __future__ import annotations

from pathlib import Path

from ..render.tables import text_table
from ..sweep import SweepConfig
from .cells import CellSum, group_cells
from .claims import claims_of
from .judge import judge_all, mean_text, values
from .metrics import metric_columns, metric_head
from .paper import paper_rows
from .plan_facts import PlanFacts, plan_facts
from .plots import scenario_plots
from .text import MISSING, contacts_text, outcomes_text
from .verdicts import Section, sweep_section

SWEEP = "compare"
#: the smoothness and safety table beside the paper's metrics, per scenario
SMOOTH_SAFE = ("jerk_mean", "curvature_mean", "time_in_danger", "ttc_min", "near_misses", "clearance_dynamic_min")


@sweep_section(SWEEP)
def compare_section(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> Section:
    paper = paper_rows(SWEEP)
    scenarios = list(dict.fromkeys(s.key["scenario"] for s in sums))
    claims = claims_of(SWEEP)
    facts = plan_facts(sw, scenarios)
    sec = Section(["## The four scenarios: dwa, ea-dfa, ea-dfa+ (paper vs ours)", "",
                   "The paper's EA-DFA is our `ea-dfa`; `ea-dfa+` is ours (docs/planners.md) and has no paper row. "
                   "Length, excess over the global path, travel time and speed are means over the runs that "
                   "reached the Target; contacts and outcomes count every run; the closest gap is the minimum "
                   "over the cell's runs. A cell whose seeds all gave the same run is one run "
                   "(`30 (1 distinct)`).", ""])
    sec.lines += _plan_table(facts, paper)
    groups = group_cells(sums, ["scenario", "planner"], sw)
    for label, grp in groups:
        sec.lines += [f"### {label}", ""]
        for sc in dict.fromkeys(s.key["scenario"] for s in grp):
            p = paper.get(sc, {})
            sec.lines += [f"#### {sc}", ""]
            body = []
            here = [s for s in grp if s.key["scenario"] == sc]
            for s in here:
                planner = s.key["planner"]
                paper_text = {"ea-dfa": f"EA-DFA {p.get('ea-dfa', MISSING)}",
                              "dwa": f"DWA {p.get('dwa', MISSING)}"}.get(planner, "— (ours)") if p else MISSING
                body.append([planner, s.runs_text(), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}",
                             f"{s.kind_total('static')} / {s.kind_total('dynamic')}", contacts_text(s.contacts()),
                             *(_mean(s, m) for m in ("length", "path_excess", "travel_time", "avg_speed")),
                             f"{s.closest:.3f}" if s.closest is not None else MISSING, outcomes_text(s.outcomes),
                             paper_text])
            sec.lines += text_table(["planner", "runs", "reached", "clean", "contacts static / dynamic",
                                     "contacts (total, mean/run)", "length m (reached)",
                                     "over the global path % (reached)", "travel time s (reached)",
                                     "avg speed m/s (reached)", "closest gap m (min)", "outcomes", "paper"], body)
            sec.lines += ["", "Smoothness and safety of the same runs (mean ± 95 % CI over the runs; "
                          "`eadfa metrics --list` defines each):", ""]
            cols = metric_columns(here, list(SMOOTH_SAFE))
            sec.lines += text_table(["planner", "runs", *(metric_head(n) for n in SMOOTH_SAFE)],
                                    [[s.key["planner"], str(s.n), *(c[i] for c in cols)] for i, s in enumerate(here)])
            sec.lines.append("")
    sec.verdicts = judge_all(claims, groups, facts)
    if sums:
        sec.plots = scenario_plots(out_dir, sums, ("length", "success", "contacts"))
    return sec


def _mean(s: CellSum, metric: str) -> str:
    vals = values(s, metric)
    return mean_text(metric, vals).rsplit(" ", 1)[0] if vals else MISSING


def _plan_table(facts: dict[str, PlanFacts | str], paper: dict) -> list[str]:
    """Tables 7-10: the global plan of each scenario beside the paper's."""
    body = []
    for sc, f in facts.items():
        if not isinstance(f, dict):
            body.append([sc, f, "", "", "", "", paper.get(sc, {}).get("global-path", MISSING)])
            continue
        change = 100.0 * (f["thrice_length"] / f["astar_length"] - 1.0)
        body.append([sc, f"{f['astar_length']:.4f} m, {f['astar_points']:.0f}",
                     f"{f['once_length']:.4f} m, {f['once_points']:.0f}",
                     f"{f['thrice_length']:.4f} m, {f['thrice_points']:.0f} ({change:+.2f} %)",
                     f"{f['astar_time'] * 1e6:.1f}",
                     " / ".join(f"{f[k] * 1e6:.1f}" for k in ("stage1_time", "relax_time", "stages_time")),
                     paper.get(sc, {}).get("global-path", MISSING)])
    if not body:
        return []
    return ["### The global plans (Tables 7-10)", "",
            "Planned again from each scenario's nominal start with the sweep's config; times are medians of "
            "warm plans on the machine that wrote this report (the paper's are MATLAB seconds).", "",
            *text_table(["scenario", "A* (length, points)", "once", "thrice", "A* µs",
                         "stage 1 / stages 2+3 / all three µs", "paper"], body), ""]
