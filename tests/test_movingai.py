"""A* lengths against the optimal lengths of Moving AI scenario files (SPEC §2)."""

from __future__ import annotations

import json

import pytest
from conftest import ROOT, need_shared, needs_shared, shared_files

from eadfa_cli.maps import load_map
from eadfa_cli.movingai import check_scen, read_scen

SHARED_SCENS = shared_files("movingai", "*.map.scen")


def mismatches(map_path, scen_path, limit=None):
    grid = load_map(map_path)
    problems = read_scen(scen_path)[:limit]
    recs = check_scen(grid, problems)
    return [r for r in recs if not r["matched"]], len(recs)


def test_bundled_arena_all_problems_match(cli):
    m = ROOT / "maps" / "external" / "arena.map"
    code, out, err = cli("plan", str(m), "--scen", str(m) + ".scen", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["total"] == 160 and doc["matched"] == 160 and doc["mismatches"] == 0


def test_scen_limit_and_mismatch_exit_code(cli, tmp_path):
    m = ROOT / "maps" / "external" / "arena.map"
    code, out, _ = cli("plan", str(m), "--scen", str(m) + ".scen", "--limit", "5", "--json")
    assert code == 0 and json.loads(out)["total"] == 5
    bad = tmp_path / "bad.scen"
    lines = (ROOT / "maps" / "external" / "arena.map.scen").read_text().splitlines()[:3]
    parts = lines[2].split("\t")
    parts[8] = "999.5"  # a wrong optimal length must be reported, not hidden
    bad.write_text("\n".join([lines[0], lines[1], "\t".join(parts)]) + "\n")
    code, out, _ = cli("plan", str(m), "--scen", str(bad), "--json")
    assert code == 3
    doc = json.loads(out)
    assert doc["mismatches"] == 1 and doc["matched"] == 1


@needs_shared
@pytest.mark.parametrize("scen", SHARED_SCENS, ids=lambda p: p.name)
def test_first_200_problems_of_every_shared_file(scen):
    need_shared(scen)
    need_shared(scen.with_suffix(""))
    bad, total = mismatches(scen.with_suffix(""), scen, limit=200)
    assert total == min(200, len(read_scen(scen)))
    assert bad == []


@pytest.mark.slow
@needs_shared
@pytest.mark.parametrize("scen", SHARED_SCENS, ids=lambda p: p.name)
def test_every_problem_of_every_shared_file(scen):
    need_shared(scen)
    need_shared(scen.with_suffix(""))
    bad, _ = mismatches(scen.with_suffix(""), scen)
    assert bad == []
