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


def run_table(s: dict) -> Table:
    """SPEC §7 run metrics as a two-column table."""
    c = s["collisions"]
    t = Table(title=f"{s['scenario']}: {s['planner']} ({s['safety_form']} safety form, seed {s['seed']})")
    t.add_column("metric")
    t.add_column("value", justify="right")
    rows = [
        ("outcome", s["outcome"]),
        ("path length (m)", f"{s['length']:.3f}"),
        ("global path (m, points)", f"{s['global_length']:.3f}, {s['global_points']}"),
        ("travel time (s)", f"{s['travel_time']:.1f}"),
        ("average speed (m/s)", f"{s['avg_speed']:.4f}"),
        ("contacts static", str(c["static"])),
        ("contacts dynamic (robot moving / standing)",
         f"{c['dynamic']} ({c['dynamic_moving']} / {c['dynamic_standing']})"),
        ("minimum gap (m)", "-" if s["min_gap"] is None else f"{s['min_gap']:.3f}"),
        ("heading change (°)", f"{s['heading_change_deg']:.1f}"),
        ("steps", str(s["steps"])),
        ("global replans", str(s["replans"])),
        ("compute (s)", f"{s['compute_s']:.3f}"),
        ("per control step (ms)", f"{s['step_ms']:.3f}"),
        ("config hash", s["config_hash"]),
    ]
    for k, v in rows:
        t.add_row(k, v)
    return t
