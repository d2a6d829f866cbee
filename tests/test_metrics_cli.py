"""The metrics where the user looks: simulate --json and its record, the simulate table, `eadfa
metrics` on new and old records, sweeps (aggregates, tables) and reports, and the plugin contract."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from eadfa_cli import registry
from eadfa_cli.errors import PluginError
from eadfa_cli.metrics.catalogue import catalogue, compute_metrics
from eadfa_cli.plugin_api import Metric, MetricInfo
from eadfa_cli.stats import summarise

DATA = Path(__file__).resolve().parent / "data"
SCENARIO = str(DATA / "crossing.toml")  # a 7 x 5 m room, a square crossing the path: ~240 steps
OLD = DATA / "run-before-metrics.json"  # written by eadfa 0.1.0 before the metric plugins existed
PLUGIN_METRICS = [n for n, m in catalogue().items() if m.plugin]


def test_simulate_json_the_record_and_eadfa_metrics_give_the_same_numbers(cli, tmp_path):
    rec = tmp_path / "run.json"
    code, out, err = cli("simulate", SCENARIO, "--json", "--out", str(rec))
    assert code == 0, err
    summary = json.loads(out)
    doc = json.loads(rec.read_text())
    assert {"smoothness", "efficiency", "safety"} <= set(summary["metric_params"])
    assert summary["metric_params"]["safety"]["d_safe"] == 0.75  # the scenario's robot.safety_distance
    for name in PLUGIN_METRICS:
        assert name in summary and doc[name] == summary[name], name
    code, out, err = cli("metrics", str(rec), "--json")
    assert code == 0, err
    again = json.loads(out)
    assert {n: again[n] for n in PLUGIN_METRICS} == {n: summary[n] for n in PLUGIN_METRICS}
    assert again["steps"] == summary["steps"] and again["collisions"] == summary["collisions"]
    # a metric parameter changes the recomputed number, and the record of it
    code, out, _ = cli("metrics", str(rec), "--json", "--set", "metrics.efficiency.reference_speed=0.4")
    changed = json.loads(out)
    assert changed["optimal_time"] == pytest.approx(2 * summary["optimal_time"])
    assert changed["metric_params"]["efficiency"]["reference_speed"] == 0.4
    # the simulate table shows the chosen metrics only; an unknown name is refused with the names
    code, out, _ = cli("simulate", SCENARIO, "--metrics", "jerk_max,ttc_min,collisions.dynamic")
    assert code == 0 and "jerk_max (m/s^3)" in out and "ttc_min (s)" in out and "collisions.dynamic" in out
    assert "path length" not in out
    code, out, err = cli("simulate", SCENARIO, "--metrics", "jerk_mx")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "did you mean 'jerk_max'" in err and "time_in_danger" in err
    code, _, err = cli("simulate", SCENARIO, "--set", "metrics.safety.d_saf=0.3")
    assert code == 2 and "metrics.safety.d_saf: unknown parameter; did you mean 'd_safe'?" in err


def test_a_record_written_before_the_metrics_gains_them(cli):
    doc = json.loads(OLD.read_text())
    assert "jerk_max" not in doc and "metrics" not in doc["config"]  # as eadfa 0.1.0 wrote it
    code, out, err = cli("metrics", str(OLD), "--json")
    assert code == 0, err
    m = json.loads(out)
    assert set(PLUGIN_METRICS) <= set(m) and m["version"] == "0.1.0"
    steps = doc["steps"]
    dt = doc["config"]["local_planner"]["dt"]
    # figures checked from the record's columns alone
    v, gaps = np.array(steps["v"]), np.array(steps["gap_dynamic"], dtype=float)
    assert m["stalled_time"] == pytest.approx(dt * np.count_nonzero(np.abs(v) < 0.05))
    assert m["time_in_danger"] == pytest.approx(dt * np.count_nonzero(gaps < 0.75))
    assert m["clearance_dynamic_min"] == pytest.approx(np.nanmin(gaps))
    assert doc["collisions"]["dynamic"] == 1 and m["ttc_min"] == 0.0  # it touched the square
    assert m["spl"] == pytest.approx(doc["global_length"] / doc["length"])
    code, out, _ = cli("metrics", str(OLD), "--metrics", "spl,length,steps")
    assert code == 0 and "spl" in out and "242" in out


def test_a_record_lacking_a_column_is_refused_naming_it(cli, tmp_path):
    doc = json.loads(OLD.read_text())
    del doc["steps"]["w"]
    bad = tmp_path / "no-w.json"
    bad.write_text(json.dumps(doc))
    code, out, err = cli("metrics", str(bad))
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"{bad}: the record lacks steps.w, which the 'smoothness' metrics need" in err
    code, out, err = cli("metrics", str(bad), "--metrics", "spl,ttc_min", "--json")
    assert code == 0, err
    assert set(json.loads(out)) >= {"spl", "ttc_min"}
    del doc["config"]["goal"]
    bad.write_text(json.dumps(doc))
    code, _, err = cli("metrics", str(bad), "--metrics", "distance_to_goal")
    assert code == 2 and "lacks config.goal" in err
    code, _, err = cli("metrics", str(tmp_path / "none.json"))
    assert code == 2 and "no such run record" in err
    code, _, err = cli("metrics", str(OLD), "--set", "local_planner.dt=0.2")
    assert code == 2 and "only metrics.PLUGIN.KEY" in err


def test_list_names_every_metric_with_unit_definition_and_reference(cli):
    code, out, _ = cli("metrics", "--list", "--json")
    rows = json.loads(out)["metrics"]
    assert [r["name"] for r in rows] == list(catalogue())
    for r in rows:
        assert r["definition"] and r["reference"], r
    by = {r["name"]: r for r in rows}
    assert by["jerk_max"]["unit"] == "m/s^3" and by["ttc_min"]["plugin"] == "safety"


def test_sweeps_aggregate_every_metric_and_choose_columns(cli, tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text(f'name = "s"\nscenarios = ["{SCENARIO}"]\nplanners = ["ea-dfa"]\nruns = 2\n'
                     '[base]\n"sim.jitter" = true\n"metrics.safety.d_safe" = 0.5\n')
    out_dir = tmp_path / "o"
    code, out, err = cli("sweep", str(sweep), "--out", str(out_dir), "--jobs", "1", "--quiet", "--format",
                         "markdown", "--metrics", "jerk_mean,time_in_danger,collisions.dynamic")
    assert code == 0, err
    head = out.splitlines()[0]
    assert head == ("| scenario | planner | n | success rate | clean success rate | jerk mean mean | jerk mean ci95 "
                    "| time in danger mean | time in danger ci95 | contacts dynamic mean | contacts dynamic ci95 |")
    runs = [json.loads(x) for x in (out_dir / "runs.jsonl").read_text().splitlines()]
    assert [r["metric_params"]["safety"]["d_safe"] for r in runs] == [0.5, 0.5]  # the sweep's base key
    (row,) = json.loads((out_dir / "cells.json").read_text())["cells"]
    for name in ("jerk_mean", "ttc_min", "spl"):
        s = summarise([r[name] for r in runs])
        assert (row[f"{name}_mean"], row[f"{name}_std"], row[f"{name}_ci95"]) == (s.mean, s.std, s.ci95)
    code, _, err = cli("sweep", str(sweep), "--out", str(out_dir), "--metrics", "compute_s")
    assert code == 2 and "metric 'compute_s' is not aggregated by sweeps" in err  # a wall time
    code, out, err = cli("report", str(out_dir), "--metrics", "ttc_min,spl")
    assert code == 0, err
    text = (out_dir / "report.md").read_text()
    table = text[text.index("## Metrics"):]
    assert "| scenario | planner | runs | ttc_min s | spl |" in table
    spl = summarise([r["spl"] for r in runs])
    assert f"{spl.mean:.3f} ± {spl.ci95:.3f}" in table


def test_the_compare_report_has_a_smoothness_and_safety_table(tmp_path):
    from synthetic import write_sweep as _synthetic

    from eadfa_cli.report import write_report
    from eadfa_cli.sweep import SweepConfig

    sw = SweepConfig.model_validate({"name": "compare", "scenarios": ["paper-20x20-s1"],
                                     "planners": ["dwa", "ea-dfa"], "runs": 2})

    def runs(c, seed):
        jerk = {"dwa": [2.0, 4.0], "ea-dfa": [1.0, 1.0]}[c.planner][seed]
        return {"jerk_mean": jerk, "curvature_mean": 0.25, "time_in_danger": 3.0 + seed, "ttc_min": 10.0,
                "near_misses": 1, "clearance_dynamic_min": None}

    _synthetic(tmp_path, sw, runs)
    text = write_report(tmp_path).read_text()
    head = ("| planner | runs | jerk_mean m/s^3 | curvature_mean 1/m | time_in_danger s | ttc_min s | near_misses "
            "| clearance_dynamic_min m |")
    assert head in text
    # dwa: jerk 2, 4 -> 3.00 ± t975(1) * sqrt(2) / sqrt(2) = 12.71; danger 3, 4 -> 3.50 ± 6.35
    assert "| dwa | 2 | 3.00 ± 12.71 | 0.250 ± 0.000 | 3.50 ± 6.35 | 10.0 ± 0.0 | 1.00 ± 0.00 | — |" in text
    assert "| ea-dfa | 2 | 1.00 ± 0.00 |" in text
    # old runs without the plugin metrics: the per-plugin tables say so instead of printing dashes
    _synthetic(tmp_path / "old", sw, lambda c, seed: {})
    text = write_report(tmp_path / "old").read_text()
    assert "No run of this sweep recorded the smoothness metrics" in text


def _register(name, cls):
    registry.discover()
    registry.register("metric", name)(cls)


def test_the_plugin_contract_is_enforced():
    from eadfa_cli.metrics import RunData

    class Taken(Metric):
        outputs = (MetricInfo("spl", "", "again"),)
        def compute(self, run):
            return {"spl": 1.0}

    class Reserved(Metric):
        outputs = (MetricInfo("seed", "", "a key of every run"),)

    class BadName(Metric):
        outputs = (MetricInfo("Jerk-Max", "", "not an identifier"),)

    class Liar(Metric):
        outputs = (MetricInfo("liar_value", "", "returns another key"),)
        def compute(self, run):
            return {"other": 1.0}

    class Infinite(Metric):
        outputs = (MetricInfo("inf_value", "", "returns inf and a numpy int"),
                   MetricInfo("count_value", "count", ""))
        def compute(self, run):
            return {"inf_value": float("inf"), "count_value": np.int64(3)}

    for name, cls, match in (("t-taken", Taken, "'spl' is already computed by metric plugin 'efficiency'"),
                             ("t-reserved", Reserved, "'seed' is already a key of every run"),
                             ("t-bad", BadName, "not a lower-case identifier")):
        _register(name, cls)
        try:
            with pytest.raises(PluginError, match=match):
                catalogue()
        finally:
            registry.unregister("metric", name)
    class Broken(Metric):
        outputs = (MetricInfo("broken_value", "", "divides by zero"),)
        def compute(self, run):
            return {"broken_value": 1 / 0}

    run = RunData(outcome="reached")
    for name, cls in (("t-liar", Liar), ("t-inf", Infinite), ("t-broken", Broken)):
        _register(name, cls)
    try:
        with pytest.raises(PluginError, match="'t-liar' returned"):
            compute_metrics(run, names=["liar_value"])
        with pytest.raises(PluginError, match="'t-broken' failed: ZeroDivisionError: division by zero"):
            compute_metrics(run, names=["broken_value"])
        values, _ = compute_metrics(run, names=["inf_value"])
        assert values == {"inf_value": None, "count_value": 3} and type(values["count_value"]) is int
    finally:
        for name in ("t-liar", "t-inf", "t-broken"):
            registry.unregister("metric", name)
