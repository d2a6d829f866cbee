"""EADFA_REQUIRE_DATA: without the external data set its tests skip, and with the flag they fail.

Each case runs the data tests in a pytest subprocess with EADFA_SHARED_DATA pointing at an empty
folder (the data moved: the folder is there, its files are not) or at no folder at all.
"""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest
from conftest import ROOT

DATA_TESTS = ["tests/test_movingai.py", "tests/test_ros_plans.py", "tests/test_maps.py"]
# 1 Moving AI case (the missing *.map.scen pattern), 2 ROS plans, 2 ROS loads; the slow one deselected
N_DATA_TESTS = 5


def run_data_tests(tmp_path, data_dir, require):
    env = {k: v for k, v in os.environ.items() if k != "EADFA_REQUIRE_DATA"}
    env["EADFA_SHARED_DATA"] = str(data_dir)
    if require is not None:
        env["EADFA_REQUIRE_DATA"] = require
    report = tmp_path / "report.xml"
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", "shared_data and not slow",
                        f"--junitxml={report}", *DATA_TESTS], cwd=ROOT, env=env, capture_output=True, text=True,
                       timeout=300)
    suite = ET.parse(report).getroot().find("testsuite")
    counts = {k: int(suite.get(k)) for k in ("tests", "failures", "errors", "skipped")}
    messages = [el.get("message", "") for el in suite.iter() if el.tag in ("failure", "error", "skipped")]
    return r, counts, messages


CASES = {(layout, require) for layout in ("empty-folder", "no-folder") for require in (None, "1")} | {("none", "0")}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Every (layout, flag) case's pytest subprocess, run side by side: {case: (folder, result)}."""
    from concurrent.futures import ThreadPoolExecutor

    folders = {}
    for layout, require in sorted(CASES, key=str):  # made here: tmp_path_factory is not thread-safe
        tmp = tmp_path_factory.mktemp(f"{layout}-flag-{require or 'unset'}")
        if layout == "empty-folder":
            (tmp / "data").mkdir()
        folders[(layout, require)] = tmp

    def one(case):
        tmp = folders[case]
        return case, (tmp / "data", run_data_tests(tmp, tmp / "data", case[1]))

    with ThreadPoolExecutor(max_workers=len(CASES)) as pool:
        return dict(pool.map(one, folders))


@pytest.mark.parametrize("layout", ["empty-folder", "no-folder"])
def test_missing_data_skips_without_the_flag(runs, layout):
    _data, (r, counts, messages) = runs[(layout, None)]
    assert r.returncode == 0, r.stdout + r.stderr
    assert counts == {"tests": N_DATA_TESTS, "failures": 0, "errors": 0, "skipped": N_DATA_TESTS}, r.stdout
    assert all("external test data not found" in m for m in messages), messages


@pytest.mark.parametrize("layout", ["empty-folder", "no-folder"])
def test_missing_data_fails_with_the_flag(runs, layout):
    data, (r, counts, messages) = runs[(layout, "1")]
    assert r.returncode == 1, r.stdout + r.stderr
    # a missing folder fails in the marker's fixture (a setup error), missing files in the test
    assert counts["tests"] == N_DATA_TESTS and counts["skipped"] == 0, r.stdout
    assert counts["failures"] + counts["errors"] == N_DATA_TESTS, r.stdout
    assert len(messages) == N_DATA_TESTS
    for m in messages:
        assert "external test data not found" in m and str(data) in m and "EADFA_REQUIRE_DATA=1 requires it" in m, m


def test_flag_zero_means_off(runs):
    _data, (r, counts, _) = runs[("none", "0")]
    assert r.returncode == 0 and counts["skipped"] == N_DATA_TESTS, r.stdout
