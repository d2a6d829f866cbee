"""Sweep report: ``DIR/report.md`` plus PNG plots from ``DIR/sweep.json`` and ``DIR/runs.jsonl``.

The runs are re-aggregated with :func:`eadfa_cli.sweep.aggregate`. For the bundled paper sweeps
(recognised by name: ``table4-saturation``, ``table5-strategies``, ``compare``) the paper's own
numbers (SPEC §8) are set beside ours and every claim of the paper gets a verdict computed from the
runs -- holds / does not hold / not evaluated (the sweep has no cell for it) -- with the figures it
was computed from. Any other sweep gets a generic report: a table of cells and plots per swept key.

Definitions used throughout (SPEC §7): *success* = the run reached the Target; *clean* = reached
with 0 contacts (a run that did not reach never counts as collision-free); *contacts* = static +
dynamic contact events of a run; travel time and path length are compared over reached runs only
(a timed-out run's time is the time limit, its length a fragment); average speed and minimum gap
over all runs. Means carry a 95 % Student-t CI, rates a 95 % Wilson interval.
"""

from __future__ import annotations

import hashlib
import json
import math
import platform
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import InputFileError
from .io import atomic_path, atomic_write_text
from .sweep import SweepConfig, _t95, aggregate, cells, run_specs

KSAT = "local_planner.k_sat"
WEIGHT = "local_planner.weighting"
FORM = "local_planner.safety_form"
PAPER_SWEEPS = ("table4-saturation", "table5-strategies", "compare")
STRATEGIES = ("fixed", "adaptive-1", "adaptive-2", "adaptive-3")
SCENARIOS = ("paper-20x20-s1", "paper-20x20-s2", "paper-30x30-s1", "paper-30x30-s2")

# SPEC §8, the paper's own numbers (Bao et al. 2026)
PAPER_T4: dict[float, dict[str, str]] = {
    0.5: {"length": "17.02", "collisions": "2", "note": "shortest, with contacts"},
    1.0: {"length": "≈17.53", "collisions": "0", "note": ""},
    2.0: {"length": "18.11", "collisions": "0", "note": "13.9 % faster than 1×"},
    3.0: {"length": "—", "collisions": "—", "note": ""},
    4.0: {"length": "23.46", "collisions": "—", "note": "much longer"},
    5.0: {"length": "—", "collisions": "—", "note": "never reaches the goal (spins)"},
}
PAPER_T5: dict[str, dict[str, str]] = {
    "fixed": {"speed": "0.4435", "collisions": "3", "note": ""},
    "adaptive-1": {"speed": "0.4209", "collisions": "≥ 1", "note": ""},
    "adaptive-2": {"speed": "0.3825", "collisions": "0", "note": "path +5.6 % vs fixed"},
    "adaptive-3": {"speed": "0.2745", "collisions": "0", "note": ""},
}
PAPER_CMP: dict[str, dict[str, str]] = {
    "paper-20x20-s1": {"astar": "A* 29.7279 m, 25 pts → once 28.0479 m, 6 pts → thrice 27.2550 m (−8.32 %)",
                       "ea-dfa": "27.846 m, no collision", "dwa": "corner deadlock"},
    "paper-20x20-s2": {"astar": "A* 29.7279 m, 25 pts → 28.2411 m, 6 pts (−5.00 %)",
                       "ea-dfa": "28.052 m", "dwa": "33.472 m (+19.3 %), no collision"},
    "paper-30x30-s1": {"astar": "A* 45.0416 m, 37 pts → 42.2041 m, 6 pts (−6.30 %)",
                       "ea-dfa": "42.783 m, no collision", "dwa": "45.155 m, hits static obstacles"},
    "paper-30x30-s2": {"astar": "A* 44.4558 m → 41.2378 m, 7 pts (−7.23 %)",
                       "ea-dfa": "41.855 m, no collision", "dwa": "43.680 m, several collisions"},
}
PAPER_CMP_LEN = {"paper-20x20-s1": (27.846, None), "paper-20x20-s2": (28.052, 33.472),
                 "paper-30x30-s1": (42.783, 45.155), "paper-30x30-s2": (41.855, 43.680)}


# ---------------------------------------------------------------------------------------------
# statistics


def _mean_ci(vals: list[float]) -> tuple[float | None, float | None]:
    if not vals:
        return None, None
    mean = sum(vals) / len(vals)
    if len(vals) < 2:
        return mean, 0.0
    std = math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1))
    return mean, _t95(len(vals)) * std / math.sqrt(len(vals))


def _wilson(k: int, n: int) -> tuple[float, float]:
    if n == 0:
        return 0.0, 0.0
    z = 1.959963984540054
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


@dataclass
class CellSum:
    """One cell: the aggregate rows (all runs; reached runs only) plus contact and outcome counts."""

    key: dict[str, Any]
    row: dict[str, Any]
    reached_row: dict[str, Any] | None
    records: list[dict] = field(default_factory=list)

    @property
    def n(self) -> int:
        return int(self.row["n"])

    @property
    def ok(self) -> list[dict]:
        return [r for r in self.records if not r.get("error")]

    @property
    def reached(self) -> int:
        return sum(1 for r in self.records if r.get("reached"))

    @property
    def clean(self) -> int:
        return round(self.row["clean_success_rate"] * self.n)

    def contacts(self) -> list[int]:
        return [_contacts(r) for r in self.ok]

    @property
    def contacts_total(self) -> int:
        return sum(self.contacts())

    @property
    def runs_with_contact(self) -> int:
        return sum(1 for c in self.contacts() if c > 0)

    @property
    def closest(self) -> float | None:
        """The smallest gap (m) any run of the cell came to an obstacle."""
        gaps = [float(r["min_gap"]) for r in self.ok if r.get("min_gap") is not None]
        return min(gaps) if gaps else None

    def kind_total(self, kind: str) -> int:
        return sum(int((r.get("collisions") or {}).get(kind) or 0) for r in self.ok)

    @property
    def outcomes(self) -> dict[str, int]:
        return dict(self.row.get("outcomes") or {})

    def reached_metric(self, name: str) -> tuple[float | None, float | None]:
        if not self.reached_row:
            return None, None
        return self.reached_row.get(f"{name}_mean"), self.reached_row.get(f"{name}_ci95")

    def hashes(self) -> list[str]:
        return sorted({str(r["config_hash"]) for r in self.records if r.get("config_hash")})


def _contacts(rec: dict) -> int:
    c = rec.get("collisions") or {}
    return int(c.get("static") or 0) + int(c.get("dynamic") or 0)


def _summaries(records: list[dict], sw: SweepConfig) -> list[CellSum]:
    rows = {r_key(r): r for r in aggregate(records, sw)}
    reached_rows = {r_key(r): r for r in aggregate([r for r in records if r.get("reached")], sw)}
    by_cell: dict[str, list[dict]] = {}
    for r in records:
        by_cell.setdefault(r["cell_id"], []).append(r)
    out = []
    for c in cells(sw):
        k = json.dumps(c.key, sort_keys=True)
        if k in rows:
            out.append(CellSum(c.key, rows[k], reached_rows.get(k),
                               sorted(by_cell.get(c.cell_id, []), key=lambda r: r["seed"])))
    return out


def r_key(row: dict) -> str:
    skip = {"n", "success_rate", "clean_success_rate", "errors", "outcomes"}
    return json.dumps({k: v for k, v in row.items() if k not in skip and not _is_stat(k)}, sort_keys=True)


def _is_stat(k: str) -> bool:
    return k.endswith(("_mean", "_std", "_ci95"))


def _metric(s: CellSum, name: str) -> tuple[float, float, float] | None:
    """(value, error below, error above) of a plotted metric, or None."""
    if name in ("success", "clean_success"):
        k = s.reached if name == "success" else s.clean
        p = k / s.n if s.n else 0.0
        lo, hi = _wilson(k, s.n)
        return p, max(0.0, p - lo), max(0.0, hi - p)
    if name == "contacts":
        m, ci = _mean_ci([float(c) for c in s.contacts()])
    elif name in ("travel_time", "length"):
        m, ci = s.reached_metric(name)
    else:
        m, ci = s.row.get(f"{name}_mean"), s.row.get(f"{name}_ci95")
    if m is None:
        return None
    ci = float(ci or 0.0)
    # counts, lengths, times and speeds are never negative: clip the lower bar at 0 (small n, wide CIs)
    below = ci if name == "min_gap" else min(ci, max(0.0, float(m)))
    return float(m), below, ci


METRIC_LABEL = {
    "success": "success rate (reached)",
    "clean_success": "clean success rate (reached, 0 contacts)",
    "contacts": "contacts per run (static + dynamic)",
    "travel_time": "travel time of reached runs [s]",
    "length": "path length of reached runs [m]",
    "avg_speed": "average speed [m/s]",
    "min_gap": "minimum gap [m]",
}


# ---------------------------------------------------------------------------------------------
# formatting


def _f(v: Any, d: int = 3) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f"{v:.{d}f}" if abs(v) < 1e6 else f"{v:.4g}"
    return str(v)


def _mci(m: float | None, ci: float | None, d: int = 2) -> str:
    if m is None:
        return "—"
    return f"{m:.{d}f} ± {ci or 0.0:.{d}f}"


def _short(k: str) -> str:
    return k.rsplit(".", 1)[-1]


def _xv(v: Any) -> str:
    if isinstance(v, float) and v.is_integer():
        return f"{v:g}"
    return str(v)


def _pct(new: float, ref: float) -> str:
    return f"{100.0 * (new - ref) / ref:+.1f} %" if ref else "—"


def _table(head: list[str], body: Iterable[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(x).replace("|", "\\|") for x in b) + " |" for b in body]
    return lines


def _outcomes(s: CellSum) -> str:
    return ", ".join(f"{k} {v}" for k, v in sorted(s.outcomes.items(), key=lambda kv: -kv[1]))


def _contacts_txt(s: CellSum) -> str:
    m, ci = _mean_ci([float(c) for c in s.contacts()])
    return f"{s.contacts_total} ({_mci(m, ci)}/run)"


@dataclass
class Verdict:
    claim: str
    group: str
    holds: bool | None  # None: not evaluated (no cell for it)
    figures: str
    paper: str = ""

    @property
    def word(self) -> str:
        return {True: "holds", False: "does not hold", None: "not evaluated"}[self.holds]

    def line(self) -> str:
        g = f" [{self.group}]" if self.group else ""
        p = f" · paper: {self.paper}" if self.paper else ""
        return f"- **{self.word}** — {self.claim}{g}: {self.figures}{p}"


# ---------------------------------------------------------------------------------------------
# cells, groups and matching


def _eq(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) \
            and not isinstance(b, bool):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    return a == b


def _find(sums: list[CellSum], key: str, value: Any) -> CellSum | None:
    for s in sums:
        if key in s.key and _eq(s.key[key], value):
            return s
    return None


def _varying(sums: list[CellSum], exclude: Iterable[str] = ()) -> list[str]:
    ex = set(exclude)
    keys: list[str] = []
    for s in sums:
        for k in s.key:
            if k not in ex and k not in keys:
                keys.append(k)
    return [k for k in keys if len({json.dumps(s.key.get(k), sort_keys=True) for s in sums}) > 1]


def _label(key: dict[str, Any], keys: list[str]) -> str:
    return ", ".join(f"{_short(k)}={_xv(key.get(k))}" for k in keys)


def _groups(sums: list[CellSum], exclude: Iterable[str], sw: SweepConfig) -> list[tuple[str, list[CellSum]]]:
    """Partition the cells by every varying key except ``exclude``; label each part."""
    ex = list(exclude)
    vary = _varying(sums, ex)
    out: dict[str, list[CellSum]] = {}
    for s in sums:
        out.setdefault(_label(s.key, vary), []).append(s)
    if len(out) == 1 and "" in out:
        form = sw.base.get(FORM)
        only = {"": out[""]}
        if form is None and all(FORM in s.key for s in sums):
            form = sums[0].key[FORM]
        return [(f"safety_form={form}" if form else "default safety form", only[""])]
    return list(out.items())


# ---------------------------------------------------------------------------------------------
# plots


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    plt = _plt()
    fig.tight_layout()
    with atomic_path(path, "plot") as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)


def _line_plot(path: Path, title: str, xlabel: str, metric: str,
               series: dict[str, list[tuple[float, tuple[float, float, float]]]]) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for label, pts in series.items():
        pts = sorted(pts)
        if not pts:
            continue
        xs = [p[0] for p in pts]
        ys = [p[1][0] for p in pts]
        err = [[p[1][1] for p in pts], [p[1][2] for p in pts]]
        ax.errorbar(xs, ys, yerr=err, marker="o", capsize=4, label=label or "all")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(METRIC_LABEL.get(metric, metric))
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if len(series) > 1 or any(series):
        ax.legend(fontsize=8)
    _save(fig, path)


def _bar_plot(path: Path, title: str, categories: list[str], metric: str,
              series: dict[str, list[tuple[float, float, float] | None]]) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(max(6.0, 1.2 * len(categories) * max(1, len(series)) ** 0.5 + 2), 4.2))
    width = 0.8 / max(1, len(series))
    for i, (label, vals) in enumerate(series.items()):
        xs, ys, lo, hi = [], [], [], []
        for j, v in enumerate(vals):
            if v is None:
                continue
            xs.append(j - 0.4 + width * (i + 0.5))
            ys.append(v[0])
            lo.append(v[1])
            hi.append(v[2])
        ax.bar(xs, ys, width=width, yerr=[lo, hi], capsize=3, label=label or "all")
    ax.set_xticks(range(len(categories)))
    ax.set_xticklabels(categories, rotation=20 if len(categories) > 3 else 0, ha="right" if len(categories) > 3 else "center",
                       fontsize=8)
    ax.set_ylabel(METRIC_LABEL.get(metric, metric))
    ax.set_title(title)
    ax.grid(alpha=0.3, axis="y")
    if series:
        ax.legend(fontsize=8)
    _save(fig, path)


def _slug(*parts: str) -> str:
    s = "-".join(parts).lower()
    return "".join(ch if ch.isalnum() or ch in "-_." else "-" for ch in s).strip("-")


def _numeric(vals: list[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals)


def _plots_vs(out_dir: Path, sums: list[CellSum], axis: str, metrics: Iterable[str], xlabel: str,
              series_exclude: Iterable[str] = (), xval: Callable[[CellSum], Any] | None = None,
              categories: list[str] | None = None) -> list[tuple[str, str]]:
    """Metric vs one swept value, one line (numeric x) or bar set (categorical) per other combination."""
    xval = xval or (lambda s: s.key.get(axis))
    ex = [axis, *series_exclude]
    vary = _varying(sums, ex)
    xs = [xval(s) for s in sums]
    made = []
    for m in metrics:
        name = _slug("plot", m, "vs", _short(axis)) + ".png"
        title = f"{METRIC_LABEL.get(m, m)} vs {xlabel}"
        if _numeric(xs) and categories is None:
            series: dict[str, list] = {}
            for s in sums:
                v = _metric(s, m)
                series.setdefault(_label(s.key, vary), [])
                if v is not None:
                    series[_label(s.key, vary)].append((float(xval(s)), v))
            _line_plot(out_dir / name, title, xlabel, m, series)
        else:
            cats = categories or list(dict.fromkeys(_xv(x) for x in xs))
            bars: dict[str, list] = {}
            for s in sums:
                lab = _label(s.key, vary)
                bars.setdefault(lab, [None] * len(cats))
                cx = _xv(xval(s))
                if cx in cats:
                    bars[lab][cats.index(cx)] = _metric(s, m)
            _bar_plot(out_dir / name, title, cats, m, bars)
        made.append((name, title))
    return made


# ---------------------------------------------------------------------------------------------
# the paper sweeps


def _table4(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> tuple[list[str], list[Verdict], list]:
    lines = ["## Table 4: saturation threshold k_sat (paper vs ours)", ""]
    verdicts: list[Verdict] = []
    if not any(KSAT in s.key for s in sums):
        lines += ["The sweep does not vary `local_planner.k_sat`: no Table 4 comparison.", ""]
    for label, grp in _groups([s for s in sums if KSAT in s.key], [KSAT], sw):
        values = sorted({float(s.key[KSAT]) for s in grp} | set(PAPER_T4))
        body = []
        for k in values:
            s = _find(grp, KSAT, k)
            p = PAPER_T4.get(k, {"length": "—", "collisions": "—", "note": ""})
            if s is None:
                ours = ["—"] * 6
            else:
                ours = [str(s.n), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}", _contacts_txt(s),
                        _mci(*s.reached_metric("travel_time")), _mci(*s.reached_metric("length"))]
            body.append([f"{_xv(k)}×", *ours, p["length"], p["collisions"], p["note"]])
        lines += [f"### {label}", ""]
        lines += _table(["k_sat", "runs", "reached", "clean", "contacts (total, mean/run)", "travel time s (reached)",
                         "length m (reached)", "paper: length m", "paper: collisions", "paper: note"], body)
        lines.append("")
        verdicts += _t4_claims(grp, label)
    plots = []
    t4 = [s for s in sums if KSAT in s.key]
    if t4:
        plots = _plots_vs(out_dir, t4, KSAT, ("contacts", "success", "travel_time", "length"), "k_sat")
    return lines, verdicts, plots


def _missing(what: str) -> str:
    return f"the sweep has no {what} cell"


def _t4_claims(grp: list[CellSum], label: str) -> list[Verdict]:
    out = []
    c = {k: _find(grp, KSAT, k) for k in (0.5, 1.0, 2.0, 3.0, 4.0, 5.0)}
    s = c[0.5]
    claim = "0.5× has contacts"
    if s is None:
        out.append(Verdict(claim, label, None, _missing("k_sat = 0.5"), "2 collisions"))
    else:
        out.append(Verdict(claim, label, s.contacts_total > 0,
                           f"{s.contacts_total} contact events in {s.n} runs ({s.runs_with_contact}/{s.n} runs with a "
                           f"contact; static {s.kind_total('static')}, dynamic {s.kind_total('dynamic')})",
                           "2 collisions"))
    claim = "2× has none and is faster (shorter travel time) than 1×"
    s2, s1 = c[2.0], c[1.0]
    paper = "0 collisions, 13.9 % faster than 1×"
    if s2 is None or s1 is None:
        out.append(Verdict(claim, label, None, _missing("k_sat = 2" if s2 is None else "k_sat = 1"), paper))
    else:
        none = s2.n > 0 and s2.clean == s2.n
        t2, ci2 = s2.reached_metric("travel_time")
        t1, ci1 = s1.reached_metric("travel_time")
        if t2 is None:
            faster, tt = False, "2× never reaches, so it has no travel time"
        elif t1 is None:
            faster, tt = True, f"2× travel time {_mci(t2, ci2)} s while 1× never reaches"
        else:
            faster = t2 < t1
            tt = f"travel time 2× {_mci(t2, ci2)} s vs 1× {_mci(t1, ci1)} s ({_pct(t2, t1)})"
        out.append(Verdict(claim, label, none and faster,
                           f"2×: {s2.clean}/{s2.n} runs reached with 0 contacts ({s2.contacts_total} contact events, "
                           f"{s2.reached}/{s2.n} reached); {tt} — none: {'yes' if none else 'no'}, "
                           f"faster: {'yes' if faster else 'no'}", paper))
    claim = "5× never reaches"
    s = c[5.0]
    if s is None:
        out.append(Verdict(claim, label, None, _missing("k_sat = 5"), "never reaches the goal (spins)"))
    else:
        out.append(Verdict(claim, label, s.reached == 0,
                           f"5×: reached {s.reached}/{s.n}; outcomes {_outcomes(s)}", "never reaches the goal (spins)"))
    claim = "length grows from 2× to 4×"
    s2, s4 = c[2.0], c[4.0]
    paper = "18.11 → 23.46 m (+29.5 %)"
    if s2 is None or s4 is None:
        out.append(Verdict(claim, label, None, _missing("k_sat = 2" if s2 is None else "k_sat = 4"), paper))
    else:
        l2, ci2 = s2.reached_metric("length")
        l4, ci4 = s4.reached_metric("length")
        basis = "reached runs"
        if l2 is None or l4 is None:  # a never-reaching cell: compare the executed lengths of all runs
            l2, ci2 = s2.row.get("length_mean"), s2.row.get("length_ci95")
            l4, ci4 = s4.row.get("length_mean"), s4.row.get("length_ci95")
            basis = "all runs (a cell has no reached run)"
        if l2 is None or l4 is None:
            out.append(Verdict(claim, label, None, "no length recorded", paper))
        else:
            mid = ""
            s3 = c[3.0]
            if s3 is not None:
                l3 = s3.reached_metric("length")[0] if basis == "reached runs" else s3.row.get("length_mean")
                mid = f" → 3× {_f(l3, 2)}"
            sep = "CIs do not overlap" if l2 + (ci2 or 0) < l4 - (ci4 or 0) else "CIs overlap"
            out.append(Verdict(claim, label, l4 > l2,
                               f"mean length over {basis}: 2× {_mci(l2, ci2)}{mid} → 4× {_mci(l4, ci4)} m "
                               f"({_pct(l4, l2)}; {sep})", paper))
    return out


def _table5(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> tuple[list[str], list[Verdict], list]:
    lines = ["## Table 5: safety-weight strategies (paper vs ours)", ""]
    verdicts: list[Verdict] = []
    t5 = [s for s in sums if WEIGHT in s.key]
    if not t5:
        lines += ["The sweep does not vary `local_planner.weighting`: no Table 5 comparison.", ""]
    for label, grp in _groups(t5, [WEIGHT], sw):
        names = list(dict.fromkeys([*STRATEGIES, *(str(s.key[WEIGHT]) for s in grp)]))
        body = []
        for w in names:
            s = _find(grp, WEIGHT, w)
            p = PAPER_T5.get(w, {"speed": "—", "collisions": "—", "note": ""})
            if s is None:
                ours = ["—"] * 7
            else:
                ours = [str(s.n), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}", _contacts_txt(s),
                        _mci(s.row.get("avg_speed_mean"), s.row.get("avg_speed_ci95"), 4),
                        _mci(*s.reached_metric("length")), _mci(*s.reached_metric("travel_time"))]
            body.append([w, *ours, p["speed"], p["collisions"], p["note"]])
        lines += [f"### {label}", ""]
        lines += _table(["strategy", "runs", "reached", "clean", "contacts (total, mean/run)", "avg speed m/s",
                         "length m (reached)", "travel time s (reached)", "paper: avg speed", "paper: collisions",
                         "paper: note"], body)
        lines.append("")
        verdicts += _t5_claims(grp, label, str(sw.base.get(FORM, "guarded")))
    plots = []
    if t5:
        plots = _plots_vs(out_dir, t5, WEIGHT, ("avg_speed", "contacts", "clean_success"), "strategy",
                          categories=list(dict.fromkeys([*(w for w in STRATEGIES if _find(t5, WEIGHT, w)),
                                                         *(str(s.key[WEIGHT]) for s in t5)])))
    return lines, verdicts, plots


def _t5_claims(grp: list[CellSum], label: str, form: str = "guarded") -> list[Verdict]:
    out = []
    c = {w: _find(grp, WEIGHT, w) for w in STRATEGIES}
    miss = [w for w in STRATEGIES if c[w] is None]
    claim = "avg speed fixed > adaptive-1 > adaptive-2 > adaptive-3"
    paper = "0.4435 > 0.4209 > 0.3825 > 0.2745 m/s"
    if miss:
        out.append(Verdict(claim, label, None, _missing(" / ".join(miss)), paper))
    else:
        sp = [c[w].row.get("avg_speed_mean") for w in STRATEGIES]
        if any(v is None for v in sp):
            out.append(Verdict(claim, label, None, "a strategy has no recorded speed", paper))
        else:
            ok = all(a > b for a, b in zip(sp, sp[1:]))
            parts = [f"{w} {_mci(c[w].row['avg_speed_mean'], c[w].row['avg_speed_ci95'], 4)}" for w in STRATEGIES]
            ops = [" > " if a > b else " ≤ " for a, b in zip(sp, sp[1:])]
            txt = parts[0] + "".join(o + p for o, p in zip(ops, parts[1:]))
            out.append(Verdict(claim, label, ok, txt + " m/s (all runs)", paper))

    def none_txt(s: CellSum, w: str) -> str:
        return (f"{w}: {s.clean}/{s.n} runs reached with 0 contacts ({s.reached}/{s.n} reached, "
                f"{s.contacts_total} contact events)")

    claim = "adaptive-2 reaches the Target in every run with 0 contacts"
    s = c["adaptive-2"]
    if s is None:
        out.append(Verdict(claim, label, None, _missing("adaptive-2"), "0 collisions"))
    else:
        out.append(Verdict(claim, label, s.n > 0 and s.clean == s.n, none_txt(s, "adaptive-2"), "0 collisions"))
    def why_none(s: CellSum, w: str) -> str:
        """With no contact: how close the strategy came, beside the others (the sweep's own figures)."""
        if s.contacts_total or s.closest is None:
            return ""
        others = ", ".join(f"{o} {c[o].closest:.3f} m" for o in STRATEGIES
                           if o != w and c[o] is not None and c[o].closest is not None)
        f = str(s.key.get(FORM, form))
        rule = ("in the guarded form no chosen rollout may touch, so a contact needs a square to drive into "
                "the robot" if f != "endpoint" else "even the endpoint form's end-gap braking check chose no "
                "rollout that touched")
        return (f"; why none: its closest approach over {len(s.ok)} runs was {s.closest:.3f} m "
                f"(others: {others}) — the robot kept clear: {rule}")

    claim = "fixed has ≥ 1 contact on average"
    s = c["fixed"]
    if s is None:
        out.append(Verdict(claim, label, None, _missing("fixed"), "3 collisions"))
    else:
        m, ci = _mean_ci([float(x) for x in s.contacts()])
        out.append(Verdict(claim, label, m is not None and m >= 1.0,
                           f"fixed: {_mci(m, ci)} contacts per run ({s.contacts_total} in {len(s.ok)} runs, "
                           f"{s.runs_with_contact} runs with a contact){why_none(s, 'fixed')}", "3 collisions"))
    claim = "adaptive-1 has some contacts"
    s = c["adaptive-1"]
    if s is None:
        out.append(Verdict(claim, label, None, _missing("adaptive-1"), "≥ 1 collision"))
    else:
        out.append(Verdict(claim, label, s.contacts_total > 0,
                           f"adaptive-1: {s.contacts_total} contact events in {s.n} runs "
                           f"({s.runs_with_contact} runs with a contact){why_none(s, 'adaptive-1')}",
                           "≥ 1 collision"))
    claim = "adaptive-2 and adaptive-3 have none (every run reached, 0 contacts)"
    m2 = [w for w in ("adaptive-2", "adaptive-3") if c[w] is None]
    if m2:
        out.append(Verdict(claim, label, None, _missing(" / ".join(m2)), "0 and 0 collisions"))
    else:
        a2, a3 = c["adaptive-2"], c["adaptive-3"]
        ok = all(s.n > 0 and s.clean == s.n for s in (a2, a3))
        out.append(Verdict(claim, label, ok, f"{none_txt(a2, 'adaptive-2')}; {none_txt(a3, 'adaptive-3')}",
                           "0 and 0 collisions"))
    claim = "adaptive-2's path is longer than fixed's"
    a2, fx = c["adaptive-2"], c["fixed"]
    if a2 is None or fx is None:
        out.append(Verdict(claim, label, None, _missing("fixed" if fx is None else "adaptive-2"), "+5.6 %"))
    else:
        l2, ci2 = a2.reached_metric("length")
        lf, cif = fx.reached_metric("length")
        if l2 is None or lf is None:
            out.append(Verdict(claim, label, None, "a strategy has no reached run to measure", "+5.6 %"))
        else:
            out.append(Verdict(claim, label, l2 > lf, f"reached runs: adaptive-2 {_mci(l2, ci2)} m vs fixed "
                                                       f"{_mci(lf, cif)} m ({_pct(l2, lf)})", "+5.6 %"))
    return out


def _compare(sums: list[CellSum], sw: SweepConfig, out_dir: Path) -> tuple[list[str], list[Verdict], list]:
    lines = ["## The four scenarios: dwa, ea-dfa, ea-dfa+ (paper vs ours)", "",
             "The paper's EA-DFA is our `ea-dfa`; `ea-dfa+` is ours (SPEC §5) and has no paper row.", ""]
    verdicts: list[Verdict] = []
    for label, grp in _groups(sums, ["scenario", "planner"], sw):
        lines += [f"### {label}", ""]
        scen = list(dict.fromkeys(s.key["scenario"] for s in grp))
        for sc in scen:
            p = PAPER_CMP.get(sc, {})
            lines += [f"#### {sc}", ""]
            if p:
                lines += [f"Paper's global path: {p['astar']}.", ""]
            body = []
            for s in (x for x in grp if x.key["scenario"] == sc):
                pl = s.key["planner"]
                paper = {"ea-dfa": f"EA-DFA {p.get('ea-dfa', '—')}", "dwa": f"DWA {p.get('dwa', '—')}"}.get(
                    pl, "— (ours)") if p else "—"
                body.append([pl, str(s.n), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}",
                             f"{s.kind_total('static')} / {s.kind_total('dynamic')}", _contacts_txt(s),
                             _mci(*s.reached_metric("length")), _mci(*s.reached_metric("travel_time"), 1),
                             _outcomes(s), paper])
            lines += _table(["planner", "runs", "reached", "clean", "contacts static / dynamic",
                             "contacts (total, mean/run)", "length m (reached)", "travel time s (reached)",
                             "outcomes", "paper"], body)
            lines.append("")
            verdicts += _cmp_claims([x for x in grp if x.key["scenario"] == sc], sc, label)
    plots = []
    if sums:
        plots = _plots_vs(out_dir, sums, "scenario", ("length", "success", "contacts"), "scenario",
                          categories=list(dict.fromkeys(s.key["scenario"] for s in sums)))
    return lines, verdicts, plots


def _cmp_claims(grp: list[CellSum], sc: str, label: str) -> list[Verdict]:
    out = []
    g = f"{sc}, {label}" if label else sc
    pl = {s.key["planner"]: s for s in grp}

    def clean95(s: CellSum, name: str) -> tuple[bool, str]:
        ok = s.n > 0 and s.reached / s.n >= 0.95 and s.contacts_total == 0
        return ok, (f"{name}: reached {s.reached}/{s.n} ({100.0 * s.reached / max(1, s.n):.1f} %), "
                    f"{s.contacts_total} contact events ({s.runs_with_contact} runs with a contact)")

    for name, paper in (("ea-dfa+", "— (ours; the acceptance asks ≥ 95 %, 0 contacts)"),
                        ("ea-dfa", f"EA-DFA {PAPER_CMP.get(sc, {}).get('ea-dfa', '—')}")):
        claim = f"{name} ≥ 95 % success with 0 contacts"
        if name not in pl:
            out.append(Verdict(claim, g, None, _missing(name), paper))
        else:
            ok, txt = clean95(pl[name], name)
            out.append(Verdict(claim, g, ok, txt, paper))
    d = pl.get("dwa")
    ref = pl.get("ea-dfa")
    paper = f"DWA {PAPER_CMP.get(sc, {}).get('dwa', '—')}"
    if sc == "paper-20x20-s1":
        claim = "dwa deadlocks (most runs end in deadlock / no progress)"
        if d is None:
            out.append(Verdict(claim, g, None, _missing("dwa"), paper))
        else:
            stuck = d.outcomes.get("deadlock", 0) + d.outcomes.get("no_progress", 0)
            out.append(Verdict(claim, g, stuck > d.n / 2, f"dwa: {stuck}/{d.n} runs stuck; outcomes {_outcomes(d)}",
                               paper))
    elif sc == "paper-20x20-s2":
        claim = "dwa reaches with 0 contacts on a longer path than ea-dfa"
        if d is None or ref is None:
            out.append(Verdict(claim, g, None, _missing("dwa" if d is None else "ea-dfa"), paper))
        else:
            ld, cid = d.reached_metric("length")
            le, cie = ref.reached_metric("length")
            reach = d.reached > d.n / 2
            if ld is None or le is None:
                out.append(Verdict(claim, g, False, f"dwa reached {d.reached}/{d.n}, ea-dfa {ref.reached}/{ref.n}: "
                                                    "no length to compare", paper))
            else:
                ok = reach and d.contacts_total == 0 and ld > le
                out.append(Verdict(claim, g, ok, f"dwa reached {d.reached}/{d.n}, {d.contacts_total} contact events; "
                                                 f"length dwa {_mci(ld, cid)} m vs ea-dfa {_mci(le, cie)} m "
                                                 f"({_pct(ld, le)}; paper +19.3 %)", paper))
    elif sc == "paper-30x30-s1":
        claim = "dwa hits static obstacles"
        if d is None:
            out.append(Verdict(claim, g, None, _missing("dwa"), paper))
        else:
            n_static = sum(1 for r in d.ok if int((r.get("collisions") or {}).get("static") or 0) > 0)
            out.append(Verdict(claim, g, d.kind_total("static") > 0,
                               f"dwa: {d.kind_total('static')} static contact events, {n_static}/{d.n} runs with one "
                               f"(dynamic {d.kind_total('dynamic')}); outcomes {_outcomes(d)}", paper))
    elif sc == "paper-30x30-s2":
        claim = "dwa has several collisions (≥ 2 contact events per run on average)"
        if d is None:
            out.append(Verdict(claim, g, None, _missing("dwa"), paper))
        else:
            m, ci = _mean_ci([float(x) for x in d.contacts()])
            out.append(Verdict(claim, g, m is not None and m >= 2.0,
                               f"dwa: {_mci(m, ci)} contacts per run ({d.contacts_total} in {len(d.ok)} runs; "
                               f"static {d.kind_total('static')}, dynamic {d.kind_total('dynamic')})", paper))
    return out


# ---------------------------------------------------------------------------------------------
# generic


def _generic_plots(out_dir: Path, sums: list[CellSum], sw: SweepConfig) -> list:
    metrics = ("success", "contacts", "length", "travel_time", "avg_speed")
    plots = []
    axes = [k for k in sw.grid if len(sw.grid[k]) > 1]
    for k in axes:
        plots += _plots_vs(out_dir, sums, k, metrics, _short(k), series_exclude=list(sw.zip))
    if sw.zip:
        z = next(iter(sw.zip))
        if len(sw.zip[z]) > 1:
            plots += _plots_vs(out_dir, sums, z, metrics, _short(z), series_exclude=list(sw.zip),
                               categories=[_xv(v) for v in sw.zip[z]] if not _numeric(sw.zip[z]) else None)
    if not plots and sums:
        plots = _plots_vs(out_dir, sums, "scenario", metrics, "scenario",
                          categories=list(dict.fromkeys(s.key["scenario"] for s in sums)))
    return plots


def _cells_table(sums: list[CellSum], sw: SweepConfig) -> list[str]:
    keys = ["scenario", "planner", *sw.grid, *sw.zip]
    head = [_short(k) for k in keys] + ["runs", "reached", "clean", "contacts (total, mean/run)", "length m (all)",
                                        "length m (reached)", "travel time s (reached)", "avg speed m/s",
                                        "min gap m", "outcomes", "errors", "config hash"]
    body = []
    for s in sums:
        body.append([_xv(s.key.get(k)) for k in keys] + [
            str(s.n), f"{s.reached}/{s.n}", f"{s.clean}/{s.n}", _contacts_txt(s),
            _mci(s.row.get("length_mean"), s.row.get("length_ci95")), _mci(*s.reached_metric("length")),
            _mci(*s.reached_metric("travel_time"), 1), _mci(s.row.get("avg_speed_mean"), s.row.get("avg_speed_ci95"), 4),
            _mci(s.row.get("min_gap_mean"), s.row.get("min_gap_ci95"), 3), _outcomes(s), str(s.row.get("errors", 0)),
            ", ".join(s.hashes()) or "—"])
    return _table(head, body)


# ---------------------------------------------------------------------------------------------
# entry point


def _read_runs(path: Path) -> list[dict]:
    """runs.jsonl by run_id (the last line of a run wins); a torn last line is skipped, never cut."""
    from .sweep import parse_runs

    return list(parse_runs(path.read_bytes())[0].values())


def _load(out_dir: Path) -> tuple[SweepConfig, dict, list[dict]]:
    meta_p, runs_p = out_dir / "sweep.json", out_dir / "runs.jsonl"
    for p in (meta_p, runs_p):
        if not p.is_file():
            raise InputFileError("not found: is this a sweep output folder?", source=str(p))
    try:
        meta = json.loads(meta_p.read_text(encoding="utf-8"))
        sw = SweepConfig.model_validate(meta["sweep"] if "sweep" in meta else meta)
    except (ValueError, KeyError, TypeError) as exc:
        raise InputFileError(f"not a sweep config: {exc}".splitlines()[0], source=str(meta_p)) from None
    return sw, meta, _read_runs(runs_p)


def _numba_version() -> str:
    from importlib import metadata

    try:
        return metadata.version("numba")
    except metadata.PackageNotFoundError:  # pragma: no cover - numba is a dependency
        return "?"


def write_report(out_dir: Path) -> Path:
    """Write ``out_dir/report.md`` and its PNG plots from ``sweep.json`` + ``runs.jsonl``; return the path."""
    from . import __version__

    out_dir = Path(out_dir)
    sw, meta, records = _load(out_dir)
    wanted = {s.run_id for s in run_specs(sw)}
    extra = [r for r in records if r["run_id"] not in wanted]
    records = [r for r in records if r["run_id"] in wanted]
    sums = _summaries(records, sw)
    dump = sw.model_dump(mode="json")
    sw_hash = hashlib.sha256(json.dumps(dump, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]
    seeds = sorted({int(r["seed"]) for r in records if "seed" in r})
    versions = sorted({str(r["version"]) for r in records if r.get("version")})
    hashes = sorted({str(r["config_hash"]) for r in records if r.get("config_hash")})
    n_err = sum(1 for r in records if r.get("error"))

    import matplotlib
    import numpy

    lines = [f"# Sweep report: {sw.name}", ""]
    if sw.description:
        lines += [sw.description, ""]
    expected = len(wanted)
    lines += ["## Sweep", ""]
    lines += _table(["item", "value"], [
        ["scenarios", ", ".join(sw.scenarios)],
        ["planners", ", ".join(sw.planners)],
        ["cells", f"{len(cells(sw))} ({len(sums)} with runs)"],
        ["runs per cell", str(sw.runs)],
        ["runs", f"{len(records)} recorded of {expected} expected" + (f", {n_err} errors" if n_err else "")],
        ["seeds", f"{sw.seed} … {sw.seed + sw.runs - 1} (recorded: "
                  f"{', '.join(map(str, seeds)) if len(seeds) <= 12 else f'{seeds[0]} … {seeds[-1]}'})"
                  if seeds else f"{sw.seed} … {sw.seed + sw.runs - 1} (none recorded)"],
        ["base", ", ".join(f"`{k}={json.dumps(v)}`" for k, v in sw.base.items()) or "—"],
        ["grid", ", ".join(f"`{k}` ∈ {json.dumps(v)}" for k, v in sw.grid.items()) or "—"],
        ["zip", ", ".join(f"`{k}` = {json.dumps(v)}" for k, v in sw.zip.items()) or "—"],
        ["sweep config sha256[:16]", f"`{sw_hash}`"],
        ["eadfa version of the runs", ", ".join(versions) or "—"],
        ["run config hashes", f"{len(hashes)} distinct (per cell in the cells table)"],
        ["report written by", f"eadfa {__version__}, Python {platform.python_version()}, numpy {numpy.__version__}, "
                              f"numba {_numba_version()}, matplotlib {matplotlib.__version__}"],
    ])
    lines.append("")
    if len(records) < expected:
        lines += [f"**Incomplete sweep:** {expected - len(records)} runs missing (continue it with `--resume`).", ""]
    if extra:
        lines += [f"{len(extra)} records in runs.jsonl belong to no run of this sweep config and are ignored.", ""]
    lines += ["Sweep config (`sweep.json`):", "", "```json", json.dumps(dump, indent=2), "```", ""]
    lines += ["Definitions: *reached* = the run reached the Target; *clean* = reached with 0 contacts (a run that "
              "did not reach never counts as collision-free); *contacts* = static + dynamic contact events; "
              "travel time and length are compared over reached runs only; average speed and minimum gap over all "
              "runs. ± is the 95 % Student-t CI of the mean; rate error bars in the plots are 95 % Wilson "
              "intervals.", ""]

    verdicts: list[Verdict] = []
    plots: list[tuple[str, str]] = []
    section: list[str] = []
    if sw.name == "table4-saturation":
        section, verdicts, plots = _table4(sums, sw, out_dir)
    elif sw.name == "table5-strategies":
        section, verdicts, plots = _table5(sums, sw, out_dir)
    elif sw.name == "compare":
        section, verdicts, plots = _compare(sums, sw, out_dir)
    else:
        plots = _generic_plots(out_dir, sums, sw)
    lines += section
    if sw.name in PAPER_SWEEPS:
        held = sum(1 for v in verdicts if v.holds is True)
        failed = sum(1 for v in verdicts if v.holds is False)
        unknown = sum(1 for v in verdicts if v.holds is None)
        lines += ["## Verdicts (computed from the runs)", "",
                  f"{held} hold, {failed} do not hold, {unknown} not evaluated.", ""]
        lines += [v.line() for v in verdicts]
        lines.append("")
    lines += ["## Cells", ""]
    lines += _cells_table(sums, sw)
    lines.append("")
    if plots:
        lines += ["## Plots", ""]
        for name, title in plots:
            lines += [f"![{title}]({name})", ""]
    path = out_dir / "report.md"
    atomic_write_text(path, "\n".join(lines).rstrip() + "\n", "report")
    return path
