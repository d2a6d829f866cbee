"""Tables built from plain result rows: rich tables for the terminal, and Markdown or LaTeX text
(one writer for both, used by `eadfa sweep --format` and the sweep report)."""

from __future__ import annotations

from collections.abc import Iterable

from rich.table import Table

TEXT_FORMATS = ("markdown", "latex")

# the ten characters LaTeX treats specially in text; each maps to its text-mode spelling
LATEX_SPECIALS = {
    "\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
    "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
}


def latex_escape(text: str) -> str:
    """``text`` as LaTeX text mode prints it literally (one pass, so an escape is never escaped)."""
    return "".join(LATEX_SPECIALS.get(ch, ch) for ch in text)


def markdown_escape(text: str) -> str:
    """A table cell's text with its pipes escaped, so a ``|`` cannot split the cell."""
    return text.replace("|", "\\|")


def text_table(head: list[str], body: Iterable[list[str]], fmt: str = "markdown") -> list[str]:
    """The lines of a Markdown (pipe) table or a LaTeX ``tabular`` with a rule under the head.
    Cells are plain text; every cell is escaped for the format."""
    if fmt == "markdown":
        lines = ["| " + " | ".join(markdown_escape(h) for h in head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(markdown_escape(str(x)) for x in row) + " |" for row in body]
        return lines
    if fmt == "latex":
        lines = ["\\begin{tabular}{" + "l" * len(head) + "}",
                 " & ".join(latex_escape(h) for h in head) + " \\\\ \\hline"]
        lines += [" & ".join(latex_escape(str(x)) for x in row) + " \\\\" for row in body]
        lines.append("\\end{tabular}")
        return lines
    raise ValueError(f"unknown table format {fmt!r} (one of {', '.join(TEXT_FORMATS)})")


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


def metric_text(v) -> str:
    """A metric's value for a table: "-" when it does not exist, counts as integers, else four
    significant digits (one decimal from 1000 on)."""
    if v is None:
        return "-"
    if isinstance(v, bool) or isinstance(v, int):
        return str(int(v))
    if isinstance(v, float):
        return f"{v:.1f}" if abs(v) >= 1000 else f"{v:.4g}"
    return str(v)


def metric_label(name: str, unit: str) -> str:
    return f"{name} ({unit})" if unit and unit != "count" else name


def metrics_table(title: str, rows: list[tuple[str, str, object]]) -> Table:
    """(name, unit, value) rows as a metric / value / unit table."""
    t = Table(title=title)
    t.add_column("metric")
    t.add_column("value", justify="right")
    t.add_column("unit")
    for name, unit, value in rows:
        t.add_row(name, metric_text(value), unit)
    return t


def run_table(s: dict, metric_rows: list[tuple[str, str]] = (), only: bool = False) -> Table:
    """SPEC §7 run metrics as a two-column table, then ``metric_rows`` (label, value text);
    ``only``: the outcome, ``metric_rows`` and the config hash alone."""
    c = s["collisions"]
    t = Table(title=f"{s['scenario']}: {s['planner']} ({s['safety_form']} safety form, seed {s['seed']})")
    t.add_column("metric")
    t.add_column("value", justify="right")
    if only:
        for k, v in [("outcome", s["outcome"]), *metric_rows, ("config hash", s["config_hash"])]:
            t.add_row(k, v)
        return t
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
        *metric_rows,
        ("config hash", s["config_hash"]),
    ]
    for k, v in rows:
        t.add_row(k, v)
    return t
