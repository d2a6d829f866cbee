"""The plugin registry: decorator, duplicates, did-you-mean, and third-party entry points."""

from __future__ import annotations

import os
import subprocess
import textwrap

import pytest
from conftest import eadfa_cmd

from eadfa_cli import registry
from eadfa_cli.errors import PluginError
from eadfa_cli.plugin_api import GlobalOptimizer


def test_builtins_come_from_the_entry_point_group():
    from importlib.metadata import entry_points

    names = {ep.value for ep in entry_points(group=registry.ENTRY_POINT_GROUP)}
    assert "eadfa_plugins.optimisers" in names
    opts = registry.available("optimizer")["optimizer"]
    assert {"redundant-deletion", "relax", "line-of-sight", "none"} <= set(opts)


def test_duplicate_registration_is_refused():
    @registry.register("optimizer", "test-dup")
    class A(GlobalOptimizer):
        pass

    try:
        with pytest.raises(PluginError, match="already registered"):
            @registry.register("optimizer", "test-dup")
            class B(GlobalOptimizer):
                pass
    finally:
        registry.unregister("optimizer", "test-dup")


def test_unknown_name_suggests_close_match():
    with pytest.raises(PluginError, match="did you mean 'relax'"):
        registry.get("optimizer", "relx")


def test_third_party_plugin_via_entry_point(tmp_path):
    """A distribution that is not eadfa registers an optimiser through ``eadfa.plugins``; the
    CLI uses it by name without any edit to eadfa."""
    site = tmp_path / "site"
    (site / "eadfa_reverse_demo").mkdir(parents=True)
    (site / "eadfa_reverse_demo" / "__init__.py").write_text(textwrap.dedent("""
        import numpy as np
        from eadfa_cli.plugin_api import GlobalOptimizer
        from eadfa_cli.registry import register

        @register("optimizer", "keep-ends")
        class KeepEnds(GlobalOptimizer):
            summary = "demo: the straight segment Start-Target when it is clear, else unchanged"
            def optimise(self, points, ctx):
                if ctx.segment_clear(points[0], points[-1]):
                    return np.array([points[0], points[-1]])
                return points.copy()
    """))
    dist = site / "eadfa_reverse_demo-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: eadfa-reverse-demo\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[eadfa.plugins]\ndemo = eadfa_reverse_demo\n")
    grid = tmp_path / "open.txt"
    grid.write_text("\n".join(["." * 8] * 6) + "\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")])}
    cmd = eadfa_cmd()
    listing = subprocess.run([*cmd, "plugins", "--json"], capture_output=True, text=True, env=env)
    assert listing.returncode == 0, listing.stderr
    assert '"keep-ends"' in listing.stdout
    run = subprocess.run([*cmd, "plan", "--map", str(grid), "--start", "0.5,0.5", "--goal", "7.5,5.5",
                          "--optimizers", "keep-ends", "--json"], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    import json

    doc = json.loads(run.stdout)
    assert [s["name"] for s in doc["stages"]] == ["A*", "keep-ends"]
    assert doc["stages"][1]["transition_points"] == 0


METRIC_PLUGIN = """
import math
from pydantic import BaseModel, ConfigDict
from eadfa_cli.plugin_api import Metric, MetricInfo, param
from eadfa_cli.registry import register

class Params(BaseModel):
    model_config = ConfigDict(extra="forbid")
    scale: float = param(1.0, "multiplies the ratio", "")

@register("metric", "straightness")
class Straightness(Metric):
    summary = "demo: start-to-end distance / driven length"
    Params = Params
    requires = ("x", "y", "final_pose")
    outputs = (MetricInfo("straightness", "", "start-to-end distance / driven length", "demo"),)

    def compute(self, run):
        p = run.positions
        ratio = math.hypot(*(p[-1] - p[0])) / run.length if run.length > 0 else None
        return {"straightness": None if ratio is None else self.params.scale * ratio}
"""


def _straightness(doc) -> float:
    import numpy as np

    x, y = np.append(doc["steps"]["x"], doc["final_pose"][0]), np.append(doc["steps"]["y"], doc["final_pose"][1])
    return float(np.hypot(x[-1] - x[0], y[-1] - y[0]) / np.hypot(np.diff(x), np.diff(y)).sum())


def test_third_party_metric_via_entry_point_in_records_sweeps_and_reports(tmp_path):
    """A metric plugin installed by another distribution appears in simulate --json, in the
    recomputed metrics of an old record, in a sweep's aggregates and in its report, with no edit
    to eadfa."""
    import json
    from pathlib import Path

    data = Path(__file__).resolve().parent / "data"
    site = tmp_path / "site"
    (site / "eadfa_straight_demo").mkdir(parents=True)
    (site / "eadfa_straight_demo" / "__init__.py").write_text(METRIC_PLUGIN)
    dist = site / "eadfa_straight_demo-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: eadfa-straight-demo\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[eadfa.plugins]\ndemo = eadfa_straight_demo\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")])}
    cmd = eadfa_cmd()

    def eadfa(*args):
        done = subprocess.run([*cmd, *args], capture_output=True, text=True, env=env)
        assert done.returncode == 0, done.stderr
        return done.stdout

    rec = tmp_path / "run.json"
    summary = json.loads(eadfa("simulate", str(data / "crossing.toml"), "--json", "--out", str(rec),
                               "--set", "metrics.straightness.scale=2"))
    doc = json.loads(rec.read_text())
    assert summary["straightness"] == doc["straightness"] == pytest.approx(2 * _straightness(doc), rel=1e-12)
    assert summary["metric_params"]["straightness"] == {"scale": 2.0}
    old = data / "run-before-metrics.json"
    again = json.loads(eadfa("metrics", str(old), "--metrics", "straightness", "--json"))
    assert again["straightness"] == pytest.approx(_straightness(json.loads(old.read_text())), rel=1e-12)
    sweep = tmp_path / "s.toml"
    sweep.write_text(f'name = "s"\nscenarios = ["{data / "crossing.toml"}"]\nplanners = ["ea-dfa"]\nruns = 1\n')
    out = json.loads(eadfa("sweep", str(sweep), "--out", str(tmp_path / "o"), "--jobs", "1", "--quiet",
                           "--format", "json", "--report"))
    (cell,) = out["cells"]
    run = json.loads((tmp_path / "o" / "runs.jsonl").read_text())
    assert cell["straightness_mean"] == run["straightness"] == pytest.approx(_straightness(doc), rel=1e-12)
    report = (tmp_path / "o" / "report.md").read_text()
    section = report[report.index("### straightness"):]
    assert section.splitlines()[2] == "| scenario | planner | runs | straightness |"
