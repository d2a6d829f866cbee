"""Signals, pipes, schedulers and concurrent sweeps (issue 15, classes 6 and 7), through the real
console script, on a 5 x 3 m map. A subprocess test costs seconds (the interpreter, the kernels'
cache, the runs): the default suite runs the in-process checks at the end (SIGTERM mid-export, a
closed stdout, malformed scheduler addresses); the subprocess tests, and the loops (SIGKILL 20 times, SIGINT then --resume 50 times), are
``@pytest.mark.slow`` (``pytest -m slow tests/test_signals.py``).

The signal is sent at a moment the test can see, not after a guessed delay: when the temporary
``.NAME.eadfaPID-*.part`` file of an export exists (the export has begun), when runs.jsonl has a
line (the sweep is running).
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import time
from pathlib import Path

import pytest
from bad_input_corpus import OK_TXT, TINY, write_files
from conftest import eadfa_cmd

pytestmark = pytest.mark.skipif(os.name != "posix", reason="POSIX signals")
SWEEP = 'name = "s"\nscenarios = ["tiny.toml"]\nruns = 3\n[grid]\n"local_planner.k_sat" = [1.0, 2.0]\n'


def start(argv, cwd) -> subprocess.Popen:
    env = {**os.environ, "NO_COLOR": "1"}
    env.pop("EADFA_DEBUG", None)
    return subprocess.Popen([*eadfa_cmd(), *argv], cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def wait_for(pred, proc, timeout=120.0) -> bool:
    """Poll until ``pred()`` or the process ends; True when ``pred()`` held first."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        if proc.poll() is not None:
            return pred()
        time.sleep(0.005)
    return False


def parts(folder: Path, name: str) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(f".{name}.eadfa") and ".part" in p.name)


@pytest.fixture
def tiny(tmp_path):
    write_files(tmp_path, {"m.txt": OK_TXT, "tiny.toml": TINY, "s.toml": SWEEP})
    return tmp_path


@pytest.mark.slow
def test_sigterm_during_a_gif_export_removes_its_part(tiny):
    proc = start(["simulate", "tiny.toml", "--gif", "run.gif", "--stride", "1", "-q"], tiny)
    assert wait_for(lambda: parts(tiny, "run.gif"), proc), "the export never began"
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 143 and err.splitlines() == ["eadfa: error: terminated"], err
    assert sorted(p.name for p in tiny.iterdir()) == ["m.txt", "s.toml", "tiny.toml"]


@pytest.mark.slow
def test_sigkill_leaves_only_a_part_which_the_next_run_removes(tiny):
    proc = start(["simulate", "tiny.toml", "--gif", "run.gif", "--stride", "1", "-q"], tiny)
    assert wait_for(lambda: parts(tiny, "run.gif"), proc), "the export never began"
    proc.kill()
    proc.communicate(timeout=60)
    stale = parts(tiny, "run.gif")
    assert len(stale) == 1 and not (tiny / "run.gif").exists()  # never a partial file under the name
    r = subprocess.run([*eadfa_cmd(), "plan", "tiny.toml", "-q", "--plot", "run.png"], cwd=tiny, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tiny.iterdir()) == ["m.txt", "run.png", "s.toml", "tiny.toml"]


def _sigint_then_resume(folder: Path, out: str, delay: float | None) -> tuple[int, list[str], list[str]]:
    """A 6-run sweep on 2 workers, Ctrl-C when runs.jsonl has a line (or after ``delay`` s), then
    ``--resume``: (exit code, stderr lines of the interrupted sweep, run ids in runs.jsonl)."""
    runs = folder / out / "runs.jsonl"
    proc = start(["sweep", "s.toml", "--out", out, "--jobs", "2", "-q"], folder)
    if delay is None:
        wait_for(lambda: runs.exists() and runs.read_text().count("\n") >= 1, proc)
    else:
        time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the sweep hung after Ctrl-C")
    r = subprocess.run([*eadfa_cmd(), "sweep", "s.toml", "--out", out, "--jobs", "2", "-q", "--resume"], cwd=folder,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return proc.returncode, err.splitlines(), [json.loads(x)["run_id"] for x in runs.read_text().splitlines()]


def _check_interrupted(code, err):
    assert (code, err) in ((130, ["eadfa: error: interrupted"]), (0, [])), (code, err)


@pytest.mark.slow
def test_sigint_mid_sweep_is_one_line_and_resume_completes_every_run_once(tiny):
    code, err, ids = _sigint_then_resume(tiny, "o", None)
    _check_interrupted(code, err)
    assert len(ids) == len(set(ids)) == 6


@pytest.mark.slow
def test_sigint_at_random_moments_then_resume_50_times(tiny):
    rng = random.Random(15)
    for i in range(50):
        code, err, ids = _sigint_then_resume(tiny, f"o{i}", rng.uniform(0.1, 4.0))
        _check_interrupted(code, err)
        assert len(ids) == len(set(ids)) == 6, i


@pytest.mark.slow
def test_sigkill_at_random_moments_20_times_never_leaves_a_partial_target(tiny):
    rng = random.Random(20)
    for i in range(20):
        proc = start(["simulate", "tiny.toml", "-q", "--out", f"r{i}.json", "--gif", f"r{i}.gif", "--stride", "1"],
                     tiny)
        time.sleep(rng.uniform(0.2, 8.0))
        proc.kill()
        proc.communicate(timeout=60)
        if (tiny / f"r{i}.json").exists():
            assert json.loads((tiny / f"r{i}.json").read_text())["format"] == "eadfa-run/1"
        if (tiny / f"r{i}.gif").exists():
            data = (tiny / f"r{i}.gif").read_bytes()
            assert data[:6] == b"GIF89a" and data.endswith(b";")


@pytest.mark.slow
def test_two_concurrent_resumes_never_run_a_run_twice(tiny):
    first = subprocess.run([*eadfa_cmd(), "sweep", "s.toml", "--out", "o", "--jobs", "1", "-q", "--runs", "1"],
                           cwd=tiny, capture_output=True, text=True, timeout=300)
    assert first.returncode == 0, first.stderr
    procs = [start(["sweep", "s.toml", "--out", "o", "--jobs", "1", "-q", "--resume"], tiny) for _ in range(2)]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in procs]
    ids = [json.loads(x)["run_id"] for x in (tiny / "o" / "runs.jsonl").read_text().splitlines()]
    assert len(ids) == len(set(ids)) == 6
    codes = sorted(c for c, _ in results)
    # the second either found the folder locked (exit 2 naming the holder) or, started after the
    # first had finished, found nothing left to run
    assert codes in ([0, 0], [0, 2]), results
    for code, err in results:
        if code == 2:
            assert err.splitlines()[-1].startswith("eadfa: error: o: another sweep is writing to this folder (pid ")


@pytest.mark.slow
def test_a_closed_pipe_is_quiet_and_the_files_are_written(tiny):
    for argv in (["simulate", "tiny.toml", "--json"], ["simulate", "tiny.toml"],
                 ["sweep", "s.toml", "--out", "o", "--jobs", "1", "--format", "csv", "-q", "--runs", "1"]):
        proc = subprocess.Popen([*eadfa_cmd(), *argv], cwd=tiny, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        proc.stdout.read(10)
        proc.stdout.close()  # like `| head -c 10`
        err = proc.stderr.read().decode()
        assert proc.wait(timeout=120) == 0, err
        assert "Traceback" not in err and "Exception ignored" not in err and "error" not in err, err
    assert (tiny / "o" / "cells.json").is_file()


@pytest.mark.slow
def test_an_unreachable_scheduler_is_exit_2_and_leaves_nothing(tiny):
    pytest.importorskip("distributed", reason="the optional [dask] extra is not installed")
    t0 = time.monotonic()
    r = subprocess.run([*eadfa_cmd(), "sweep", "s.toml", "--out", "o", "--dask", "tcp://127.0.0.1:9",
                        "--dask-timeout", "0.5"], cwd=tiny, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.splitlines() == ["eadfa: error: --dask: cannot reach the scheduler tcp://127.0.0.1:9 within "
                                     "0.5 s (Timed out trying to connect to tcp://127.0.0.1:9 after 0.5 s)"]
    assert not (tiny / "o").exists() and time.monotonic() - t0 < 60


# ---------------------------------------------------------------------------------------------
# in this process: a closed stdout, a malformed scheduler address


class _ClosedPipe:
    """A stdout whose reader has gone: every write raises BrokenPipeError."""

    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self):
        pass

    def isatty(self):
        return False


def test_a_closed_stdout_exits_0_quietly_after_writing_its_files(tiny, monkeypatch, capsys):
    from eadfa_cli.cli import main

    monkeypatch.chdir(tiny)
    monkeypatch.setattr("sys.stdout", _ClosedPipe())
    with pytest.raises(SystemExit) as exc:
        main(["sweep", "s.toml", "--out", "o", "--jobs", "1", "--runs", "1", "-q", "--format", "csv"])
    assert exc.value.code == 0
    assert capsys.readouterr().err == ""
    assert (tiny / "o" / "cells.json").is_file()  # written before stdout


@pytest.mark.parametrize("address, message", [
    ("tcp://127.0.0.1:99999", "port '99999' of 'tcp://127.0.0.1:99999' is not a port number 1..65535"),
    ("tcp://host:abc", "port 'abc' of 'tcp://host:abc' is not a port number 1..65535"),
    ("tcp://host:0", "port '0' of 'tcp://host:0' is not a port number 1..65535"),
    ("ftp://host:8786", "not a scheduler address: 'ftp://host:8786' (expected tcp://HOST:PORT)"),
    ("tcp://", "not a scheduler address: 'tcp://' (expected tcp://HOST:PORT)"),
    ("tcp://a b:1", "not a scheduler address: 'tcp://a b:1' (expected tcp://HOST:PORT)"),
])
def test_a_malformed_scheduler_address_is_refused_before_anything(tiny, address, message):
    from bad_input_corpus import run_inprocess

    r = run_inprocess(["sweep", "s.toml", "--out", "o", "--dask", address], tiny)
    assert r.returncode == 2 and r.stderr.splitlines() == [f"eadfa: error: --dask: {message}"]
    assert not (tiny / "o").exists()


def test_sigterm_in_the_middle_of_an_export_removes_its_part(tiny):
    """SIGTERM (sent by a thread of this process the moment the export's part file exists) is
    one line, exit 143, and the part is gone."""
    import threading

    from bad_input_corpus import run_inprocess

    stop = threading.Event()

    def killer():
        while not stop.is_set():
            if parts(tiny, "run.gif"):
                os.kill(os.getpid(), signal.SIGTERM)
                return
            time.sleep(0.002)

    t = threading.Thread(target=killer, daemon=True)
    t.start()
    try:
        r = run_inprocess(["simulate", "tiny.toml", "--gif", "run.gif", "--stride", "1", "-q"], tiny)
    finally:
        stop.set()
        t.join(5)
    assert r.returncode == 143 and r.stderr.splitlines() == ["eadfa: error: terminated"], r.stderr
    assert sorted(p.name for p in tiny.iterdir()) == ["m.txt", "s.toml", "tiny.toml"]
