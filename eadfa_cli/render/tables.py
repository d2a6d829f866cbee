"""rich tables built from plain result rows."""

from __future__ import annotations

from rich.table import Table


def plan_table(rows: list[dict], title: str = "") -> Table:
    t = Table(title=title)
    t.add_column("stage")
    t.add_column("plugin")
    t.add_column("length m", justify="right")
    t.add_column("vs A*", justify="right")
    t.add_column("points", justify="right")
    t.add_column("turn °", justify="right")
    t.add_column("clear m", justify="right")
    t.add_column("ms", justify="right")
    for r in rows:
        t.add_row(r["name"], r["plugin"], f"{r['length']:.4f}", f"{r['change_pct']:+.2f} %",
                  str(r["transition_points"]), f"{r['turning_deg']:.1f}", f"{r['min_clearance']:.3f}",
                  f"{1000 * r['time_s']:.2f}")
    return t
