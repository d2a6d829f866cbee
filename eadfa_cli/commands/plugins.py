"""List the plugin registry: kind, name, parameters with defaults and units.

Built-in plugins and those of installed packages (entry point group eadfa.plugins) alike. Exit codes: 0 done, 2 bad input.
"""

from __future__ import annotations

from typing import Annotated

import typer

from ..io import finite_json
from ._common import Quiet, Verbose


def plugins(
    kind: Annotated[str | None, typer.Option("--kind", metavar="KIND", help="Only this kind (optimizer, "
                                                                          "evaluator, weighting, metric).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="One JSON object on stdout.")] = False,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> None:
    """List the plugin registry: kind, name, parameters with defaults and units."""
    from .. import registry
    from ..errors import PluginError
    from ._common import info, set_verbosity

    set_verbosity(quiet, verbose)

    if kind is not None and kind not in registry.KINDS:
        raise PluginError(f"unknown plugin kind {kind!r} (kinds: {', '.join(registry.KINDS)})", source="--kind")
    rows = []
    for k, table in registry.available(kind).items():
        for name, cls in table.items():
            params = []
            for pname, f in cls.Params.model_fields.items():
                extra = f.json_schema_extra or {}
                params.append({"name": pname, "default": f.default, "unit": extra.get("unit", ""),
                               "description": f.description or "", "from_run": extra.get("from_run")})
            rows.append({"kind": k, "name": name, "class": f"{cls.__module__}.{cls.__qualname__}",
                         "summary": getattr(cls, "summary", ""), "params": params})
    for r in rows:
        info(f"{r['kind']} {r['name']}: {r['class']}")
    if as_json:
        print(finite_json({"plugins": rows}, indent=2, default=str))
        return
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    table = Table(title="eadfa plugins")
    for col in ("kind", "name", "parameters (default, unit)", "what it does"):
        table.add_column(col)
    for r in rows:
        ps = "\n".join(f"{p['name']} = " + (f"the run's {p['from_run']}" if p["from_run"] and p["default"] is None
                                             else repr(p["default"])) + (f" [{p['unit']}]" if p["unit"] else "")
                       for p in r["params"]) or "-"
        table.add_row(r["kind"], r["name"], escape(ps), escape(r["summary"]))
    Console().print(table)
