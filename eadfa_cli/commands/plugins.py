"""List the plugin registry: kind, name, parameters with defaults and units."""

from __future__ import annotations

import json

import typer


def plugins(
    kind: str = typer.Option(None, "--kind", help="Only this kind (optimizer, evaluator, weighting, metric)."),
    as_json: bool = typer.Option(False, "--json", help="One JSON object on stdout."),
) -> None:
    """List the plugin registry: kind, name, parameters with defaults and units."""
    from .. import registry
    from ..errors import PluginError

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
    if as_json:
        print(json.dumps({"plugins": rows}, indent=2, default=str))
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
