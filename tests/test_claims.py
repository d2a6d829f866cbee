"""The claims file (``eadfa_cli/report/claims.toml``) against the bundled sweeps and their reports:
every claim is well formed, names cells its sweep has, and gets a verdict in verdicts.json; and
the judge's rules on cells built by hand."""

from __future__ import annotations

import pytest
from synthetic import reported, verdicts

from eadfa_cli.report.cells import CellSum
from eadfa_cli.report.claims import Claim, all_claims, claims_of
from eadfa_cli.report.judge import METRICS, judge
from eadfa_cli.report.plan_facts import QUANTITY_TEXT
from eadfa_cli.sweep import bundled_sweeps, load_sweep

PAPER_SWEEPS = ("compare", "table4-saturation", "table5-strategies")


def test_every_claim_names_what_its_sweep_has():
    claims = all_claims()
    assert len({c.id for c in claims}) == len(claims)
    for c in claims:
        assert c.sweep in bundled_sweeps(), c.id
        sw = load_sweep(c.sweep)
        assert not c.scenario or c.scenario in sw.scenarios, c.id
        assert all(sc in sw.scenarios for sc in c.scenarios), c.id
        assert c.metric in METRICS or c.metric.startswith("plan."), c.id
        assert all(q in QUANTITY_TEXT for q in c.quantities), c.id
        for sel in c.cells:
            for k, v in sel.items():
                swept = {"planner": sw.planners, "scenario": sw.scenarios, **sw.grid, **sw.zip}
                assert k in swept and v in swept[k], (c.id, k, v)
        assert c.paper_value or c.source == "ours", c.id
    # the paper's tables and §5: Table 4 (10 claims), Table 5 (10), the four scenarios (51)
    per = {s: sum(1 for c in claims if c.sweep == s and c.source == "paper") for s in PAPER_SWEEPS}
    assert per == {"compare": 51, "table4-saturation": 10, "table5-strategies": 10}
    assert {c.id for c in claims if c.source == "ours"} == {
        "ours-s1-eadfa-plus", "ours-s2-eadfa-plus", "ours-s3-eadfa-plus", "ours-s4-eadfa-plus", "ours-t5-a2-reaches"}


@pytest.mark.parametrize("sweep", PAPER_SWEEPS)
def test_every_claim_of_a_paper_sweep_gets_a_verdict(tmp_path, sweep):
    sw = load_sweep(sweep).model_copy(update={"runs": 2})
    out = reported(tmp_path / sweep, sw, lambda c, seed: {"length": 20.0 + 0.1 * seed})
    vs = verdicts(out)
    groups = {g for _, g in vs}
    want = {c.id for c in claims_of(sweep)}
    for g in groups:  # every claim in every group of cells (e.g. each safety form), none missing
        assert {i for i, gg in vs if gg == g} == want
    for v in vs.values():
        assert set(v) >= {"claim", "source", "scenario", "metric", "paper_value", "our_value", "ci", "n", "holds"}
        assert v["holds"] in (True, False, "indistinguishable", "not measured")
        assert v["holds"] is True or v["reason"], v
    text = (out / "report.md").read_text()
    n_paper = sum(1 for c in claims_of(sweep) if c.source == "paper")
    assert f"**The paper's claims** ({n_paper} claims, {n_paper * len(groups)} verdicts)" in text


def _cell(key: dict, runs: list[dict]) -> CellSum:
    recs = [{"seed": i, "run_id": f"x-{i}", "cell_id": "x", **key, "error": None, "outcome": "reached",
             "reached": True, "collisions": {"static": 0, "dynamic": 0}, "global_length": 20.0, **r}
            for i, r in enumerate(runs)]
    n = len(recs)
    return CellSum(key, {"n": n, "clean_success_rate": 1.0, "outcomes": {"reached": n}}, None, recs)


def _claim(**kw) -> Claim:
    base = dict(id="c", sweep="compare", source="paper", where="", claim="a claim", metric="length",
                comparison="", paper_value="x", test="greater", cells=[{"planner": "a"}, {"planner": "b"}])
    return Claim(**{**base, **kw})


def test_two_cells_by_welch():
    a = _cell({"planner": "a"}, [{"length": v} for v in (21.0, 22.0, 23.0)])
    b = _cell({"planner": "b"}, [{"length": v} for v in (24.0, 25.0, 26.0)])
    # 22 vs 25: t = -3.674, df = 4, p = 0.0213 (test_stats.test_welch_by_hand)
    v = judge(_claim(test="less"), [a, b], "g")
    assert v.holds is True and v.p == pytest.approx(0.0213116, abs=1e-6) and v.n == 3 and "n = 3 < 10" in v.note
    assert v.ci == pytest.approx([-3 - 2.7764451 * (2 / 3) ** 0.5, -3 + 2.7764451 * (2 / 3) ** 0.5], abs=1e-6)
    assert judge(_claim(test="greater"), [a, b], "g").holds is False
    near = _cell({"planner": "b"}, [{"length": v} for v in (21.5, 22.5, 23.5)])
    v = judge(_claim(test="greater"), [near, a], "g")
    assert v.holds == "indistinguishable" and "includes 0" in v.reason
    missing = judge(_claim(), [a], "g")
    assert missing.holds == "not measured" and missing.reason == "the sweep has no b cell"


def test_deterministic_and_identical_cells():
    one = _cell({"planner": "a"}, [{"length": 30.0}] * 30)  # 30 seeds, one run
    b = _cell({"planner": "b"}, [{"length": v} for v in (24.0, 25.0, 26.0, 25.0)])
    v = judge(_claim(), [one, b], "g")
    assert one.deterministic and v.holds is True and v.n == 1 and "its 30 seeds gave one run" in v.note
    twin = _cell({"planner": "b"}, [{"length": 30.0}] * 30)
    v = judge(_claim(), [one, twin], "g")
    assert one.identical_to(twin) and v.holds == "indistinguishable" and "identical cells" in v.reason


def test_counts_and_bounds():
    hit = _cell({"planner": "a"}, [{"collisions": {"static": 0, "dynamic": 1}}] + [{}] * 9)
    none = _claim(test="none", metric="contacts", cells=[{"planner": "a"}])
    v = judge(none, [hit], "g")
    assert v.holds is False and "1 of 10 runs go against it" in v.reason
    # one contact in ten runs: a mean of 0.1 per run is not shown to be above 0
    above = _claim(test="above", metric="contacts", bound=0.0, cells=[{"planner": "a"}])
    assert judge(above, [hit], "g").holds == "indistinguishable"
    static = _claim(test="above", metric="contacts.static", bound=0.0, cells=[{"planner": "a"}])
    assert judge(static, [hit], "g").holds is False  # every run has exactly 0 static contacts
    # the path's excess over the global path, over reached runs: 2 % and 3 % against a 2.2 % bound
    close = _claim(test="below", metric="path_excess", bound=2.2, cells=[{"planner": "a"}])
    runs = [{"length": 20.4 + 0.001 * i} for i in range(10)] + [{"length": 5.0, "reached": False}]
    assert judge(close, [_cell({"planner": "a"}, runs)], "g").holds is True
    runs = [{"length": 20.6 + 0.001 * i} for i in range(10)]
    assert judge(close, [_cell({"planner": "a"}, runs)], "g").holds is False


def test_the_reproduction_page_links_every_failing_verdict_to_its_reason(tmp_path, cli):
    dirs = []
    for sweep in ("table4-saturation", "table5-strategies"):
        sw = load_sweep(sweep).model_copy(update={"runs": 2})
        from synthetic import write_sweep

        dirs.append(str(write_sweep(tmp_path / sweep, sw, lambda c, seed: {"length": 20.0 + 0.1 * seed})))
    page = tmp_path / "docs" / "reproduction.md"
    page.parent.mkdir()
    code, out, err = cli("report", *dirs, "--reproduction", str(page))
    assert code == 0, err
    assert out == ""  # data only on stdout: a report is files, each confirmed on stderr, its page first
    wrote = [line.removeprefix("eadfa: wrote ").split(" (")[0] for line in err.splitlines()]
    assert [w for w in wrote if w.endswith(".md")] == [f"{d}/report.md" for d in dirs] + [str(page)]
    assert all(f"{d}/verdicts.json" in wrote for d in dirs)
    text = page.read_text()
    assert text.startswith("# The paper's claims, reproduced") and "Measured at commit" in text
    vs = [v for d in dirs for v in verdicts(tmp_path / d).values()]
    for v in vs:  # every claim is in the table; each one that does not hold links to its reason
        assert v["claim"] in text
    import re

    links = set(re.findall(r"\]\(#([a-z0-9-]+)\)", text))
    anchors = set(re.findall(r'<a id="([a-z0-9-]+)"></a>', text))
    assert links <= anchors
    assert sum(1 for v in vs if v["holds"] is not True) == len(anchors - {"table4-saturation", "table5-strategies"})
    code, _, err = cli("report", str(tmp_path), "--reproduction", str(page))
    assert code == 2 and "sweep.json" in err


def test_wall_times_must_exceed_the_noise_of_identical_cells():
    def cell(k, times, length=18.0):
        return _cell({"local_planner.k_sat": k}, [{"compute_s": t, "length": length + 0.01 * (i % 3)}
                                                  for i, t in enumerate(times)])

    # 0.5x and 1x are the same runs timed twice: 0.110 s vs 0.130 s on average (0.020 s of noise)
    half, one = cell(0.5, [0.11 + 0.001 * (i % 5) - 0.002 for i in range(20)]), cell(1.0, [0.13] * 20)
    two = cell(2.0, [0.115 + 0.001 * (i % 5) for i in range(20)], length=18.2)
    faster = _claim(test="less", metric="compute_s", sweep="table4-saturation",
                    cells=[{"local_planner.k_sat": 2.0}, {"local_planner.k_sat": 1.0}])
    v = judge(faster, [half, one, two], "g")
    # Welch alone finds 2x (0.117 s) below 1x (0.130 s), but by less than the identical cells differ
    assert v.holds == "indistinguishable" and "machine noise" in v.reason and "0.5× and 1×" in v.reason
    much = cell(2.0, [0.07 + 0.001 * (i % 5) for i in range(20)], length=18.2)
    assert judge(faster, [half, one, much], "g").holds is True
