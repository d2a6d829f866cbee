"""The metric plugins as one catalogue: every metric's name and description, the parameters of
each plugin (a scenario's ``[metrics.PLUGIN]`` tables), and computing them on a ``RunData``.

A scenario's ``metrics`` table maps a metric plugin's name to its parameters, e.g.
``[metrics.efficiency] reference_speed = 0.5`` or ``--set metrics.safety.d_safe=0.3``; a
parameter left out takes the plugin's default (``None`` defaults: the run's own value).
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable
from typing import Any

from pydantic import BaseModel, ValidationError

from .. import registry
from ..errors import ConfigError, PluginError
from .data import RUN_FIELDS, MetricInfo, MissingRunData, RunData
from .run import CORE_METRICS, RESERVED

KIND = "metric"
NAME = re.compile(r"^[a-z][a-z0-9_]*$")
Value = float | int | None


def metric_plugins() -> dict[str, type]:
    """The registered metric plugins by name (entry points discovered)."""
    return registry.available(KIND)[KIND]


def catalogue() -> dict[str, MetricInfo]:
    """Every metric by name: the run's own (SPEC §7) first, then each plugin's outputs (plugins
    by name). A plugin whose output names are malformed, reserved or taken is a ``PluginError``."""
    out = {m.name: m for m in CORE_METRICS}
    for pname, cls in metric_plugins().items():
        for info in cls.outputs:
            where = f"metric plugin {pname!r} ({cls.__module__}.{cls.__qualname__})"
            if not NAME.match(info.name):
                raise PluginError(f"{where}: output name {info.name!r} is not a lower-case identifier")
            if info.name in out or info.name in RESERVED:
                other = out[info.name].plugin if info.name in out else ""
                raise PluginError(f"{where}: output name {info.name!r} is already "
                                  + (f"computed by metric plugin {other!r}" if other else "a key of every run"))
            for field in cls.requires:
                if field not in RUN_FIELDS:
                    raise PluginError(f"{where}: requires unknown run field {field!r} "
                                      f"(fields: {', '.join(RUN_FIELDS)})")
            out[info.name] = MetricInfo(info.name, info.unit, info.definition, info.reference, pname)
    return out


def parse_selection(text: str, source: str = "--metrics", allowed: Iterable[str] | None = None) -> list[str]:
    """``"a,b,c"`` -> the metric names, checked against the catalogue (or ``allowed``, the
    metrics a sweep aggregates); ``"all"`` -> every name. An unknown name is a ``ConfigError``
    with the closest names and the full list."""
    everything = cat = catalogue()
    if allowed is not None:
        cat = {n: cat[n] for n in allowed if n in cat}
    if text.strip() == "all":
        return list(cat)
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise ConfigError("expected metric names separated by commas (or 'all')", source=source)
    for name in names:
        if name in everything and name not in cat:
            raise ConfigError(f"metric {name!r} is not aggregated by sweeps (they aggregate: {', '.join(cat)})",
                              source=source)
        if name not in cat:
            close = difflib.get_close_matches(name, list(cat), n=3, cutoff=0.6)
            hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
            raise ConfigError(f"unknown metric {name!r}{hint} (metrics: {', '.join(cat)}; "
                              "`eadfa metrics --list` describes them)", source=source)
    return list(dict.fromkeys(names))


def _params(pname: str, cls: type, given: Any) -> BaseModel:
    if not isinstance(given, dict):
        raise ConfigError(f"metrics.{pname} must be a table of parameters, got {given!r}")
    try:
        return cls.Params.model_validate(given)
    except ValidationError as exc:
        e = exc.errors()[0]
        key = ".".join([f"metrics.{pname}", *(str(p) for p in e["loc"])])
        got = f" (got {e['input']!r})" if "input" in e and not isinstance(e["input"], dict) else ""
        msg = "unknown parameter" if e["type"] == "extra_forbidden" else e["msg"]
        if e["type"] == "extra_forbidden":
            known = list(cls.Params.model_fields)
            close = difflib.get_close_matches(str(e["loc"][-1]), known, n=1, cutoff=0.5)
            msg += f"; did you mean {close[0]!r}?" if close else f" (parameters: {', '.join(known) or 'none'})"
        raise ConfigError(f"{key}: {msg}{got}") from None


def check_settings(settings: dict[str, Any] | None) -> None:
    """Validate a scenario's ``metrics`` table before a run: every key a metric plugin, every
    table that plugin's parameters (``ConfigError`` naming ``metrics.PLUGIN.KEY``)."""
    plugins = metric_plugins()
    for pname, given in (settings or {}).items():
        if pname not in plugins:
            close = difflib.get_close_matches(pname, list(plugins), n=1, cutoff=0.5)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ConfigError(f"metrics.{pname}: unknown metric plugin{hint} "
                              f"(metric plugins: {', '.join(plugins) or 'none'})")
        _params(pname, plugins[pname], given)


def _from_run(params: BaseModel) -> dict[str, str]:
    """parameter -> the RunData field a ``None`` value of it stands for."""
    out = {}
    for name, f in type(params).model_fields.items():
        extra = f.json_schema_extra if isinstance(f.json_schema_extra, dict) else {}
        if extra.get("from_run") and getattr(params, name) is None:
            out[name] = str(extra["from_run"])
    return out


def _clean(pname: str, cls: type, values: Any) -> dict[str, Value]:
    declared = [o.name for o in cls.outputs]
    if not isinstance(values, dict) or set(values) != set(declared):
        got = sorted(values) if isinstance(values, dict) else type(values).__name__
        raise PluginError(f"metric plugin {pname!r} returned {got}, not its outputs {declared}")
    out: dict[str, Value] = {}
    for name in declared:
        v = values[name]
        if v is None or isinstance(v, bool):
            out[name] = None if v is None else int(v)
        elif isinstance(v, int | float) or hasattr(v, "item"):  # numpy scalars too
            v = v.item() if hasattr(v, "item") else v
            if isinstance(v, float) and not math.isfinite(v):
                v = None
            out[name] = v
        else:
            raise PluginError(f"metric plugin {pname!r}: {name} is {v!r}, not a number or None")
    return out


def compute_metrics(run: RunData, settings: dict[str, Any] | None = None, names: Iterable[str] | None = None,
                    source: str = "run record") -> tuple[dict[str, Value], dict[str, dict[str, Any]]]:
    """Every metric plugin's values on ``run`` (only the plugins computing one of ``names``, when
    given), and the parameters each ran with (the run's values filled in).

    A plugin whose ``requires`` or ``from_run`` fields the run lacks: ``MissingRunData`` naming
    the first missing record key and the plugin."""
    cat = catalogue()
    settings = settings or {}
    check_settings(settings)
    wanted = None if names is None else {cat[n].plugin for n in names if n in cat}
    values: dict[str, Value] = {}
    used: dict[str, dict[str, Any]] = {}
    for pname, cls in metric_plugins().items():
        if wanted is not None and pname not in wanted:
            continue
        params = _params(pname, cls, settings.get(pname, {}))
        fill = _from_run(params)
        missing = run.missing([*cls.requires, *fill.values()])
        if missing:
            raise MissingRunData(f"the record lacks {missing[0]}, which the {pname!r} metrics need "
                                 "(a record of `eadfa simulate --out` has it)", source=source)
        if fill:
            params = params.model_copy(update={k: getattr(run, f) for k, f in fill.items()})
        try:
            raw = cls(params).compute(run)
        except Exception as exc:  # a third-party metric's bug: one line naming it, not a traceback
            raise PluginError(f"metric plugin {pname!r} failed: {type(exc).__name__}: {exc}") from exc
        values.update(_clean(pname, cls, raw))
        used[pname] = params.model_dump(mode="json")
    return values, used
