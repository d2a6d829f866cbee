"""How the report writes numbers, swept values and counts ("—" for a value that does not exist)."""

from __future__ import annotations

from typing import Any

from ..stats import mean_ci95

MISSING = "—"


def value_text(v: Any, decimals: int = 3) -> str:
    if v is None:
        return MISSING
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f"{v:.{decimals}f}" if abs(v) < 1e6 else f"{v:.4g}"
    return str(v)


def mean_ci_text(mean: float | None, ci: float | None, decimals: int = 2) -> str:
    """``mean ± CI half-width``."""
    if mean is None:
        return MISSING
    return f"{mean:.{decimals}f} ± {ci or 0.0:.{decimals}f}"


def short_key(dotted: str) -> str:
    """A dotted config key's last part (``local_planner.k_sat`` -> ``k_sat``)."""
    return dotted.rsplit(".", 1)[-1]


def axis_value_text(v: Any) -> str:
    """A swept value as a label: whole floats without their ``.0`` (``2.0`` -> ``2``)."""
    if isinstance(v, float) and v.is_integer():
        return f"{v:g}"
    return str(v)


def percent_change(new: float, ref: float) -> str:
    return f"{100.0 * (new - ref) / ref:+.1f} %" if ref else MISSING


def outcomes_text(outcomes: dict[str, int]) -> str:
    """Outcome counts, the most frequent first."""
    return ", ".join(f"{k} {v}" for k, v in sorted(outcomes.items(), key=lambda kv: -kv[1]))


def contacts_text(contacts: list[int]) -> str:
    """``total (mean ± CI/run)`` of the runs' contact counts."""
    m, ci = mean_ci95([float(c) for c in contacts])
    return f"{sum(contacts)} ({mean_ci_text(m, ci)}/run)"


def missing_cell(what: str) -> str:
    return f"the sweep has no {what} cell"


#: how a swept key's value names a cell in a claim's figures
_CELL_NAMES = {"planner": "{}", "local_planner.k_sat": "{}×", "local_planner.weighting": "{}"}


def cell_name(selector: dict[str, Any], scenario: str = "") -> str:
    """A cell as a claim names it: ``dwa``, ``2×``, ``adaptive-2`` (its scenario left out when it is
    the claim's own)."""
    parts = [_CELL_NAMES.get(k, short_key(k) + "={}").format(axis_value_text(v))
             for k, v in selector.items() if not (k == "scenario" and (not scenario or v == scenario))]
    return ", ".join(parts) or str(selector.get("scenario", ""))
