"""The fusion loop and `eadfa simulate` / `eadfa render`: limits, determinism, records, drawings."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from eadfa_cli.sim import simulate
from eadfa_cli.world import load_world

SCEN = "paper-20x20-s2"


def run(name=SCEN, *sets, seed=None):
    scn, _, grid = load_world(name, list(sets), {})
    return scn, grid, simulate(scn, grid, seed=seed)


@pytest.mark.parametrize("planner,name", [("ea-dfa", SCEN), ("dwa", SCEN), ("ea-dfa+", "paper-30x30-s2")])
def test_velocity_and_acceleration_limits_hold_over_a_whole_run(planner, name):
    scn, _, r = run(name, f'planner="{planner}"')
    v, w = r.steps["v"], r.steps["w"]
    rb, dt = scn.robot, scn.local_planner.dt
    assert len(v) > 50
    assert v.min() >= rb.v_min - 1e-12 and v.max() <= rb.v_max + 1e-12
    assert np.abs(w).max() <= math.radians(rb.w_max_deg) + 1e-12
    dv = np.diff(np.concatenate([[0.0], v]))
    dw = np.diff(np.concatenate([[0.0], w]))
    assert np.abs(dv).max() <= rb.a_v * dt + 1e-9
    assert np.abs(dw).max() <= math.radians(rb.a_w_deg) * dt + 1e-9


def test_same_seed_same_numbers_and_jitter_changes_them():
    base = ("sim.jitter=true",
            'obstacles=[{kind="pingpong", points=[[8.0, 1.5], [8.0, 7.5]], speed=0.2}]')
    _, _, a = run(SCEN, *base, seed=3)
    _, _, b = run(SCEN, *base, seed=3)
    _, _, c = run(SCEN, *base, seed=4)
    for key in ("x", "y", "v", "w"):
        assert np.array_equal(a.steps[key], b.steps[key])
    assert not np.array_equal(a.obstacles, c.obstacles)


def test_json_is_one_object_and_identical_for_the_same_seed(cli):
    def once():
        code, out, err = cli("simulate", SCEN, "--json", "--seed", "2")
        assert code in (0, 3), err
        doc = json.loads(out)
        doc.pop("compute_s")
        doc.pop("step_ms")
        return doc

    a, b = once(), once()
    assert a == b
    for key in ("outcome", "length", "travel_time", "avg_speed", "collisions", "min_gap", "heading_change_deg",
                "steps", "seed", "config_hash", "version"):
        assert key in a
    assert set(a["collisions"]) >= {"static", "dynamic"}


def test_out_record_renders_and_explains_the_recorded_choice(cli, tmp_path):
    rec = tmp_path / "run.json"
    code, _, err = cli("simulate", SCEN, "--planner", "dwa", "--out", str(rec), "--json")
    assert code in (0, 3), err
    doc = json.loads(rec.read_text())
    n = len(doc["steps"]["t"])
    for k in (0, 1, n // 2, n - 1):
        code, out, err = cli("render", str(rec), "--step", str(k), "--json")
        assert code == 0, err
        ex = json.loads(out)
        chosen = ex["candidates"][ex["chosen"]]
        assert chosen["v"] == pytest.approx(ex["recorded_choice"]["v"], abs=1e-12)
        assert math.radians(chosen["w_deg"]) == pytest.approx(ex["recorded_choice"]["w"], abs=1e-12)
        # the chosen candidate has the highest score among the admissible ones
        best = max(c["G"] for c in ex["candidates"] if c["admissible"])
        assert chosen["G"] == pytest.approx(best)
    png = tmp_path / "run.png"
    code, _, err = cli("render", str(rec), "--plot", str(png))
    assert code == 0, err
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_gif_of_a_whole_30x30_s2_run_has_the_expected_frame_count(cli, tmp_path):
    import imageio.v3 as iio

    gif = tmp_path / "run.gif"
    code, out, err = cli("simulate", "paper-30x30-s2", "--gif", str(gif), "--stride", "50", "--json")
    assert code in (0, 3), err
    steps = json.loads(out)["steps"]
    frames = iio.imread(gif, index=None)
    expected = len(range(0, steps, 50)) + (0 if (steps - 1) % 50 == 0 else 1)
    assert frames.shape[0] == expected
    assert list(tmp_path.iterdir()) == [gif]


def test_bad_simulate_inputs(cli):
    code, _, err = cli("simulate", SCEN, "--planner", "ea-dfa++")
    assert code == 2 and "did you mean" in err
    code, _, err = cli("simulate", SCEN, "--set", "robot.v_max=-1")
    assert code == 2 and "robot.v_max" in err
    code, _, err = cli("simulate", SCEN, "--set", "local_planner.dt=0.5", "--set", "local_planner.predict_time=0.5")
    assert code == 2 and "predict_time" in err
    code, _, err = cli("simulate", SCEN, "--set", 'obstacles=[{kind="pingpong", points=[[1,1],[2,2]]}]')
    assert code == 2 and "speed" in err


def test_wall_time_guard_ends_a_run():
    scn, _, r = run(SCEN, "sim.wall_time_limit=0.001")
    assert r.metrics.outcome == "wall_time" and not r.metrics.reached
