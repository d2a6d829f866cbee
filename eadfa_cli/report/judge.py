"""The verdict on one claim (``claims.toml``) from one group of cells.

The tests, all at alpha = 0.05 (``stats.ALPHA``):

- two cells (``greater``, ``less``) and orders of cells (``decreasing``, ``increasing``, each
  adjacent pair): Welch's t-test of the difference of the means. A significant difference in the
  claimed direction holds, in the other direction does not; no significant difference is
  ``indistinguishable``. Identical cells (the same runs, seed by seed) are indistinguishable.
- a mean against a bound (``above``, ``below``): the one-sample t-test, the same three ways; a
  mean exactly at the bound with no spread does not hold.
- exact counts (``none``, ``every``, ``never``): one run against the claim refutes it.
- ``rate_at_least``: our acceptance tests, on the point estimate (its Wilson interval is given).

Means are over the runs that reached the Target for length, times, speed and the path's excess
over the global path; over all runs for contacts and outcomes. A deterministic cell (every seed
gave the same run) is one run, n = 1, taken as exact. A verdict on fewer than 10 runs says so.
"""

from __future__ import annotations

from collections.abc import Callable

from ..stats import ALPHA, mean_ci95, welch, wilson_interval
from .cells import CellSum, values_equal
from .claims import Claim
from .plan_facts import PlanFacts, quantity_text
from .text import cell_name, percent_change
from .verdicts import INDISTINGUISHABLE, NOT_MEASURED, Verdict

SMALL = 10  # a verdict on fewer runs says so

#: metric -> (unit, runs it is taken over, per-run value)
METRICS: dict[str, tuple[str, str, Callable[[dict], float]]] = {
    "contacts": ("contacts/run", "all", lambda r: _kind(r, "static") + _kind(r, "dynamic")),
    "contacts.static": ("static contacts/run", "all", lambda r: _kind(r, "static")),
    "contacts.dynamic": ("dynamic contacts/run", "all", lambda r: _kind(r, "dynamic")),
    "reached": ("reached", "all", lambda r: float(bool(r.get("reached")))),
    "stuck": ("deadlock or no progress", "all", lambda r: float(r.get("outcome") in ("deadlock", "no_progress"))),
    "clean": ("reached with 0 contacts", "all",
              lambda r: float(bool(r.get("reached")) and _kind(r, "static") + _kind(r, "dynamic") == 0)),
    "length": ("m", "reached", lambda r: float(r["length"])),
    "travel_time": ("s", "reached", lambda r: float(r["travel_time"])),
    "avg_speed": ("m/s", "reached", lambda r: float(r["avg_speed"])),
    "compute_s": ("s", "reached", lambda r: float(r["compute_s"])),
    "path_excess": ("%", "reached", lambda r: 100.0 * (float(r["length"]) / float(r["global_length"]) - 1.0)),
}
DECIMALS = {"m": 2, "s": 2, "m/s": 4, "%": 2}
WALL_TIMES = {"compute_s"}  # repeated measurements even of a deterministic run


def _kind(r: dict, kind: str) -> float:
    return float((r.get("collisions") or {}).get(kind) or 0)


def values(s: CellSum, metric: str) -> list[float]:
    """The cell's per-run values of ``metric`` over the runs it is taken over."""
    _, basis, get = METRICS[metric]
    runs = s.ok if metric in WALL_TIMES else s.samples
    if basis == "reached":
        runs = [r for r in runs if r.get("reached")]
    return [get(r) for r in runs]


def value_text(metric: str, v: float) -> str:
    unit = METRICS[metric][0]
    return f"{v:.{DECIMALS.get(unit, 2)}f} {unit}" if unit in DECIMALS else f"{v:.2f} {unit}"


def mean_text(metric: str, vals: list[float]) -> str:
    m, ci = mean_ci95(vals)
    unit = METRICS[metric][0]
    d = DECIMALS.get(unit, 2)
    return f"{m:.{d}f} ± {ci:.{d}f} {unit}"


def find(cells: list[CellSum], selector: dict) -> CellSum | None:
    for s in cells:
        if all(k in s.key and values_equal(s.key[k], v) for k, v in selector.items()):
            return s
    return None


def judge(claim: Claim, group_cells: list[CellSum], group: str, facts: dict[str, PlanFacts | str] | None = None
          ) -> Verdict:
    """The verdict on ``claim`` from the cells of one group (and the plans, for plan claims)."""
    base = dict(claim=claim.claim, group=group, paper=claim.paper_value, source=claim.source, id=claim.id,
                metric=claim.metric, comparison=claim.comparison, test=claim.test, where=claim.where)
    if claim.test == "not_measured":
        return Verdict(holds=NOT_MEASURED, figures="—", reason=claim.why, scenario=claim.scenario, **base)
    if claim.test.startswith("plan_"):
        return _plan(claim, facts or {}, base)
    cells = [find(group_cells, sel) for sel in claim.selectors()]
    names = [cell_name(sel, claim.scenario) for sel in claim.cells]
    scenario = claim.scenario or next((c.key.get("scenario", "") for c in cells if c is not None), "")
    base["scenario"] = scenario
    missing = [n for n, c in zip(names, cells) if c is None]
    if missing:
        return Verdict(holds=NOT_MEASURED, figures="—", reason=f"the sweep has no {' / '.join(missing)} cell", **base)
    notes = _notes(cells, names)
    if claim.test in ("none", "every", "never"):
        return _exact(claim, cells[0], names[0], base, notes)
    if claim.test == "rate_at_least":
        return _rate(claim, cells[0], names[0], base, notes)
    if claim.test in ("above", "below"):
        return _bound(claim, cells[0], names[0], base, notes)
    noise = timing_noise(group_cells, claim.metric) if claim.metric in WALL_TIMES else None
    return _order(claim, cells, names, base, notes, noise)


def timing_noise(cells: list[CellSum], metric: str) -> tuple[float, str] | None:
    """The largest difference of mean wall time between two identical cells of the group (the
    same runs, timed twice), and its text: a wall-time difference no larger is machine noise."""
    from .text import cell_name as name

    worst = None
    for i, a in enumerate(cells):
        for b in cells[i + 1:]:
            if a.identical_to(b):
                d = abs(mean_ci95(values(a, metric))[0] - mean_ci95(values(b, metric))[0])
                if worst is None or d > worst[0]:
                    keys = {k: v for k, v in a.key.items() if b.key.get(k) != v}
                    other = {k: b.key[k] for k in keys}
                    worst = (d, f"{name(keys)} and {name(other)}")
    return worst


def _notes(cells: list[CellSum], names: list[str]) -> list[str]:
    return [f"{name}: its {s.n} seeds gave one run (deterministic), n = 1" for s, name in zip(cells, names)
            if s.deterministic]


def _finish(base: dict, holds, figures: str, reason: str, notes: list[str], n: int, **kw) -> Verdict:
    if n < SMALL:
        notes = [*notes, f"n = {n} < {SMALL}: a small sample"]
    return Verdict(holds=holds, figures=figures, reason="" if holds is True else reason, note="; ".join(notes),
                   n=n, **base, **kw)


def _exact(claim: Claim, s: CellSum, name: str, base: dict, notes: list[str]) -> Verdict:
    vals = [METRICS[claim.metric][2](r) for r in s.ok]
    if not vals:
        return Verdict(holds=NOT_MEASURED, figures="—", reason=f"{name} has no run without an error", **base)
    hit = sum(1 for v in vals if v > 0)
    k = {"none": hit, "every": len(vals) - hit, "never": hit}[claim.test]  # the runs against the claim
    lo, hi = wilson_interval(hit, len(vals))
    what = {"contacts": "had a contact", "contacts.static": "had a static contact",
            "contacts.dynamic": "had a dynamic contact", "reached": "reached",
            "stuck": "ended in deadlock or no progress"}.get(claim.metric, METRICS[claim.metric][0])
    figures = f"{name}: {hit}/{len(vals)} runs {what}"
    if claim.metric.startswith("contacts"):
        figures += (f" ({sum(vals):.0f} contact events; static {s.kind_total('static')}, "
                    f"dynamic {s.kind_total('dynamic')})")
    outcomes = ", ".join(f"{o} {c}" for o, c in sorted(s.outcomes.items(), key=lambda kv: -kv[1]))
    figures += f"; outcomes {outcomes}"
    reason = f"{k} of {len(vals)} runs go against it"
    return _finish(base, k == 0, figures, reason, notes, len(s.samples), ci=[lo, hi])


def _rate(claim: Claim, s: CellSum, name: str, base: dict, notes: list[str]) -> Verdict:
    vals = [METRICS[claim.metric][2](r) for r in s.ok]
    k = int(sum(vals))
    lo, hi = wilson_interval(k, len(vals))
    rate = k / len(vals) if vals else 0.0
    figures = f"{name}: {k}/{len(vals)} runs {METRICS[claim.metric][0]} ({100 * rate:.1f} %)"
    reason = f"{100 * rate:.1f} % < {100 * claim.bound:.0f} % ({figures}; 95 % Wilson interval {lo:.2f}-{hi:.2f})"
    return _finish(base, bool(vals) and rate >= claim.bound, figures, reason, notes, len(s.samples), ci=[lo, hi])


def _bound(claim: Claim, s: CellSum, name: str, base: dict, notes: list[str]) -> Verdict:
    vals = values(s, claim.metric)
    if not vals:
        return Verdict(holds=NOT_MEASURED, figures="—", reason=f"{name} has no reached run", **base)
    d = welch(vals, [claim.bound])
    m, ci = mean_ci95(vals)
    above = claim.test == "above"
    figures = f"{name}: mean {mean_text(claim.metric, vals)} over {_basis(claim.metric, len(vals))}"
    bound = value_text(claim.metric, claim.bound)
    if d.ci95 == 0.0 and d.diff == 0.0:
        holds, reason = False, f"every run has exactly {bound}, not {'more' if above else 'less'}"
    elif d.significant:
        holds = (d.diff > 0) == above
        reason = f"the mean is {'below' if above else 'above'} {bound} (one-sample t-test, p = {d.p:.3g})"
    else:
        holds = INDISTINGUISHABLE
        reason = (f"the mean's 95 % CI [{m - ci:.3g}, {m + ci:.3g}] includes {bound} "
                  f"(one-sample t-test, p = {d.p:.3g} ≥ {ALPHA})")
    return _finish(base, holds, figures, reason, notes, len(vals), ci=[m - ci, m + ci], p=d.p)


def _basis(metric: str, n: int) -> str:
    return f"{n} reached runs" if METRICS[metric][1] == "reached" else f"{n} runs"


def _order(claim: Claim, cells: list[CellSum], names: list[str], base: dict, notes: list[str],
           noise: tuple[float, str] | None = None) -> Verdict:
    """greater / less (two cells) and decreasing / increasing (each adjacent pair)."""
    down = claim.test in ("greater", "decreasing")  # each cell's mean above the next one's
    vals = [values(s, claim.metric) for s in cells]
    empty = [n for n, v in zip(names, vals) if not v]
    if empty:
        return Verdict(holds=NOT_MEASURED, figures="—", reason=f"{' / '.join(empty)}: no reached run", **base)
    against, unsure, ps, cis = [], [], [], []
    for i in range(len(cells) - 1):
        a, b = names[i], names[i + 1]
        d = welch(vals[i], vals[i + 1])
        ps.append(d.p)
        cis.append([d.diff - d.ci95, d.diff + d.ci95])
        if cells[i].identical_to(cells[i + 1]):
            unsure.append(f"{a} and {b} are identical cells: the same runs, seed by seed")
        elif noise is not None and d.significant and abs(d.diff) <= noise[0]:
            unsure.append(f"{a} vs {b}: difference {d.diff:+.3g} s, no larger than the {noise[0]:.3g} s between "
                          f"the identical cells {noise[1]} (the same runs, timed twice): machine noise")
        elif not d.significant:
            unsure.append(f"{a} vs {b}: difference {d.diff:+.3g}, 95 % CI [{d.diff - d.ci95:.3g}, "
                          f"{d.diff + d.ci95:.3g}] includes 0 (Welch, p = {d.p:.3g} ≥ {ALPHA})")
        elif (d.diff > 0) != down:
            against.append(f"{a} {'<' if down else '>'} {b} (Welch, p = {d.p:.3g})")
    ms = [mean_ci95(v)[0] for v in vals]
    parts = [f"{n} {mean_text(claim.metric, v)}" for n, v in zip(names, vals)]
    figures = " vs ".join(parts) if len(parts) == 2 else " → ".join(parts)
    if len(cells) == 2:
        figures += f" ({percent_change(ms[0], ms[1])})"
    over = "reached runs" if METRICS[claim.metric][1] == "reached" else "all runs"
    figures += f"; means over {over}, n = {' / '.join(str(len(v)) for v in vals)}"
    if against:
        holds, reason = False, "; ".join(against + unsure)
    elif unsure:
        holds, reason = INDISTINGUISHABLE, "; ".join(unsure)
    else:
        holds, reason = True, ""
    n = min(len(v) for v in vals)
    if claim.metric in WALL_TIMES:
        floor = (f"; identical cells {noise[1]} differ by {noise[0]:.3g} s, so a difference must exceed that"
                 if noise is not None else "; no identical cells in the group to measure its noise")
        notes = [*notes, "compute time is the run's wall time on a shared machine" + floor]
    return _finish(base, holds, figures, reason, notes, n, ci=cis[0] if len(cis) == 1 else None,
                   p=ps[0] if len(ps) == 1 else max(ps))


def _plan(claim: Claim, facts: dict[str, PlanFacts | str], base: dict) -> Verdict:
    scs = claim.scenarios or [claim.scenario]
    base["scenario"] = claim.scenario
    for sc in scs:
        if not isinstance(facts.get(sc), dict):
            return Verdict(holds=NOT_MEASURED, figures="—", reason=str(facts.get(sc) or f"the sweep has no {sc} cell"),
                           **base)
    q = claim.quantities
    note = "the global plan: deterministic; its times are medians of warm plans"
    if claim.test == "plan_growth_below":
        (q0,), (a, b) = q, (facts[sc] for sc in scs)
        ratio = b[q0] / a[q0]
        figures = (f"{scs[0]}: {quantity_text(q0, a[q0])}; {scs[1]}: {quantity_text(q0, b[q0])} "
                   f"(×{ratio:.2f}; {b['cells'] / a['cells']:.2f}× the cells)")
        holds = ratio < claim.bound
        reason = f"×{ratio:.2f} ≥ ×{claim.bound:g}"
    else:
        f = facts[scs[0]]
        x, y = f[q[0]], f[q[1]]
        if claim.test == "plan_share_above":
            figures = f"{quantity_text(q[0], x)} of {quantity_text(q[1], y)} ({100 * x / y:.0f} %)"
            holds, reason = x / y > claim.bound, f"{100 * x / y:.0f} % ≤ {100 * claim.bound:.0f} %"
        else:
            figures = f"{quantity_text(q[0], x)} vs {quantity_text(q[1], y)}"
            if "length" in q[0] and "length" in q[1]:
                figures += f" ({percent_change(x, y)})"
            holds, reason = x < y, f"{quantity_text(q[0], x)} is not below {quantity_text(q[1], y)}"
    return Verdict(holds=holds, figures=figures, reason="" if holds else reason, note=note, n=1, **base)


def judge_all(claims: list[Claim], groups: list[tuple[str, list[CellSum]]],
              facts: dict[str, PlanFacts | str] | None = None) -> list[Verdict]:
    """Every claim on every group, in the claims' order within each group."""
    return [judge(c, cells, label, facts) for label, cells in groups for c in claims]
