"""Tables that fit: the sweep table of ``eadfa sweep table5-strategies --runs 3`` at 100 and at 80
columns shows every grid value whole, each row's values apart, no line wider than the terminal;
an undefined statistic shows n/a. The runs are written by hand (tests/synthetic.py) and the real
command continues them (--resume), so it aggregates and prints without simulating."""

from __future__ import annotations

import json

import pytest
from synthetic import write_sweep

from eadfa_cli.sweep import cells, load_sweep

WEIGHTINGS = ["fixed", "adaptive-1", "adaptive-2", "adaptive-3"]
RHO_MODES = ["trajectory-end", "per-candidate"]


def _speed(cell, seed: int) -> float:
    """A speed per cell and run: 0.3 + 0.01 * (weighting index) + 0.001 * (rho index) + 0.002 * run."""
    w = WEIGHTINGS.index(cell.key["local_planner.weighting"])
    r = RHO_MODES.index(cell.key["local_planner.rho_mode"])
    return 0.3 + 0.01 * w + 0.001 * r + 0.002 * (seed - 100)


@pytest.fixture
def t5(tmp_path):
    sw = load_sweep("table5-strategies").model_copy(update={"runs": 3})
    return write_sweep(tmp_path / "t5", sw, lambda c, seed: {"avg_speed": _speed(c, seed)}), sw


def _table_lines(out: str) -> list[str]:
    return [line for line in out.splitlines() if line.startswith("│")]


@pytest.mark.parametrize("width", [100, 80])
def test_sweep_table_shows_every_grid_value_whole_at_the_terminal_width(cli, monkeypatch, t5, width):
    out_dir, sw = t5
    monkeypatch.setenv("COLUMNS", str(width))
    monkeypatch.setenv("NO_COLOR", "1")
    code, out, err = cli("sweep", "table5-strategies", "--runs", "3", "--out", str(out_dir), "--resume", "-q")
    assert code == 0, err
    lines = out.splitlines()
    assert max(len(line) for line in lines) <= width
    # the constant keys once, in the title; the swept ones whole in every row of every part
    assert "scenario paper-corridor, planner ea-dfa" in out.replace("\n", " ").replace("  ", " ")
    rows = _table_lines(out)
    parts = sum(1 for line in lines if line.startswith("┏"))
    assert len(rows) == 8 * parts
    for i, line in enumerate(rows):
        cell = cells(sw)[i % 8]
        cols = [c.strip() for c in line.strip("│").split("│")]
        assert cols[:2] == [cell.key["local_planner.weighting"], cell.key["local_planner.rho_mode"]]
    # the speeds by hand: 3 runs s, s + 0.002, s + 0.004 -> mean s + 0.002, std 0.002,
    # CI = t(0.975, 2) * 0.002 / sqrt(3) = 4.302653 * 0.002 / 1.7320508 = 0.004968
    first = [c.strip() for c in _speed_row(out, "adaptive-2", "per-candidate")]
    assert "0.323 ± 0.005" in first


def _speed_row(out: str, weighting: str, rho: str) -> list[str]:
    for line in _table_lines(out):
        cols = [c.strip() for c in line.strip("│").split("│")]
        if cols[:2] == [weighting, rho] and any("±" in c for c in cols):
            if any(c.startswith("0.3") for c in cols):
                return cols
    raise AssertionError(f"no row {weighting}, {rho} with the speed")


def test_one_run_has_no_spread_the_table_says_n_a(cli, monkeypatch, t5):
    out_dir, sw = t5
    monkeypatch.setenv("COLUMNS", "100")
    code, out, _ = cli("sweep", "table5-strategies", "--runs", "1", "--out", str(out_dir), "--resume", "-q")
    assert code == 0
    assert f"{_speed(cells(sw)[0], 100):.4g} ± n/a" in out
    code, out, _ = cli("sweep", "table5-strategies", "--runs", "1", "--out", str(out_dir), "--resume", "-q",
                       "--format", "json")
    cell = json.loads(out)["cells"][0]
    assert cell["n"] == 1 and cell["avg_speed_mean"] == pytest.approx(0.3)
    assert cell["avg_speed_std"] is None and cell["avg_speed_ci95"] is None  # undefined, not 0


def test_a_key_wider_than_the_terminal_is_printed_whole():
    import io

    from rich.console import Console

    from eadfa_cli.tablefit import Column, print_fitted

    buf = io.StringIO()
    console = Console(file=buf, width=30, color_system=None)
    long = "a-very-long-scenario-name-of-forty-chars"
    print_fitted(console, "t", [Column("scenario", [long, "short"], key=True, justify="left"),
                                Column("x", ["1.5", "2.5"])])
    assert long in buf.getvalue()  # not cut to the 30 columns: the terminal wraps the line


def test_benchmark_tables_fit_and_keep_their_row_names():
    import io

    from rich.console import Console

    from benchmarks.common import Table

    t = Table("bench", [("command", "command", "s"), ("cache", "numba cache", "s"), ("a", "median ms", "ms"),
                        ("b", "min–max ms", "range_ms"), ("c", "/ python -c pass", "x"), ("d", "n", "d")])
    t.rows = [{"command": f"eadfa plan paper-20x20-s{i}", "cache": cache, "a": 1.2345 * i, "b": (1.0, 2.0 * i),
               "c": 12.5 * i, "d": None} for i in (1, 2) for cache in ("warm", "cold")]
    buf = io.StringIO()
    t.print(Console(file=buf, width=60, color_system=None))
    out = buf.getvalue()
    assert max(len(line) for line in out.splitlines()) <= 60
    lines = _table_lines(out)
    assert sum("eadfa plan paper-20x20-s2" in line for line in lines) >= 4  # in each part's rows
    assert "25×" in out and "n/a" in out  # 12.5 * 2 with its sign; the missing count as n/a
