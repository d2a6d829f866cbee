"""`eadfa_cli.report.write_report`: report.md and verdicts.json with the paper's numbers, the
verdicts computed from the runs, and PNG plots."""

from __future__ import annotations

import json
import re

import pytest
from synthetic import holds, reported, verdicts, write_sweep

from eadfa_cli.report import SECTIONS, Section, Verdict, sweep_section, write_report
from eadfa_cli.sweep import SweepConfig, run_sweep

PNG = b"\x89PNG\r\n\x1a\n"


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
    # the paper's numbers (SPEC §8) beside ours, its planning time beside our compute time
    for paper in ("17.0221", "18.1070", "23.4629", "37.4450", "never reaches the goal", "compute time s (reached)"):
        assert paper in text
    assert "runs | 4 recorded of 4 expected" in text and "sweep config sha256" in text and "0.1.0" in text
    v = holds(out)
    # every Table 4 claim has a verdict; those needing k_sat 1, 3, 4 or 5 are not measured, never guessed
    assert len(v) == 10
    for claim in ("t4-none-at-1", "t4-2-faster-than-1", "t4-never-at-5", "t4-time-falls-0.5-to-4"):
        assert v[claim] == "not measured"
    runs = [json.loads(x) for x in (out / "runs.jsonl").read_text().splitlines()]
    two = [r for r in runs if r["local_planner.k_sat"] == 2.0]
    assert v["t4-none-at-2"] == (sum(r["collisions"]["static"] + r["collisions"]["dynamic"] for r in two) == 0)
    pngs = {p.name for p in _pngs(out)}
    assert {"plot-contacts-vs-k_sat.png", "plot-length-vs-k_sat.png", "plot-success-vs-k_sat.png",
            "plot-travel_time-vs-k_sat.png"} <= pngs
    for name in pngs:
        assert f"]({name})" in text
    assert not list(out.glob(".*.part*"))  # atomic writes leave no temporaries


T4 = SweepConfig.model_validate({
    "name": "table4-saturation", "scenarios": ["paper-saturation"], "planners": ["ea-dfa"], "runs": 12,
    "grid": {"local_planner.k_sat": [0.5, 1.0, 2.0, 3.0, 4.0, 5.0]}})


def test_table4_verdicts_follow_the_data(tmp_path):
    def paper_like(c, seed):
        k, e = c.key["local_planner.k_sat"], 0.01 * (seed % 3)  # a spread, so every cell is a sample
        m = {"compute_s": {0.5: 37.4, 1.0: 27.0, 2.0: 23.3, 3.0: 20.0, 4.0: 18.2}.get(k, 60.0) + e,
             "length": {0.5: 17.0, 1.0: 17.5, 2.0: 18.1, 3.0: 20.0, 4.0: 23.5}.get(k, 9.0) + e}
        if k == 0.5 and seed % 2 == 0:
            m["collisions"] = {"static": 2, "dynamic": 0}
        if k == 5.0:
            m.update(outcome="no_progress", reached=False)
        return m

    v = holds(reported(tmp_path / "good", T4, paper_like))
    assert set(v.values()) == {True}, v
    text = (tmp_path / "good" / "report.md").read_text()
    assert "**The paper's claims** (10 claims, 10 verdicts): 10 hold, 0 do not hold" in text
    # 2x vs 1x: Welch on compute times 23.31 vs 27.01 s (the paper's planning time), -13.7 %
    assert "2× 23.31 ± 0.01 s vs 1× 27.01 ± 0.01 s (-13.7 %)" in text

    def close_times(c, seed):  # the issue's figures: 39.55 ± 0.09 vs 39.59 ± 0.06 s, n = 3
        m = paper_like(c, seed)
        k = c.key["local_planner.k_sat"]
        if k in (1.0, 2.0):
            m["compute_s"] = {2.0: (39.51, 39.55, 39.59), 1.0: (39.565, 39.59, 39.615)}[k][seed % 3]
        return m

    sw3 = T4.model_copy(update={"runs": 3})
    out = reported(tmp_path / "close", sw3, close_times)
    v = holds(out)
    assert v["t4-2-faster-than-1"] == "indistinguishable"
    w = verdicts(out)[("t4-2-faster-than-1", "default safety form")]
    assert w["n"] == 3 and "n = 3 < 10" in w["note"] and "includes 0" in w["reason"] and w["p"] > 0.05
    assert w["ci"][0] < 0 < w["ci"][1]

    def identical_low(c, seed):  # 0.5x and 1x the same runs (d_sat = 0 for both, cell-centre reference)
        m = paper_like(c, seed)
        if c.key["local_planner.k_sat"] in (0.5, 1.0):
            m.update(compute_s=30.0 + seed, length=17.2 + 0.01 * seed, collisions={"static": 0, "dynamic": 0})
        return m

    out = reported(tmp_path / "same", T4, identical_low)
    v = holds(out)
    text = (out / "report.md").read_text()
    assert "**Identical cells:** 0.5× and 1× are the same runs, seed by seed (d_sat = 0.000 / 0.000 m)" in text
    assert v["t4-0.5-shortest"] == v["t4-length-grows-0.5-to-4"] == v["t4-time-falls-0.5-to-4"] == "indistinguishable"
    assert "0.5× and 1× are identical cells" in verdicts(out)[("t4-0.5-shortest", "default safety form")]["reason"]
    assert v["t4-contacts-at-0.5"] is False  # no contact at all at 0.5x: exactly 0, not above it


T5 = SweepConfig.model_validate({
    "name": "table5-strategies", "scenarios": ["paper-corridor"], "planners": ["ea-dfa"], "runs": 12,
    "grid": {"local_planner.weighting": ["fixed", "adaptive-1", "adaptive-2", "adaptive-3"]}})
PAPER_T5 = {"fixed": (0.44, 2, 20.0, 45.0), "adaptive-1": (0.42, 1, 20.5, 48.0), "adaptive-2": (0.38, 0, 21.0, 55.0),
            "adaptive-3": (0.27, 0, 21.0, 78.0)}


def _t5(c, seed):
    speed, contacts, length, time = PAPER_T5[c.key["local_planner.weighting"]]
    e = 0.001 * (seed % 4)
    return {"avg_speed": speed + e, "collisions": {"static": contacts * (seed % 2), "dynamic": 0},
            "length": length + e, "travel_time": time + e}


def test_table5_verdicts_follow_the_data(tmp_path):
    v = holds(reported(tmp_path / "good", T5, _t5))
    assert set(v.values()) == {True}, v
    text = (tmp_path / "good" / "report.md").read_text()
    assert "0.4435" in text and "0.2745" in text and "29.6180" in text
    _pngs(tmp_path / "good")

    def issue_cases(c, seed):
        m = _t5(c, seed)
        w = c.key["local_planner.weighting"]
        if w == "adaptive-3" and seed == 5:  # one run stops short, without a contact
            m.update(outcome="no_progress", reached=False, length=9.0, avg_speed=0.1, travel_time=600.0)
        if w == "adaptive-3":
            m["avg_speed"] = 0.5 + 0.001 * (seed % 4)  # now the fastest: the speed order breaks
        if w == "fixed":
            m.update(collisions={"static": 0, "dynamic": 0}, min_gap=0.19)
        return m

    out = reported(tmp_path / "bad", T5, issue_cases)
    v = holds(out)
    assert v["t5-speed-order"] is False and v["t5-a2-faster-than-a3"] is False
    # "adaptive-3 has no collision" is about contacts: a run that did not reach does not refute it
    assert v["t5-a3-none"] is True and v["t5-a2-none"] is True
    # the mean over reached runs: the run that stopped short adds no 600 s to adaptive-3's time
    assert v["t5-a2-quicker-than-a3"] is True
    w = verdicts(out)[("t5-fixed-collides", "default safety form")]
    assert w["holds"] is False and "closest approach over 12 runs was 0.190 m" in w["reason"]
    assert "guarded form" in w["reason"]


def test_compare_counts_the_papers_claims_apart_from_ours(tmp_path):
    sw = SweepConfig.model_validate({
        "name": "compare", "scenarios": ["paper-20x20-s1", "paper-20x20-s2", "paper-30x30-s1", "paper-30x30-s2"],
        "planners": ["dwa", "ea-dfa", "ea-dfa+"], "runs": 10})

    def runs(c, seed):
        e = 0.01 * seed
        if c.planner == "dwa":  # one run repeated: dwa does not perceive the squares
            return {"paper-20x20-s1": {"outcome": "deadlock", "reached": False, "length": 10.3},
                    "paper-20x20-s2": {"length": 35.0, "travel_time": 80.0, "avg_speed": 0.44},
                    "paper-30x30-s1": {"collisions": {"static": 0, "dynamic": 1}},
                    "paper-30x30-s2": {"collisions": {"static": 0, "dynamic": 6}}}[c.scenario]
        if c.planner == "ea-dfa" and c.scenario == "paper-30x30-s2" and seed % 3:  # fragments of failed runs
            return {"outcome": "deadlock", "reached": False, "length": 30.0 + e, "collisions": {"static": 0,
                                                                                                "dynamic": 2}}
        if c.planner == "ea-dfa" and c.scenario == "paper-30x30-s2":
            return {"length": 48.0 + e, "global_length": 40.7}
        return {"length": 20.0 + e, "travel_time": 85.0 + e, "avg_speed": 0.3}

    out = reported(tmp_path / "cmp", sw, runs)
    vs = verdicts(out)
    g = "default safety form"
    v = {i: x["holds"] for (i, _), x in vs.items()}
    assert v["s1-dwa-deadlock"] is True and v["s2-dwa-longer"] is True and v["s2-dwa-quicker"] is True
    # a dwa cell is one run repeated: n = 1, said so
    assert vs[("s2-dwa-longer", g)]["n"] == 1 and "gave one run (deterministic)" in vs[("s2-dwa-longer", g)]["note"]
    # "several collisions": dynamic ones count; "hits static obstacles" needs static ones
    assert v["s4-dwa-several"] is True and v["s4-dwa-hits-dynamic"] is True
    assert v["s4-dwa-hits-static"] is False and v["s3-dwa-hits-static"] is False
    # ea-dfa's length on 30x30 S2 is over its reached runs (48.0x m), not the failed fragments too
    assert re.search(r"^ea-dfa 48\.0\d ± ", vs[("s4-eadfa-shorter-than-dwa", g)]["our_value"])
    assert v["s4-eadfa-reaches"] is False and v["s4-eadfa-no-collision"] is False
    assert v["s1-eadfa-time"] == "not measured" and vs[("s1-eadfa-time", g)]["reason"]
    # every claim of the sweep, and the headline counts the paper's only
    from eadfa_cli.report.claims import claims_of

    assert {i for i, _ in vs} == {c.id for c in claims_of("compare")}
    text = (out / "report.md").read_text()
    n_paper = sum(1 for c in claims_of("compare") if c.source == "paper")
    assert f"**The paper's claims** ({n_paper} claims, {n_paper} verdicts)" in text
    assert "Our own targets, not counted above (4 verdicts): 4 hold" in text
    assert "29.7279" in text and "(1 distinct)" in text
    _pngs(out)


def test_generic_report_has_no_verdicts(tmp_path):
    gen = SweepConfig.model_validate({
        "name": "my-sweep", "scenarios": ["paper-20x20-s2"], "planners": ["ea-dfa", "dwa"], "runs": 2,
        "grid": {"local_planner.k_sat": [1.0, 2.0, 3.0]}})
    out = write_sweep(tmp_path / "gen", gen, lambda c, seed: {"length": 20.0 + c.key["local_planner.k_sat"]})
    text = write_report(out).read_text()
    assert "## Cells" in text and "## Verdicts" not in text and "plot-length-vs-k_sat.png" in text
    assert not (out / "verdicts.json").exists()
    assert {p.name for p in _pngs(out)} >= {"plot-success-vs-k_sat.png", "plot-length-vs-k_sat.png"}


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
                                                     f"{s.reached}/{s.n}", source="ours", id="mine")])

    try:
        with pytest.raises(ValueError, match="already registered"):
            sweep_section("my-claims")(my_claims)
        with pytest.raises(ValueError, match="source"):  # a verdict is the paper's or ours, nothing else
            Verdict("every run reaches", "", True, "3/3", source="mine")
        with pytest.raises(ValueError, match="holds"):
            Verdict("every run reaches", "", "maybe", "3/3")
        text = write_report(write_sweep(tmp_path / "ok", sw, lambda c, seed: {})).read_text()
        assert "## My table" in text and re.search(r"\*\*holds\*\* — every run reaches: 3/3", text)
        assert "Our own targets, not counted above (1 verdicts): 1 hold" in text and "paper's claims**" not in text
        short = write_sweep(tmp_path / "short", sw,
                            lambda c, seed: {"outcome": "timeout", "reached": False} if seed == 2 else {})
        assert "**does not hold** — every run reaches: 2/3" in write_report(short).read_text()
        assert json.loads((short / "verdicts.json").read_text())[0]["holds"] is False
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
    from eadfa_cli.report.paper import paper_rows

    t4 = paper_rows("table4-saturation")
    assert list(t4) == ["0.5", "1", "2", "3", "4", "5"] and t4["0.5"]["length"] == "17.0221"
    assert t4["2"]["time"] == "23.2600"  # the paper's planning time
    assert list(paper_rows("table5-strategies")) == ["fixed", "adaptive-1", "adaptive-2", "adaptive-3"]
    assert paper_rows("compare")["paper-30x30-s2"]["length"] == {"ea-dfa": 41.855, "dwa": 43.68}
    assert paper_rows("my-sweep") == {}
