"""The CLI page: every command of the typer app, from the click command it builds."""

from __future__ import annotations

import enum
import types
import typing
from typing import Any, Literal

from .markdown import HEADER, bounds, code, docs, escape, slug, table, toml

PYTHON_TYPES = {str: "text", int: "integer", float: "number", bool: "boolean"}
CLICK_TYPES = {"integer range": "integer", "float": "number", "float range": "number"}


def _commands(cmd, ctx) -> list[tuple[Any, Any]]:
    """(command, context) for ``cmd`` and every sub-command below it, depth first."""
    found = [(cmd, ctx)]
    for name in getattr(cmd, "list_commands", lambda _c: [])(ctx):
        sub = cmd.get_command(ctx, name)
        if sub is not None and not sub.hidden:
            found += _commands(sub, sub.context_class(sub, info_name=name, parent=ctx, **sub.context_settings))
    return found


def _choices(values) -> str:
    return " \\| ".join(str(getattr(v, "value", v)) for v in values)


def _cli_type(p) -> str:
    """``integer, ≥ 1``, ``flag``, ``png | svg``, ``text, repeatable``: what the parameter takes."""
    ann = getattr(getattr(p, "type_descriptor", None), "annotation", None)  # newer typer: the annotation
    if ann is None:  # older typer: click's ParamType
        ptype = getattr(p, "type", None)
        name = getattr(ptype, "name", "text")
        choices = getattr(ptype, "choices", None)
        label = _choices(choices) if choices else CLICK_TYPES.get(name, name)
        lo, hi = getattr(ptype, "min", None), getattr(ptype, "max", None)
    else:
        args = [a for a in typing.get_args(ann) if a is not type(None)]
        inner = args[0] if typing.get_origin(ann) in (list, tuple, typing.Union, types.UnionType) else ann
        inner = typing.get_args(inner)[0] if typing.get_origin(inner) in (list, tuple) else inner
        if typing.get_origin(inner) is Literal:
            label = _choices(typing.get_args(inner))
        elif isinstance(inner, type) and issubclass(inner, enum.Enum):
            label = _choices(inner)
        else:
            label = PYTHON_TYPES.get(inner, getattr(inner, "__name__", str(inner)).lower())
        lo, hi = getattr(p, "min", None), getattr(p, "max", None)
    if getattr(p, "count", False):
        return "flag, repeatable (counted)"
    if getattr(p, "is_flag", False):
        label = "flag"
    if getattr(p, "multiple", False):
        label += ", repeatable"
    if p.nargs == -1:
        label += ", one or more"
    rng = bounds(("≥", lo), ("≤", hi))
    return f"{label}, {rng}" if rng else label


def _cli_default(p) -> str:
    if p.required:
        return "required"
    if isinstance(getattr(p, "show_default", None), str):
        return escape(p.show_default, cell=True)
    d = p.default
    if p.is_eager and getattr(p, "is_flag", False):  # --help, --version: an action, not a setting
        return ""
    if getattr(p, "is_flag", False):
        return "on" if d else "off"
    if d is None or d == () or d == []:
        return ""
    return "(dynamic)" if callable(d) else code(toml(d))


def _short_first(names: list[str]) -> list[str]:
    """``-h``, ``--help``: short names first; a fixed order (click builds the help option's names
    from a set, whose order changes from run to run)."""
    return sorted(names, key=lambda o: (o.startswith("--"), o))


def _cli_section(cmd, ctx, root: str) -> list[str]:
    path = ctx.command_path
    out = [f"## {path}", "", *docs(cmd.help or "", root)]
    params = [p for p in cmd.get_params(ctx) if not getattr(p, "hidden", False)]
    args = [p for p in params if p.param_type_name == "argument"]
    opts = [p for p in params if p.param_type_name != "argument"]
    names = {id(a): (a.metavar or a.name.upper()) for a in args}
    usage = [path, "[OPTIONS]" if opts else ""]
    for a in args:
        n = names[id(a)] + ("..." if a.nargs == -1 else "")
        usage.append(n if a.required else f"[{n}]")
    if getattr(cmd, "list_commands", None):
        usage.append("COMMAND [ARGS]...")
    out += ["Usage: " + code(" ".join(u for u in usage if u)), ""]
    if args:
        out += ["Arguments:", ""]
        out += table(["Argument", "Type", "Default", "Description"],
                      [[code(names[id(a)]), _cli_type(a), _cli_default(a), escape(a.help or "", True)]
                       for a in args])
    if opts:
        out += ["Options:", ""]
        rows = []
        for p in opts:
            flags = ", ".join(code(o) for o in _short_first(p.opts))
            flags += "".join(f" / {code(o)}" for o in _short_first(p.secondary_opts))
            text = p.help or ""
            if p.envvar:
                text += f" (environment: {', '.join(p.envvar) if isinstance(p.envvar, (list, tuple)) else p.envvar})"
            rows.append([flags, _cli_type(p), _cli_default(p), escape(text, True)])
        out += table(["Option", "Type", "Default", "Description"], rows)
    subs = [(n, cmd.get_command(ctx, n)) for n in getattr(cmd, "list_commands", lambda _c: [])(ctx)]
    subs = [(n, s) for n, s in subs if s is not None and not s.hidden]
    if subs:
        out += ["Commands:", ""]
        out += table(["Command", "What it does"],
                      [[f"[{path} {n}](#{slug(f'{path} {n}')})", escape(s.get_short_help_str(limit=300), True)]
                       for n, s in subs])
    return out


def cli_page() -> str:
    import typer.main

    from eadfa_cli.cli import app

    root = typer.main.get_command(app)
    name = app.info.name or "eadfa"
    ctx = root.context_class(root, info_name=name, **root.context_settings)
    sections = _commands(root, ctx)
    lines = [HEADER, "", "# Command-line reference", "",
             f"Every command and sub-command of `{name}`, with its arguments and options, as the program "
             f"itself defines them. `{name} COMMAND --help` prints the same in the terminal.", ""]
    lines += [f"- [{c.command_path}](#{slug(c.command_path)})" for _, c in sections] + [""]
    for cmd, c in sections:
        lines += _cli_section(cmd, c, name)
    return "\n".join(lines).rstrip() + "\n"
