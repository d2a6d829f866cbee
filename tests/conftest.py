"""Shared fixtures: random maps, the bundled-data locations, and the shared/ data (may be absent)."""

from __future__ import annotations

import os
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

needs_shared = pytest.mark.skipif(not SHARED_DATA.is_dir(),
                                  reason=f"external test data not found at {SHARED_DATA} "
                                         "(only CI and developer machines have ../shared/data)")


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
