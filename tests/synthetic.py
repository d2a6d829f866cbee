"""Synthetic sweep folders for the report's tests: sweep.json + runs.jsonl written from a function
of (cell, seed), so a verdict's logic is checked on records built by hand, not on sweeps."""

from __future__ import annotations

import json
from pathlib import Path

from eadfa_cli.sweep import SweepConfig, cells

RUN = {"outcome": "reached", "reached": True, "length": 20.0, "travel_time": 50.0, "avg_speed": 0.4,
       "collisions": {"static": 0, "dynamic": 0}, "min_gap": 0.3, "heading_change_deg": 90.0, "steps": 500,
       "step_ms": 1.0, "compute_s": 0.5, "global_length": 19.8}


def write_sweep(out: Path, sw: SweepConfig, metrics) -> Path:
    """Write ``out/sweep.json`` and ``out/runs.jsonl`` with ``metrics(cell, seed) -> dict`` over
    :data:`RUN` for every run of ``sw``; returns ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "sweep.json").write_text(json.dumps({"sweep": sw.model_dump(mode="json"), "runs": 0}))
    from eadfa_cli.sweepguard import validate_sweep

    hashes = validate_sweep(sw)  # the config hash each cell's runs record (--resume checks it)
    lines = []
    for c in cells(sw):
        for i in range(sw.runs):
            seed = sw.seed + i
            m = {**RUN, **metrics(c, seed)}
            lines.append(json.dumps({"run_id": f"{c.cell_id}-{seed}", "cell_id": c.cell_id, **c.key, "seed": seed,
                                     "config_hash": hashes[c.cell_id], "version": "0.1.0", "error": None, **m}))
    (out / "runs.jsonl").write_text("\n".join(lines) + "\n")
    return out


def verdicts(out: Path) -> dict[tuple[str, str], dict]:
    """verdicts.json of a written report, by (claim id, group)."""
    def strict(token):  # RFC 8259 JSON: no NaN or Infinity tokens
        raise ValueError(f"verdicts.json holds {token}")

    doc = json.loads((out / "verdicts.json").read_text(encoding="utf-8"), parse_constant=strict)
    return {(v["id"], v["group"]): v for v in doc}


def holds(out: Path) -> dict[str, object]:
    """claim id -> holds, for a report with one group."""
    vs = verdicts(out)
    assert len({g for _, g in vs}) == 1, "one group expected"
    return {i: v["holds"] for (i, _), v in vs.items()}


def reported(out: Path, sw: SweepConfig, metrics) -> Path:
    """:func:`write_sweep`, then its report (report.md, verdicts.json, plots); returns ``out``."""
    from eadfa_cli.report import write_report

    write_report(write_sweep(out, sw, metrics))
    return out
