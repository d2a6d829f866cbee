"""The layers point one way: only ``eadfa_cli/cli.py`` and ``eadfa_cli/commands/`` import the
command layer; the core, the plugins and the benchmarks reach the same functions in the core."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# source folder -> the package it is installed as
PACKAGES = {"eadfa_cli": "eadfa_cli", "plugins": "eadfa_plugins", "benchmarks": "benchmarks"}


def imported_modules(path: Path, package: str) -> list[str]:
    """Every module ``path`` imports (relative imports resolved against ``package``), at any depth
    of the file: imports inside functions count too."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1])
                mod = f"{base}.{node.module}" if node.module else base
            else:
                mod = node.module or ""
            # "from . import commands" imports a module named like the alias
            found += [mod] + [f"{mod}.{alias.name}" for alias in node.names]
    return found


def core_files():
    for folder, pkg in PACKAGES.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder)
            if folder == "eadfa_cli" and (rel.parts[0] == "commands" or rel == Path("cli.py")):
                continue
            if "_peers" in rel.parts:
                continue
            sub = ".".join(rel.parts[:-1])
            yield path, f"{pkg}.{sub}" if sub else pkg


def is_command_layer(mod: str) -> bool:
    return mod in ("eadfa_cli.commands", "eadfa_cli.cli") or mod.startswith("eadfa_cli.commands.")


def test_imported_modules_resolves_relative_imports():
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "x.py"
        f.write_text("from ..commands import plan\nfrom .world import load_world\n"
                     "def f():\n    from .. import cli\n")
        mods = imported_modules(f, "eadfa_cli.render")
    assert "eadfa_cli.commands.plan" in mods and "eadfa_cli.render.world" in mods and "eadfa_cli.cli" in mods


def test_nothing_outside_the_command_layer_imports_it():
    files = list(core_files())
    assert len(files) > 30  # the walk found the core, the plugins and the benchmarks
    offenders = [f"{path.relative_to(ROOT)}: {mod}" for path, pkg in files
                 for mod in imported_modules(path, pkg) if is_command_layer(mod)]
    assert offenders == []
