"""`eadfa sweep`: cells, streaming, SIGKILL + resume, aggregation, formats, Dask."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import time

import pytest
from conftest import eadfa_cmd

from eadfa_cli.sweep import SweepConfig, aggregate, cells, read_done, run_specs, run_sweep

SMALL = """
name = "small"
scenarios = ["paper-20x20-s2"]
planners = ["ea-dfa", "dwa"]
runs = 3
seed = 5
[base]
"sim.jitter" = true
"sim.max_time" = 20.0
[grid]
"local_planner.k_sat" = [1.0, 2.0]
"""


def _sweep(tmp_path, text=SMALL, name="small.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_cells_are_the_product_and_seeds_are_recorded():
    import tomllib

    sw = SweepConfig.model_validate(tomllib.loads(SMALL))
    cs = cells(sw)
    assert len(cs) == 4 and len({c.cell_id for c in cs}) == 4
    specs = run_specs(sw)
    assert len(specs) == 12 and sorted({s.seed for s in specs}) == [5, 6, 7]
    assert any('local_planner.k_sat=1.0' in s.overrides for s in specs)


def test_runs_stream_and_aggregate(tmp_path):
    import tomllib

    sw = SweepConfig.model_validate(tomllib.loads(SMALL))
    recs = run_sweep(sw, tmp_path / "out", jobs=1, resume=False)
    lines = (tmp_path / "out" / "runs.jsonl").read_text().splitlines()
    assert len(lines) == 12 and all(json.loads(ln)["seed"] in (5, 6, 7) for ln in lines)
    rows = aggregate(recs, sw)
    assert len(rows) == 4 and all(r["n"] == 3 for r in rows)
    for r in rows:
        assert 0.0 <= r["clean_success_rate"] <= r["success_rate"] <= 1.0
        # a run that did not reach never counts as collision-free
    # the same seeds give the same numbers
    again = run_sweep(sw, tmp_path / "again", jobs=2, resume=False)
    key = lambda r: r["run_id"]  # noqa: E731
    for a, b in zip(sorted(recs, key=key), sorted(again, key=key)):
        assert a["length"] == b["length"] and a["outcome"] == b["outcome"]


def test_sigkill_then_resume_loses_and_duplicates_nothing(tmp_path):
    sweep_file = _sweep(tmp_path, SMALL.replace("runs = 3", "runs = 6").replace('"sim.max_time" = 20.0',
                                                                               '"sim.max_time" = 40.0'))
    out = tmp_path / "out"
    # its own process group: SIGKILL takes the sweep and its worker processes down at once
    proc = subprocess.Popen([*eadfa_cmd(), "sweep", str(sweep_file), "--out", str(out), "--jobs", "2", "--quiet",
                             "--format", "json"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    runs = out / "runs.jsonl"
    deadline = time.time() + 120
    while time.time() < deadline and (not runs.exists() or len(runs.read_bytes().splitlines()) < 3):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    partial = read_done(runs)
    assert 3 <= len(partial) < 24, "the kill should land mid-sweep"
    res = subprocess.run([*eadfa_cmd(), "sweep", str(sweep_file), "--out", str(out), "--jobs", "2", "--quiet",
                          "--resume", "--format", "json"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    ids = [json.loads(ln)["run_id"] for ln in runs.read_text().splitlines()]
    assert len(ids) == 24 and len(set(ids)) == 24  # every run exactly once
    doc = json.loads(res.stdout)
    assert [c["n"] for c in doc["cells"]] == [6, 6, 6, 6]


def test_formats_and_bad_sweeps(cli, tmp_path):
    sw = _sweep(tmp_path, SMALL.replace("runs = 3", "runs = 1"))
    code, out, err = cli("sweep", str(sw), "--out", str(tmp_path / "o"), "--jobs", "1", "--quiet", "--format", "csv")
    assert code == 0, err
    assert out.splitlines()[0].startswith("scenario,planner,local_planner.k_sat,n,")
    assert len(out.strip().splitlines()) == 5
    code, out, _ = cli("sweep", str(sw), "--out", str(tmp_path / "o"), "--resume", "--quiet", "--format", "markdown")
    assert code == 0 and out.startswith("| scenario | planner |")
    bad = _sweep(tmp_path, SMALL.replace('"local_planner.k_sat" = [1.0, 2.0]', '"local_planner.k_sat" = []'),
                 name="bad.toml")
    code, _, err = cli("sweep", str(bad), "--out", str(tmp_path / "b"))
    assert code == 2 and "non-empty list" in err
    code, _, err = cli("sweep", "table5-strategie")
    assert code == 2 and "did you mean 'table5-strategies'" in err
    code, _, err = cli("sweep", str(sw), "--out", str(tmp_path / "o"), "--quiet")
    assert code == 2 and "--resume" in err


def test_bundled_sweeps_load():
    from eadfa_cli.sweep import bundled_sweeps, load_sweep

    names = set(bundled_sweeps())
    assert {"table4-saturation", "table5-strategies", "compare", "ablation"} <= names
    for n in names:
        assert run_specs(load_sweep(n))


def test_dask_gives_the_same_numbers_as_local(tmp_path):
    distributed = pytest.importorskip("distributed", reason="the optional [dask] extra is not installed")
    import tomllib

    sw = SweepConfig.model_validate(tomllib.loads(SMALL.replace("runs = 3", "runs = 2")))
    local = aggregate(run_sweep(sw, tmp_path / "local", jobs=1, resume=False), sw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as lc:
        with distributed.Client(lc) as client:
            remote = aggregate(run_sweep(sw, tmp_path / "dask", jobs=1, resume=False, dask=client), sw)
    drop = ("step_ms_mean", "step_ms_std", "step_ms_ci95")
    strip = [{k: v for k, v in r.items() if k not in drop} for r in local]
    assert strip == [{k: v for k, v in r.items() if k not in drop} for r in remote]



def test_aggregate_of_literal_records():
    sw = SweepConfig.model_validate({"name": "lit", "scenarios": ["paper-20x20-s2"], "planners": ["ea-dfa"],
                                     "runs": 4, "grid": {"local_planner.k_sat": [1.0, 2.0]}})
    one, two = cells(sw)

    def rec(cell, seed, outcome, static, dynamic, length):
        return {"run_id": f"{cell.cell_id}-{seed}", "cell_id": cell.cell_id, **cell.key, "seed": seed,
                "error": None, "outcome": outcome, "reached": outcome == "reached", "length": length,
                "collisions": {"static": static, "dynamic": dynamic}}

    records = [rec(one, 0, "reached", 0, 0, 10.0), rec(one, 1, "reached", 1, 0, 12.0),
               rec(one, 2, "timeout", 0, 0, 14.0), rec(one, 3, "reached", 0, 0, 16.0),
               {"run_id": f"{two.cell_id}-0", "cell_id": two.cell_id, **two.key, "seed": 0, "error": "boom",
                "outcome": "error", "reached": False},
               {"run_id": "elsewhere-0", "cell_id": "elsewhere", "seed": 0, "reached": True}]  # no cell of sw
    first, second = aggregate(records, sw)
    # 3 of 4 reached; 2 of those with 0 contacts (the timeout has none, but a failure is never clean)
    assert (first["n"], first["success_rate"], first["clean_success_rate"], first["errors"]) == (4, 0.75, 0.5, 0)
    assert first["outcomes"] == {"reached": 3, "timeout": 1}
    # lengths 10, 12, 14, 16: mean 13, s = sqrt(20 / 3), CI = t975(3) * s / 2 (all runs, reached or not)
    assert first["length_mean"] == 13.0 and math.isclose(first["length_std"], math.sqrt(20 / 3))
    assert math.isclose(first["length_ci95"], 3.1824463052837078 * math.sqrt(20 / 3) / 2)
    assert first["contacts_static_mean"] == 0.25 and first["contacts_dynamic_mean"] == 0.0
    assert first["travel_time_mean"] is None and first["travel_time_ci95"] is None  # no run recorded one
    # an errored run counts in n and in the rates, never in the metrics
    assert (second["n"], second["success_rate"], second["clean_success_rate"], second["errors"]) == (1, 0.0, 0.0, 1)
    assert second["length_mean"] is None and second["outcomes"] == {"error": 1}


def test_scenario_files_are_read_beside_the_sweep_file(tmp_path, monkeypatch):
    from eadfa_cli.sweep import execute, load_sweep

    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "tiny.toml").write_text('name = "tiny"\nstart = [1.5, 1.5]\ngoal = [3.5, 1.5]\n'
                                      '[map]\nfile = "tiny.txt"\n[sim]\nmax_time = 30.0\n')
    (folder / "tiny.txt").write_text("#####\n#...#\n#...#\n#####\n")
    (folder / "s.toml").write_text('scenarios = ["tiny.toml", "paper-20x20-s1"]\nplanners = ["ea-dfa"]\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    sw = load_sweep(str(folder / "s.toml"))
    specs = run_specs(sw)
    # the cell keeps the name as written (stable cell ids wherever the sweep runs from)
    assert [s.cell.scenario for s in specs] == ["tiny.toml", "paper-20x20-s1"]
    assert specs[0].source == str(folder / "tiny.toml") and specs[1].source == "paper-20x20-s1"
    rec = execute(specs[0])
    assert rec["error"] is None and rec["outcome"] == "reached"


def test_a_sweep_run_and_simulate_with_its_seed_share_a_config_hash():
    import tomllib

    from eadfa_cli.config import config_hash
    from eadfa_cli.loading import load_scenario
    from eadfa_cli.sweep import execute

    sw = SweepConfig.model_validate(tomllib.loads(SMALL))
    spec = run_specs(sw)[1]  # seed 6
    rec = execute(spec)
    # what `eadfa simulate paper-20x20-s2 --seed 6 --set ...` resolves to
    scn, _ = load_scenario("paper-20x20-s2", [*spec.overrides, f"sim.seed={spec.seed}"])
    assert rec["seed"] == 6 and rec["config_hash"] == config_hash(scn)
    other, _ = load_scenario("paper-20x20-s2", [*spec.overrides, "sim.max_time=21.0"])
    assert config_hash(other) != rec["config_hash"]
