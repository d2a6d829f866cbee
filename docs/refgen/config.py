"""The configuration page: every key of the pydantic models, with the defaults a scenario starts
from, the planner presets, the sweep file's keys."""

from __future__ import annotations

import functools
import importlib
import operator
import types
import typing
from typing import Any, Literal

import annotated_types as at
from pydantic import BaseModel

from .markdown import HEADER, bounds, code, docs, escape, slug, table, toml

UNITS = ("m per cell", "m/s^2", "deg/s^2", "m/s", "deg/s", "rad/s", "1/m", "cells", "fraction", "deg", "m", "s")
_LIMITS = ((at.Gt, "gt", ">"), (at.Ge, "ge", "≥"), (at.Lt, "lt", "<"), (at.Le, "le", "≤"))


def split_unit(description: str) -> tuple[str, str]:
    """``"m/s; the highest speed"`` -> ``("m/s", "the highest speed")``: the unit a description
    starts with (followed by , ; : or an opening parenthesis), and the rest."""
    for unit in UNITS:
        if description == unit:
            return unit, ""
        for sep in (", ", "; ", ": ", " ("):
            if description.startswith(unit + sep):
                return unit, description[len(unit) + len(sep) - (sep == " ("):].strip()
    return "", description


def _strip_none(ann: Any) -> Any:
    if typing.get_origin(ann) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(ann) if a is not type(None)]
        return args[0] if len(args) == 1 else functools.reduce(operator.or_, args)
    return ann


def _is_model(ann: Any) -> bool:
    return isinstance(ann, type) and issubclass(ann, BaseModel)


def type_name(ann: Any) -> str:
    """A field's type in the words of a TOML file: string, float, [float, float], array of string..."""
    ann = _strip_none(ann)
    origin, args = typing.get_origin(ann), typing.get_args(ann)
    if origin is Literal:
        return "string" if all(isinstance(a, str) for a in args) else " or ".join(sorted({type_name(type(a))
                                                                                          for a in args}))
    if origin in (typing.Union, types.UnionType):
        return " or ".join(type_name(a) for a in args)
    if _is_model(ann):
        return "table"
    if origin is list:
        return f"array of {_plural(type_name(args[0]))}"
    if origin is tuple:
        return "[" + ", ".join(type_name(a) for a in args) + "]"
    if origin is dict:
        return "table" if args[1] is Any else f"table of {_plural(type_name(args[1]))}"
    return {str: "string", int: "integer", float: "float", bool: "boolean"}.get(ann, "any")


def _plural(name: str) -> str:
    head, sep, rest = name.partition(" of ")
    return name if name.startswith("[") or name == "any" else f"{head}s{sep}{rest}"


def allowed(field) -> str:
    """The values a field accepts: its Literal choices, or its bounds (ge/gt/le/lt, min_length)."""
    ann = _strip_none(field.annotation)
    if typing.get_origin(ann) is Literal:
        return ", ".join(code(toml(a)) for a in typing.get_args(ann))
    limits, parts = [], []
    for m in field.metadata:
        limits += [(op, getattr(m, attr)) for cls, attr, op in _LIMITS if isinstance(m, cls)]
        if isinstance(m, at.MinLen):
            parts.append(f"at least {m.min_length} {'entry' if m.min_length == 1 else 'entries'}")
    return " and ".join(([bounds(*limits)] if limits else []) + parts)


def _default(field, value: Any, resolved: bool) -> str:
    if not resolved:
        if field.is_required():
            return "required"
        value = field.get_default(call_default_factory=True)
    if value is None:
        return "unset"
    if isinstance(value, BaseModel):
        return ""
    if isinstance(value, dict) and value and all(isinstance(v, BaseModel) for v in value.values()):
        return ", ".join(code(k) for k in value)
    return code(toml(value))


def model_sections(model: type[BaseModel], prefix: str = "", value: Any = None):
    """(key prefix, model, its resolved value or None) for ``model`` and every model nested in it:
    a table ``map``, a list of tables ``obstacles.N``, a table of tables ``instances.NAME``."""
    yield prefix, model, value
    for name, f in model.model_fields.items():
        suffix = _nested(f.annotation)
        if suffix:
            ann = _strip_none(f.annotation)
            sub = getattr(value, name) if value is not None and suffix == "." else None
            yield from model_sections(ann if suffix == "." else typing.get_args(ann)[-1], prefix + name + suffix, sub)


def _nested(ann: Any) -> str | None:
    """How a field holds a model: ``.`` a table, ``.N.`` a list of tables, ``.NAME.`` a table of
    tables; None for plain values."""
    ann = _strip_none(ann)
    args = typing.get_args(ann)
    if _is_model(ann):
        return "."
    if typing.get_origin(ann) is list and _is_model(args[0]):
        return ".N."
    if typing.get_origin(ann) is dict and _is_model(args[1]):
        return ".NAME."
    return None


def _key_table(prefix: str, model: type[BaseModel], value: Any) -> list[str]:
    rows = []
    for name, f in model.model_fields.items():
        unit, text = split_unit(f.description or "")
        tname, suffix = escape(type_name(f.annotation), cell=True), _nested(f.annotation)
        if suffix:  # a table of its own: link to its section
            tname = f"[{tname}](#{slug(_heading(prefix + name + suffix))})"
        rows.append([code(prefix + name), tname,
                     _default(f, None if value is None else getattr(value, name), value is not None),
                     unit, allowed(f), escape(text, cell=True)])
    return table(["Key", "Type", "Default", "Unit", "Allowed", "Description"], rows)


def _heading(prefix: str) -> str:
    key = prefix.rstrip(".")
    return "Top-level keys" if not key else (code(f"[[{key[:-2]}]]") if key.endswith(".N") else code(f"[{key}]"))


def config_page() -> str:
    from eadfa_cli.bundled import bundled_planners
    from eadfa_cli.config import Scenario, SceneConfig
    from eadfa_cli.loading import load_scenario, planner_preset
    from eadfa_cli.sweep import SweepConfig

    resolved, _raw = load_scenario()
    lines = [HEADER, "", "# Configuration reference", "",
             "Every key of a scenario file (TOML, YAML or JSON; `--set dotted.key=value` on the command line "
             "uses the same keys). The defaults below are those of the bundled `configs/default.toml` with the "
             f"default planner preset, `{resolved.planner}`. Over `configs/default.toml` come, in this order: the "
             "planner preset the scenario names, the scenario file, the command line's `--map`, `--start` and "
             "`--goal`, the robot model `robot.model` names, and each `--set`. A key not listed here is "
             "refused, with the file and the key named.", "",
             "Placeholders in a key: `N` an index into a list (from 0), `NAME` a name you choose. The parameters "
             "of plugins (`global_planner.instances.NAME.params`, `local_planner.weighting_params`, the tables "
             "of `[metrics]`) are listed with each plugin in [Plugins](plugins.md).", ""]
    for prefix, model, value in model_sections(Scenario, "", resolved):
        lines += [f"## {_heading(prefix)}", "", *docs(_section_doc(model)), *_key_table(prefix, model, value)]
        if model is SceneConfig:
            for kind in typing.get_args(SceneConfig.model_fields["kind"].annotation):
                module = importlib.import_module(f"eadfa_cli.scenes.{kind}")
                lines += [f"### {code('[scene.params]')} of kind {code(kind)}", "", *docs(module.__doc__)]
                lines += _key_table("scene.params.", module.Params, None)
    presets = {name: _flatten(planner_preset(name)) for name in bundled_planners()}
    keys = sorted({k for p in presets.values() for k in p})
    lines += ["## Planner presets", "",
              "What each preset (`planner = \"NAME\"` or `--planner NAME`, the files `configs/planners/NAME.toml`) "
              "sets over the defaults; an empty cell leaves the default.", ""]
    lines += table(["Key", *(code(n) for n in presets)],
                    [[code(k), *(code(toml(p[k])) if k in p else "" for p in presets.values())] for k in keys])
    lines += ["## Sweep files", "", "The keys of a sweep file (`eadfa sweep FILE.toml`). Dotted keys in `base`, "
              "`grid` and `zip` are the scenario keys above.", ""]
    lines += _key_table("", SweepConfig, None)
    return "\n".join(lines).rstrip() + "\n"


def _section_doc(model: type[BaseModel]) -> str:
    doc = model.__doc__ or ""
    return "" if doc == BaseModel.__doc__ or doc.startswith("!!! abstract") else doc


def _flatten(d: dict, prefix: str = "") -> dict[str, Any]:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict) and v and k != "weights":
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out
