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
