"""Shared fixtures: random maps, the bundled-data locations, and the shared/ data (may be absent)."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

# hypothesis profiles: "ci" by default; `--hypothesis-profile=thorough` for the long run
settings.register_profile("ci", max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("thorough", max_examples=10_000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.load_profile("ci")

ROOT = Path(__file__).resolve().parent.parent
SHARED_DATA = Path(os.environ.get("EADFA_SHARED_DATA", ROOT.parent / "shared" / "data"))
# CI sets EADFA_REQUIRE_DATA=1: a missing or moved data set then fails its tests instead of
# skipping them, so a layout change cannot silently drop every Moving AI and ROS check
REQUIRE_DATA = os.environ.get("EADFA_REQUIRE_DATA", "") not in ("", "0")


def need_shared(path: Path) -> Path:
    """``path`` (inside SHARED_DATA) when it exists; else the test skips, or fails when
    EADFA_REQUIRE_DATA is set."""
    if not path.exists():
        msg = (f"external test data not found: {path} (EADFA_SHARED_DATA={SHARED_DATA}; only CI and "
               "developer machines have it)")
        if REQUIRE_DATA:
            pytest.fail(f"{msg}; EADFA_REQUIRE_DATA={os.environ['EADFA_REQUIRE_DATA']} requires it", pytrace=False)
        pytest.skip(msg)
    return path


def shared_files(folder: str, pattern: str) -> list[Path]:
    """The files matching ``pattern`` in SHARED_DATA/folder, sorted; when there are none, the pattern
    itself as one missing path, so that a test parametrized over them still runs and
    ``need_shared`` skips or fails it (an empty parameter set would skip silently)."""
    found = sorted((SHARED_DATA / folder).glob(pattern)) if (SHARED_DATA / folder).is_dir() else []
    return found or [SHARED_DATA / folder / pattern]


needs_shared = pytest.mark.shared_data  # the data folder itself must exist (autouse fixture below)


@pytest.fixture(autouse=True)
def _shared_data_present(request):
    if request.node.get_closest_marker("shared_data") is not None:
        need_shared(SHARED_DATA)


def eadfa_cmd() -> list[str]:
    """The command that runs this environment's ``eadfa``: the console script beside the running
    interpreter (``shutil.which("eadfa")`` may find another install's, from another checkout),
    else the CLI through the interpreter itself."""
    exe = shutil.which("eadfa", path=str(Path(sys.executable).parent))
    if exe:
        return [exe]
    return [sys.executable, "-c", "from eadfa_cli.cli import main; main()"]


def random_occ(rng: np.random.Generator, rows: int, cols: int, density: float) -> np.ndarray:
    return (rng.random((rows, cols)) < density).astype(np.uint8)


def run_main(argv, capsys):
    """Run the CLI entry point in-process; returns (exit code, stdout, stderr)."""
    from eadfa_cli.cli import main

    with pytest.raises(SystemExit) as exc:
        main(list(argv))
    out, err = capsys.readouterr()
    return exc.value.code, out, err


@pytest.fixture
def cli(capsys):
    return lambda *argv: run_main(argv, capsys)


sys.path.insert(0, str(Path(__file__).resolve().parent))  # tests/reference.py as `reference`
