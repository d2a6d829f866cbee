"""The 30x30 S2 sensitivity sweep (``s2-sensitivity``): ea-dfa's reach and clean rates against the
corridor squares' phase and the local-goal switch radius, for each way of seeing the squares."""

from __future__ import annotations

from pathlib import Path

from ..render.tables import text_table
from ..stats import wilson_interval
from ..sweep import SweepConfig
from .cells import CellSum, group_cells
from .plots import plots_against
from .text import MISSING, axis_value_text, outcomes_text
from .verdicts import Section, sweep_section

SWEEP = "s2-sensitivity"
PHASE = "obstacles.2.start_time"  # corr-1's; the zip moves the four corridor squares together
RADIUS = "local_planner.switch_radius"


def _rate(k: int, n: int) -> str:
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} ({100 * k / n:.0f} %, {100 * lo:.0f}-{100 * hi:.0f})" if n else MISSING


@sweep_section(SWEEP)
def sensitivity_section(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> Section:
    sec = Section(["## ea-dfa on 30x30 S2: the corridor's phase and the switch radius", "",
                   "Rows: the corridor squares' common start time (s; their shuttle's period is 8 s, so 4 s "
                   "reverses the phase). Columns: the local-goal switch radius (cells). Each cell: runs that "
                   "reached, and (below) runs that reached with 0 contacts, with the 95 % Wilson interval.", ""])
    swept = [s for s in sums if PHASE in s.key and RADIUS in s.key]
    phases = sorted({float(s.key[PHASE]) for s in swept})
    radii = sorted({float(s.key[RADIUS]) for s in swept})
    for label, grp in group_cells(swept, [PHASE, RADIUS, *sw.zip], sw):
        reach, clean = [], []
        for ph in phases:
            row = {float(s.key[RADIUS]): s for s in grp if float(s.key[PHASE]) == ph}
            reach.append([axis_value_text(ph)] + [_rate(row[r].reached, row[r].n) if r in row else MISSING
                                                  for r in radii])
            clean.append([axis_value_text(ph)] + [_rate(row[r].clean, row[r].n) if r in row else MISSING
                                                  for r in radii])
        head = ["start time s"] + [f"radius {axis_value_text(r)}" for r in radii]
        total = sum(s.n for s in grp)
        outcomes: dict[str, int] = {}
        for s in grp:
            for o, c in s.outcomes.items():
                outcomes[o] = outcomes.get(o, 0) + c
        sec.lines += [f"### {label}", "", "Reached:", "", *text_table(head, reach), "",
                      "Reached with 0 contacts:", "", *text_table(head, clean), "",
                      f"All {total} runs: {outcomes_text(outcomes)}.", ""]
    if swept:
        sec.plots = plots_against(out_dir, swept, PHASE, ("success", "clean_success", "contacts"), "start time s",
                                  series_exclude=list(sw.zip))
    return sec
