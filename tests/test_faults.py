"""Interrupted commands leave no partial output (issue: robustness, faults)."""

from __future__ import annotations

import os
import signal
import subprocess
import time

import pytest
from conftest import eadfa_cmd


@pytest.fixture(scope="module")
def warm_run_s(tmp_path_factory):
    """Seconds of a ``simulate paper-30x30-s2`` run that also compiles and caches every kernel a
    fresh clone lacks (then the wait is longer, which is safe), so that a signal sent later lands
    in the GIF export, which is what these tests are about."""
    t0 = time.monotonic()
    subprocess.run([*eadfa_cmd(), "simulate", "paper-30x30-s2", "--json"], cwd=tmp_path_factory.mktemp("warm"),
                   capture_output=True, check=False, timeout=300)
    return time.monotonic() - t0


def _start_long_gif(tmp_path, warm_run_s):
    # stride 1 on the longest bundled run: drawing its frames takes far longer than the run itself,
    # so waiting a little longer than the warm run (start-up and simulation) lands in the export
    # even on a loaded machine
    proc = subprocess.Popen([*eadfa_cmd(), "simulate", "paper-30x30-s2", "--gif", str(tmp_path / "run.gif"),
                             "--stride", "1", "--plot", str(tmp_path / "run.png"), "--json"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(max(3.0, 1.5 * warm_run_s))
    assert proc.poll() is None, "the export finished before it could be interrupted"
    return proc


@pytest.mark.skipif(os.name != "posix", reason="POSIX signals")
def test_ctrl_c_during_gif_export_leaves_nothing(tmp_path, warm_run_s):
    proc = _start_long_gif(tmp_path, warm_run_s)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "eadfa: error: interrupted" and "Traceback" not in err
    assert out == ""
    # the plot is written after the GIF frames are drawn... or before: either way never half a file
    leftovers = sorted(p.name for p in tmp_path.iterdir())
    assert "run.gif" not in leftovers and not any(n.endswith(".part.gif") for n in leftovers)
    for name in leftovers:
        assert name == "run.png" and (tmp_path / name).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.skipif(os.name != "posix", reason="POSIX signals")
def test_sigkill_during_gif_export_never_leaves_a_partial_target(tmp_path, warm_run_s):
    proc = _start_long_gif(tmp_path, warm_run_s)
    proc.kill()
    proc.communicate(timeout=60)
    assert not (tmp_path / "run.gif").exists()


DROPPED_CTRL_C = """
import os, signal, sys
from eadfa_cli import cli, io


class Dropper:
    def __del__(self):  # SIGINT's KeyboardInterrupt is raised in here: "Exception ignored", lost
        os.kill(os.getpid(), signal.SIGINT)


_check = io.check_output_path


def check_output_path(*args, **kwargs):  # io.atomic_path calls it before the file is written
    Dropper()
    return _check(*args, **kwargs)


io.check_output_path = check_output_path
cli.main(["plan", "paper-20x20-s1", "--plot", sys.argv[1]])
"""


@pytest.mark.skipif(os.name != "posix", reason="POSIX signals")
def test_a_ctrl_c_that_python_drops_still_stops_the_command_and_commits_nothing(tmp_path):
    """Python prints a KeyboardInterrupt raised in a finaliser or a weak-reference callback as
    "Exception ignored" and goes on (matplotlib's, during a GIF export, lost a Ctrl-C so): the
    command must still end as interrupted, and the file it was writing must not appear."""
    import sys

    r = subprocess.run([sys.executable, "-c", DROPPED_CTRL_C, str(tmp_path / "plan.png")], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert "Exception ignored" in r.stderr and "KeyboardInterrupt" in r.stderr  # it was dropped
    assert r.returncode == 130, r.stderr
    assert r.stderr.strip().splitlines()[-1] == "eadfa: error: interrupted"
    assert sorted(p.name for p in tmp_path.iterdir()) == []
