"""`eadfa_cli.report.write_report`: report.md with the paper's numbers, computed verdicts and PNG plots."""

from __future__ import annotations

import json
import re

from eadfa_cli.report import write_report
from eadfa_cli.sweep import SweepConfig, cells, run_sweep

PNG = b"\x89PNG\r\n\x1a\n"
VERDICT = re.compile(r"^- \*\*(holds|does not hold|not evaluated)\*\* — (.+?)(?: \[(.+?)\])?: ", re.M)


def _verdicts(text: str) -> dict[tuple[str, str], str]:
    return {(m.group(2), m.group(3) or ""): m.group(1) for m in VERDICT.finditer(text)}


def _pngs(out):
    pngs = sorted(out.glob("*.png"))
    assert pngs
    for p in pngs:
        assert p.read_bytes()[:8] == PNG and p.stat().st_size > 1000
    return pngs


def test_table4_report_from_a_real_small_sweep(tmp_path):
    sw = SweepConfig.model_validate({
        "name": "table4-saturation", "scenarios": ["paper-saturation"], "planners": ["ea-dfa"], "runs": 2,
        "base": {"sim.jitter": True, "sim.max_time": 30.0}, "grid": {"local_planner.k_sat": [0.5, 2.0]}})
    out = tmp_path / "t4"
    run_sweep(sw, out, jobs=1, resume=False)
    path = write_report(out)
    assert path == out / "report.md" and path.is_file()
    text = path.read_text()
    # the paper's numbers (SPEC §8) beside ours
    for paper in ("17.02", "18.11", "23.46", "13.9 %", "never reaches the goal"):
        assert paper in text
    assert "runs | 4 recorded of 4 expected" in text and "sweep config sha256" in text and "0.1.0" in text
    v = _verdicts(text)
    claims = {c for c, _ in v}
    assert claims == {"0.5× has contacts", "2× has none and is faster (shorter travel time) than 1×",
                      "5× never reaches", "length grows from 2× to 4×"}
    # k_sat 1, 4 and 5 are not in this sweep: those claims are not evaluated, never guessed
    assert v[("5× never reaches", "default safety form")] == "not evaluated"
    assert v[("0.5× has contacts", "default safety form")] in ("holds", "does not hold")
    pngs = {p.name for p in _pngs(out)}
    assert {"plot-contacts-vs-k_sat.png", "plot-length-vs-k_sat.png", "plot-success-vs-k_sat.png",
            "plot-travel_time-vs-k_sat.png"} <= pngs
    for name in pngs:
        assert f"]({name})" in text
    assert not list(out.glob(".*.part*"))  # atomic writes leave no temporaries


def _synthetic(out, sw: SweepConfig, metrics) -> None:
    """Write sweep.json + runs.jsonl with ``metrics(cell, seed) -> dict`` for every run."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "sweep.json").write_text(json.dumps({"sweep": sw.model_dump(mode="json"), "runs": 0}))
    lines = []
    for c in cells(sw):
        for i in range(sw.runs):
            seed = sw.seed + i
            m = {"outcome": "reached", "reached": True, "length": 20.0, "travel_time": 50.0, "avg_speed": 0.4,
                 "collisions": {"static": 0, "dynamic": 0}, "min_gap": 0.3, "heading_change_deg": 90.0,
                 "steps": 500, "step_ms": 1.0}
            m.update(metrics(c, seed))
            lines.append(json.dumps({"run_id": f"{c.cell_id}-{seed}", "cell_id": c.cell_id, **c.key, "seed": seed,
                                     "config_hash": "0123456789abcdef", "version": "0.1.0", "error": None, **m}))
    (out / "runs.jsonl").write_text("\n".join(lines) + "\n")


T5 = SweepConfig.model_validate({
    "name": "table5-strategies", "scenarios": ["paper-corridor"], "planners": ["ea-dfa"], "runs": 3,
    "grid": {"local_planner.weighting": ["fixed", "adaptive-1", "adaptive-2", "adaptive-3"]}})


def test_table5_verdicts_follow_the_data(tmp_path):
    paper_like = {"fixed": (0.44, 2), "adaptive-1": (0.42, 1), "adaptive-2": (0.38, 0), "adaptive-3": (0.27, 0)}

    def good(c, seed):
        speed, contacts = paper_like[c.key["local_planner.weighting"]]
        return {"avg_speed": speed + 0.001 * seed, "collisions": {"static": contacts, "dynamic": 0},
                "length": 21.0 if c.key["local_planner.weighting"] == "adaptive-2" else 20.0}

    _synthetic(tmp_path / "good", T5, good)
    text = write_report(tmp_path / "good").read_text()
    assert "0.4435" in text and "0.2745" in text and "+5.6 %" in text
    v = _verdicts(text)
    g = "default safety form"
    assert len(v) == 6 and set(v.values()) == {"holds"}
    assert v[("avg speed fixed > adaptive-1 > adaptive-2 > adaptive-3", g)] == "holds"
    _pngs(tmp_path / "good")

    def flipped(c, seed):
        m = good(c, seed)
        w = c.key["local_planner.weighting"]
        if w == "adaptive-3":
            m["avg_speed"] = 0.5  # now the fastest: the speed order breaks
        if w == "adaptive-2" and seed == 1:  # one run stops short: no longer "reaches in every run"
            m.update(outcome="deadlock", reached=False)
        if w == "fixed":
            m["collisions"] = {"static": 0, "dynamic": 0}
        return m

    _synthetic(tmp_path / "bad", T5, flipped)
    v2 = _verdicts(write_report(tmp_path / "bad").read_text())
    assert v2[("avg speed fixed > adaptive-1 > adaptive-2 > adaptive-3", g)] == "does not hold"
    assert v2[("adaptive-2 reaches the Target in every run with 0 contacts", g)] == "does not hold"
    assert v2[("fixed has ≥ 1 contact on average", g)] == "does not hold"
    # a run that did not reach never counts as collision-free
    assert v2[("adaptive-2 and adaptive-3 have none (every run reached, 0 contacts)", g)] == "does not hold"
    assert v2[("adaptive-1 has some contacts", g)] == "holds"

    def no_contacts(c, seed):
        w = c.key["local_planner.weighting"]
        return {"avg_speed": paper_like[w][0], "min_gap": 0.19 if w == "fixed" else 0.44}

    _synthetic(tmp_path / "none", T5, no_contacts)
    text = write_report(tmp_path / "none").read_text()
    line = next(x for x in text.splitlines() if "fixed has ≥ 1 contact on average" in x)
    # the report says why with the sweep's own figures: how close each strategy came
    assert "does not hold" in line and "closest approach over 3 runs was 0.190 m" in line
    assert "adaptive-1 0.440 m" in line and "guarded form" in line


def test_compare_and_generic_reports(tmp_path):
    cmp_sw = SweepConfig.model_validate({
        "name": "compare", "scenarios": ["paper-20x20-s1", "paper-30x30-s1"], "planners": ["dwa", "ea-dfa", "ea-dfa+"],
        "runs": 2})

    def runs(c, seed):
        if c.planner == "dwa" and c.scenario == "paper-20x20-s1":
            return {"outcome": "deadlock", "reached": False}
        if c.planner == "dwa":
            return {"collisions": {"static": 1, "dynamic": 0}}
        return {}

    _synthetic(tmp_path / "cmp", cmp_sw, runs)
    text = write_report(tmp_path / "cmp").read_text()
    assert "27.846" in text and "hits static obstacles" in text and "29.7279" in text
    v = _verdicts(text)
    assert v[("ea-dfa+ ≥ 95 % success with 0 contacts", "paper-20x20-s1, default safety form")] == "holds"
    assert v[("dwa deadlocks (most runs end in deadlock / no progress)", "paper-20x20-s1, default safety form")] == "holds"
    assert v[("dwa hits static obstacles", "paper-30x30-s1, default safety form")] == "holds"
    _pngs(tmp_path / "cmp")

    gen = SweepConfig.model_validate({
        "name": "my-sweep", "scenarios": ["paper-20x20-s2"], "planners": ["ea-dfa", "dwa"], "runs": 2,
        "grid": {"local_planner.k_sat": [1.0, 2.0, 3.0]}})
    _synthetic(tmp_path / "gen", gen, lambda c, seed: {"length": 20.0 + c.key["local_planner.k_sat"]})
    text = write_report(tmp_path / "gen").read_text()
    assert "## Cells" in text and "## Verdicts" not in text and "plot-length-vs-k_sat.png" in text
    assert {p.name for p in _pngs(tmp_path / "gen")} >= {"plot-success-vs-k_sat.png", "plot-length-vs-k_sat.png"}


def test_missing_files_is_an_input_error(tmp_path):
    import pytest

    from eadfa_cli.errors import InputFileError

    with pytest.raises(InputFileError):
        write_report(tmp_path)
