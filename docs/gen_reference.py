"""Write the reference pages docs/reference/{cli,config,plugins}.md from the code itself.

    python docs/gen_reference.py            write the pages
    python docs/gen_reference.py --check    exit 1, naming the pages, when a committed page is stale

The CLI page comes from the typer app (``eadfa_cli.cli.app``, as the click command it builds), the
configuration page from the pydantic models (``eadfa_cli.config``, the scene generators' parameters,
the sweep file's model) with the defaults a scenario starts from (``configs/default.toml`` and the
default planner preset), the plugins page from the registry (the built-in plugins). The text depends
on the code alone: no terminal width, no colour. ``tests/test_docs_reference.py`` fails when the
committed pages differ from what this script writes. The generators live in ``docs/refgen/``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
if str(DOCS) not in sys.path:
    sys.path.insert(0, str(DOCS))

from refgen.cli import cli_page  # noqa: E402
from refgen.config import config_page  # noqa: E402
from refgen.plugins import plugins_page  # noqa: E402

OUT = DOCS / "reference"
PAGES = {"cli.md": cli_page, "config.md": config_page, "plugins.md": plugins_page}


def render() -> dict[str, str]:
    """Page file name (in docs/reference/) -> its text."""
    return {name: page() for name, page in PAGES.items()}


def stale(pages: dict[str, str], out: Path = OUT) -> list[str]:
    """The pages whose file in ``out`` is missing or differs from ``pages``."""
    return [name for name, text in pages.items()
            if not (out / name).is_file() or (out / name).read_text(encoding="utf-8") != text]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare; exit 1 when a page is stale")
    args = ap.parse_args(argv)
    pages = render()
    changed = stale(pages)
    if args.check:
        for name in changed:
            print(f"{OUT.relative_to(DOCS.parent) / name} is stale: run python docs/gen_reference.py", file=sys.stderr)
        return 1 if changed else 0
    OUT.mkdir(exist_ok=True)
    for name in changed:
        tmp = OUT / f".{name}.tmp"
        tmp.write_text(pages[name], encoding="utf-8", newline="\n")
        tmp.replace(OUT / name)
        print(f"wrote {OUT.relative_to(DOCS.parent) / name}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
