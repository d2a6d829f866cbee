"""The calibration of Table 5's adaptive gains (``table5-gain-scan``): the average speed against the
gain k of beta = beta0 * (1 + k * rho), and the gains the calibration rule picks from the runs.

The rule, fixed before the runs (docs/reproduction.md), reads the paper's description of its
strategies: adaptive-1 "slightly increases" the safety weight and travels "marginally lower" than
fixed, adaptive-3 adjusts "excessively", adaptive-2 lies between them. Over the scanned gains
G (k > 0):

- adaptive-1: the smallest k in G whose mean speed (reached runs) is below fixed's (k = 0) by
  Welch's t-test at alpha = 0.05;
- adaptive-3: the largest k in G;
- adaptive-2: the largest k in G strictly between them and at most their midpoint.
"""

from __future__ import annotations

from pathlib import Path

from ..render.tables import text_table
from ..stats import welch
from ..sweep import SweepConfig
from .cells import CellSum, group_cells
from .judge import mean_text, values
from .plots import plots_against
from .text import MISSING, axis_value_text, outcomes_text
from .verdicts import Section, sweep_section

SWEEP = "table5-gain-scan"
GAIN = "local_planner.weighting_params.k"


def calibrate(cells: list[CellSum]) -> tuple[float, float, float] | str:
    """(adaptive-1, adaptive-2, adaptive-3) gains by the rule, or why the rule picks none."""
    by_k = {float(s.key[GAIN]): s for s in cells if GAIN in s.key}
    if 0.0 not in by_k:
        return "the scan has no k = 0 (fixed) cell"
    fixed = values(by_k[0.0], "avg_speed")
    gains = sorted(k for k in by_k if k > 0)
    slower = [k for k in gains if _slower(values(by_k[k], "avg_speed"), fixed)]
    if not slower:
        return "no gain slows the robot below fixed (Welch, alpha = 0.05)"
    k1, k3 = slower[0], gains[-1]
    between = [k for k in gains if k1 < k < k3 and k <= 0.5 * (k1 + k3)]
    if not between:
        return f"no scanned gain lies between adaptive-1 (k = {k1:g}) and adaptive-3 (k = {k3:g})"
    return k1, between[-1], k3


def _slower(speeds: list[float], fixed: list[float]) -> bool:
    d = welch(speeds, fixed)
    return d is not None and d.significant and d.diff < 0


@sweep_section(SWEEP)
def gain_scan_section(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> Section:
    sec = Section(["## The adaptive gains: average speed against k (calibration)", "",
                   "Speed is the mean over the runs that reached the Target, with Welch's p against k = 0; "
                   "the closest gap is the minimum over the cell's runs.", ""])
    swept = [s for s in sums if GAIN in s.key]
    for label, grp in group_cells(swept, [GAIN], sw):
        fixed = next((s for s in grp if float(s.key[GAIN]) == 0.0), None)
        body = []
        for s in sorted(grp, key=lambda s: float(s.key[GAIN])):
            speeds = values(s, "avg_speed")
            d = welch(speeds, values(fixed, "avg_speed")) if fixed is not None and s is not fixed else None
            body.append([axis_value_text(s.key[GAIN]), s.runs_text(), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}",
                         mean_text("avg_speed", speeds) if speeds else MISSING,
                         f"{d.diff:+.4f} (p = {d.p:.2g})" if d is not None else MISSING,
                         f"{s.closest:.3f}" if s.closest is not None else MISSING, outcomes_text(s.outcomes)])
        picked = calibrate(grp)
        rule = (f"adaptive-1 k = {picked[0]:g}, adaptive-2 k = {picked[1]:g}, adaptive-3 k = {picked[2]:g}"
                if isinstance(picked, tuple) else f"none ({picked})")
        sec.lines += [f"### {label}", "",
                      *text_table(["k", "runs", "reached", "clean", "avg speed (reached)", "vs k = 0",
                                   "closest gap m (min)", "outcomes"], body),
                      "", f"**Gains by the calibration rule:** {rule}.", ""]
    if swept:
        sec.plots = plots_against(out_dir, swept, GAIN, ("avg_speed", "success", "min_gap"), "k")
    return sec
