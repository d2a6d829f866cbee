"""`eadfa_cli.report.write_report`: report.md with the paper's numbers, computed verdicts and PNG plots."""

from __future__ import annotations

import json
import re

import pytest

from eadfa_cli.report import SECTIONS, Section, Verdict, sweep_section, write_report
from eadfa_cli.report.cells import summarise_cells
from eadfa_cli.report.writer import read_sweep_folder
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
    g = "default safety form"
    for claim in ("5× never reaches", "2× has none and is faster (shorter travel time) than 1×",
                  "length grows from 2× to 4×"):
        assert v[(claim, g)] == "not evaluated"
    # the one claim this sweep can check follows its runs
    runs = [json.loads(x) for x in (out / "runs.jsonl").read_text().splitlines()]
    half = [r for r in runs if r["local_planner.k_sat"] == 0.5]
    contacts = sum(r["collisions"]["static"] + r["collisions"]["dynamic"] for r in half)
    assert v[("0.5× has contacts", g)] == ("holds" if contacts else "does not hold")
    assert f"{contacts} contact events in 2 runs" in text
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


T4 = SweepConfig.model_validate({
    "name": "table4-saturation", "scenarios": ["paper-saturation"], "planners": ["ea-dfa"], "runs": 3,
    "grid": {"local_planner.k_sat": [0.5, 1.0, 2.0, 4.0, 5.0]}})


def test_table4_verdicts_follow_the_data(tmp_path):
    def paper_like(c, seed):
        k = c.key["local_planner.k_sat"]
        m = {"travel_time": {1.0: 45.0, 2.0: 40.0}.get(k, 50.0), "length": {2.0: 18.0, 4.0: 24.0}.get(k, 17.5)}
        if k == 0.5 and seed == 0:
            m["collisions"] = {"static": 1, "dynamic": 0}
        if k == 5.0:
            m.update(outcome="no_progress", reached=False)
        return m

    _synthetic(tmp_path / "good", T4, paper_like)
    text = write_report(tmp_path / "good").read_text()
    v = _verdicts(text)
    g = "default safety form"
    assert len(v) == 4 and set(v.values()) == {"holds"}
    # 2× vs 1×: (40 - 45) / 45 = -11.1 %; 2× -> 4×: (24 - 18) / 18 = +33.3 %
    assert "travel time 2× 40.00 ± 0.00 s vs 1× 45.00 ± 0.00 s (-11.1 %)" in text
    assert "2× 18.00 ± 0.00 → 4× 24.00 ± 0.00 m (+33.3 %; CIs do not overlap)" in text
    assert "1 contact events in 3 runs (1/3 runs with a contact; static 1, dynamic 0)" in text

    def opposite(c, seed):
        k = c.key["local_planner.k_sat"]
        m = {"travel_time": {1.0: 45.0, 2.0: 46.0}.get(k, 50.0), "length": {2.0: 18.0, 4.0: 17.0}.get(k, 17.5)}
        if k == 5.0 and seed < 2:  # the last run of 5× reaches; no contact at 0.5×
            m.update(outcome="no_progress", reached=False)
        return m

    _synthetic(tmp_path / "bad", T4, opposite)
    v = _verdicts(write_report(tmp_path / "bad").read_text())
    assert len(v) == 4 and set(v.values()) == {"does not hold"}

    def fast_but_touching(c, seed):  # 2× is faster than 1×, but one of its runs has a contact
        m = paper_like(c, seed)
        if c.key["local_planner.k_sat"] == 2.0 and seed == 1:
            m["collisions"] = {"static": 0, "dynamic": 1}
        return m

    _synthetic(tmp_path / "touch", T4, fast_but_touching)
    text = write_report(tmp_path / "touch").read_text()
    assert _verdicts(text)[("2× has none and is faster (shorter travel time) than 1×", g)] == "does not hold"
    assert "none: no, faster: yes" in text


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
        "name": "compare", "scenarios": ["paper-20x20-s1", "paper-20x20-s2", "paper-30x30-s1"],
        "planners": ["dwa", "ea-dfa", "ea-dfa+"], "runs": 2})

    def runs(c, seed):
        if c.planner == "dwa" and c.scenario == "paper-20x20-s1":
            return {"outcome": "deadlock", "reached": False}
        if c.planner == "dwa" and c.scenario == "paper-20x20-s2":
            return {"length": 33.0}
        if c.planner == "dwa":
            return {"collisions": {"static": 1, "dynamic": 0}}
        if c.planner == "ea-dfa+" and c.scenario == "paper-30x30-s1" and seed == 1:
            return {"collisions": {"static": 0, "dynamic": 1}}
        return {}

    _synthetic(tmp_path / "cmp", cmp_sw, runs)
    text = write_report(tmp_path / "cmp").read_text()
    assert "27.846" in text and "hits static obstacles" in text and "29.7279" in text
    v = _verdicts(text)
    g = "default safety form"
    assert v[("ea-dfa+ ≥ 95 % success with 0 contacts", f"paper-20x20-s1, {g}")] == "holds"
    assert v[("ea-dfa+ ≥ 95 % success with 0 contacts", f"paper-30x30-s1, {g}")] == "does not hold"
    assert v[("dwa deadlocks (most runs end in deadlock / no progress)", f"paper-20x20-s1, {g}")] == "holds"
    assert v[("dwa reaches with 0 contacts on a longer path than ea-dfa", f"paper-20x20-s2, {g}")] == "holds"
    assert v[("dwa hits static obstacles", f"paper-30x30-s1, {g}")] == "holds"
    # ours (33 - 20) / 20 = +65.0 %; the paper's (33.472 - 28.052) / 28.052 = +19.3 %
    assert "(+65.0 %; paper +19.3 %)" in text
    # the ea-dfa+ checks are our own target: counted with the rest, and apart
    assert "8 hold, 1 do not hold, 0 not evaluated." in text
    assert ("Of the paper's claims: 6 hold, 0 do not hold, 0 not evaluated; "
            "of our own targets: 2 hold, 1 do not hold, 0 not evaluated.") in text
    sw, records = read_sweep_folder(tmp_path / "cmp")
    verdicts = SECTIONS["compare"](summarise_cells(records, sw), sw, tmp_path / "cmp").verdicts
    assert {(x.claim.split()[0], x.source) for x in verdicts} == {("ea-dfa+", "ours"), ("ea-dfa", "paper"),
                                                                  ("dwa", "paper")}
    _pngs(tmp_path / "cmp")

    gen = SweepConfig.model_validate({
        "name": "my-sweep", "scenarios": ["paper-20x20-s2"], "planners": ["ea-dfa", "dwa"], "runs": 2,
        "grid": {"local_planner.k_sat": [1.0, 2.0, 3.0]}})
    _synthetic(tmp_path / "gen", gen, lambda c, seed: {"length": 20.0 + c.key["local_planner.k_sat"]})
    text = write_report(tmp_path / "gen").read_text()
    assert "## Cells" in text and "## Verdicts" not in text and "plot-length-vs-k_sat.png" in text
    assert {p.name for p in _pngs(tmp_path / "gen")} >= {"plot-success-vs-k_sat.png", "plot-length-vs-k_sat.png"}


def test_missing_files_is_an_input_error(tmp_path):
    from eadfa_cli.errors import InputFileError

    with pytest.raises(InputFileError):
        write_report(tmp_path)


def test_a_registered_section_writes_its_sweeps_report(tmp_path):
    sw = SweepConfig.model_validate({"name": "my-claims", "scenarios": ["paper-20x20-s2"], "planners": ["ea-dfa"],
                                     "runs": 3})

    @sweep_section("my-claims")
    def my_claims(sums, sw, out_dir):
        (s,) = sums
        return Section(["## My table", ""], [Verdict("every run reaches", "", s.reached == s.n,
                                                     f"{s.reached}/{s.n}", source="ours")])

    try:
        with pytest.raises(ValueError, match="already registered"):
            sweep_section("my-claims")(my_claims)
        with pytest.raises(ValueError, match="source"):  # a verdict is the paper's or ours, nothing else
            Verdict("every run reaches", "", True, "3/3", source="mine")
        _synthetic(tmp_path / "ok", sw, lambda c, seed: {})
        text = write_report(tmp_path / "ok").read_text()
        assert "## My table" in text and "- **holds** — every run reaches: 3/3" in text
        assert "1 hold, 0 do not hold, 0 not evaluated." in text and "Of the paper's claims" not in text
        _synthetic(tmp_path / "short", sw, lambda c, seed: {"outcome": "timeout", "reached": False} if seed == 2 else {})
        assert "- **does not hold** — every run reaches: 2/3" in write_report(tmp_path / "short").read_text()
    finally:
        SECTIONS.pop("my-claims")


def test_text_tables_escape_every_special_character():
    from eadfa_cli.render.tables import latex_escape, text_table

    assert latex_escape("\\&%$#_{}~^") == (r"\textbackslash{}\&\%\$\#\_\{\}\textasciitilde{}"
                                           r"\textasciicircum{}")
    assert latex_escape(r"\&") == r"\textbackslash{}\&"  # an escape is never escaped again
    assert text_table(["k_sat", "rate %"], [["a&b", "$x^2$"], ["{~}", "#1"]], "latex") == [
        r"\begin{tabular}{ll}",
        r"k\_sat & rate \% \\ \hline",
        r"a\&b & \$x\textasciicircum{}2\$ \\",
        r"\{\textasciitilde{}\} & \#1 \\",
        r"\end{tabular}",
    ]
    assert text_table(["a|b", "c"], [["x|y", 2]]) == ["| a\\|b | c |", "|---|---|", "| x\\|y | 2 |"]
    with pytest.raises(ValueError, match="unknown table format"):
        text_table(["a"], [], "html")


def test_paper_numbers_come_from_the_data_file():
    from eadfa_cli.report.paper import paper_claim, paper_rows

    t4 = paper_rows("table4-saturation")
    assert list(t4) == ["0.5", "1", "2", "3", "4", "5"] and t4["0.5"]["length"] == "17.02"
    assert list(paper_rows("table5-strategies")) == ["fixed", "adaptive-1", "adaptive-2", "adaptive-3"]
    assert paper_rows("compare")["paper-30x30-s2"]["length"] == {"ea-dfa": 41.855, "dwa": 43.68}
    assert "dwa" not in paper_rows("compare")["paper-20x20-s1"]["length"]  # the paper's dwa deadlocks there
    assert paper_claim("table5-strategies", "speed-order") == "0.4435 > 0.4209 > 0.3825 > 0.2745 m/s"
    assert paper_rows("my-sweep") == {}
    with pytest.raises(KeyError, match="paper.toml has no"):
        paper_claim("table4-saturation", "no-such-claim")
