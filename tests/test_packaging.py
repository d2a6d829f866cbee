"""A wheel holds every package of the source tree (an editable install hides a missing one)."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_package_directory_is_listed_in_pyproject():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    listed = set(cfg["packages"])
    dirs = {"eadfa_cli": ROOT / "eadfa_cli", **{k: ROOT / v for k, v in cfg["package-dir"].items()}}
    found = set()
    for name, where in dirs.items():
        for init in where.rglob("__init__.py"):
            rel = init.parent.relative_to(where).parts
            found.add(".".join((name, *rel)) if rel else name)
    assert found - listed == set(), "packages missing from [tool.setuptools] packages"
