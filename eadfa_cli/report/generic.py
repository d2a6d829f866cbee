"""What every report has, whatever the sweep: the table of all cells, and (for a sweep with no
section of its own) plots against each swept key."""

from __future__ import annotations

from pathlib import Path

from ..render.tables import text_table
from ..sweep import SweepConfig
from .cells import CellSum
from .plots import all_numeric, plots_against, scenario_plots
from .text import axis_value_text, contacts_text, mean_ci_text, outcomes_text, short_key

GENERIC_METRICS = ("success", "contacts", "length", "travel_time", "avg_speed")


def generic_plots(out_dir: Path, sums: list[CellSum], sw: SweepConfig) -> list[tuple[str, str]]:
    """Plots against each grid key with more than one value and against the first zipped key;
    against the scenario when nothing is swept."""
    plots = []
    for k in (k for k in sw.grid if len(sw.grid[k]) > 1):
        plots += plots_against(out_dir, sums, k, GENERIC_METRICS, short_key(k), series_exclude=list(sw.zip))
    if sw.zip:
        z = next(iter(sw.zip))
        if len(sw.zip[z]) > 1:
            cats = None if all_numeric(sw.zip[z]) else [axis_value_text(v) for v in sw.zip[z]]
            plots += plots_against(out_dir, sums, z, GENERIC_METRICS, short_key(z), series_exclude=list(sw.zip),
                                   categories=cats)
    if not plots and sums:
        plots = scenario_plots(out_dir, sums, GENERIC_METRICS)
    return plots


def cells_table(sums: list[CellSum], sw: SweepConfig) -> list[str]:
    """Every cell with runs: its swept values, counts, means ± 95 % CI and config hashes."""
    keys = ["scenario", "planner", *sw.grid, *sw.zip]
    head = [short_key(k) for k in keys] + ["runs", "reached", "clean", "contacts (total, mean/run)",
                                           "length m (all)", "length m (reached)", "travel time s (reached)",
                                           "avg speed m/s (all)", "closest gap m (min)", "outcomes", "errors",
                                           "config hash"]
    body = []
    for s in sums:
        body.append([axis_value_text(s.key.get(k)) for k in keys] + [
            s.runs_text(), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}", contacts_text(s.contacts()),
            mean_ci_text(*s.all_runs_metric("length")), mean_ci_text(*s.reached_metric("length")),
            mean_ci_text(*s.reached_metric("travel_time"), 1), mean_ci_text(*s.all_runs_metric("avg_speed"), 4),
            f"{s.closest:.3f}" if s.closest is not None else "—", outcomes_text(s.outcomes),
            str(s.row.get("errors", 0)), ", ".join(s.hashes()) or "—"])
    return text_table(head, body)
