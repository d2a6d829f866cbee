"""Recompute the metrics of a saved run record, or list every metric.

The run's own metrics (length, contacts, ...) are read from the record; the metric plugins' (smoothness, efficiency, safety and any installed) are computed again from its trajectory, so a record written by an older eadfa gains the metrics added since. A record that lacks what a metric needs is refused with the missing key named.

Examples:

  # every metric of a record of `eadfa simulate --out`
  eadfa metrics run.json

  # two metrics, as JSON
  eadfa metrics run.json --metrics jerk_max,ttc_min --json

  # a metric parameter changed
  eadfa metrics run.json --set metrics.safety.d_safe=0.3

  # names, units, definitions and references
  eadfa metrics --list

Exit codes: 0 done, 2 bad input.
"""

from __future__ import annotations

from typing import Annotated

import typer

from ..io import finite_json
from ._common import Quiet, Verbose


def metrics(
    record: Annotated[str | None, typer.Argument(metavar="RUN", help="A run record (eadfa simulate --out).",
                                                 show_default=False)] = None,
    names: Annotated[str | None, typer.Option("--metrics", metavar="A,B,..",
                                              help="Only these metrics, or 'all' (--list names them).")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", metavar="KEY=VALUE",
                                                   help="A metric parameter: metrics.PLUGIN.KEY=value "
                                                        "(repeatable).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="One JSON object on stdout.")] = False,
    list_: Annotated[bool, typer.Option("--list", help="List every metric: name, unit, definition, "
                                                       "reference.")] = False,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> int:
    """Recompute the metrics of a saved run record (or --list every metric)."""
    from ..errors import ConfigError
    from ..metrics.catalogue import catalogue, parse_selection
    from ._common import info, set_verbosity

    set_verbosity(quiet, verbose)
    if list_:
        cat = catalogue()
        if as_json:
            print(finite_json({"metrics": [{"name": m.name, "unit": m.unit, "plugin": m.plugin,
                                           "definition": m.definition, "reference": m.reference}
                                          for m in cat.values()]}, indent=2))
            return 0
        from rich.console import Console
        from rich.table import Table

        t = Table(title="eadfa metrics")
        for col in ("name", "unit", "plugin", "definition", "reference"):
            t.add_column(col)
        for m in cat.values():
            t.add_row(m.name, m.unit, m.plugin or "(run)", m.definition, m.reference)
        Console().print(t)
        return 0
    if record is None:
        raise ConfigError("give a run record (eadfa simulate --out RUN.json), or --list")
    selected = parse_selection(names) if names is not None else None
    from .. import __version__
    from ..results import read_record, record_metrics

    doc = read_record(record)
    info(f"record {record}: written by eadfa {doc.get('version')}, {doc.get('scenario')}, "
         f"{doc.get('planner')}, seed {doc.get('seed')}")
    values = record_metrics(doc, list(set_ or []), selected, source=str(record))
    head = {"record": str(record), "version": doc.get("version"), "computed_by": __version__,
            **{k: doc.get(k) for k in ("scenario", "planner", "seed", "config_hash")}}
    if as_json:
        print(finite_json({**head, **values}))
        return 0
    from rich.console import Console

    from ..render.tables import metrics_table

    cat = catalogue()
    flat = dict(values)
    for kind, count in (values.get("collisions") or {}).items():
        flat[f"collisions.{kind}"] = count
    shown = selected or [n for n in cat if n in flat]
    rows = [(n, cat[n].unit, flat[n]) for n in shown]
    title = (f"{record}: {head['scenario']}, {head['planner']}, seed {head['seed']} "
             f"(outcome {doc.get('outcome')}; recorded by eadfa {head['version']})")
    Console().print(metrics_table(title, rows))
    return 0
