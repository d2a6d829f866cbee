"""Loading a scenario: file reading (TOML, YAML, JSON), merging, ``--set`` overrides, one-line
validation errors.

Resolution order, later ones winning: the bundled ``configs/default.toml``, the planner preset
(``configs/planners/NAME.toml``), the scenario file, the command line's ``--map/--start/--goal``,
the robot model ``robot.model`` names (``configs/robots/NAME.toml``), then each
``--set dotted.key=value`` in order. Every error names the file (or ``--set``) and the key.
"""

from __future__ import annotations

import copy
import difflib
import json
import tomllib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from .bundled import (
    bundled_dir,
    bundled_planners,
    bundled_robots,
    bundled_scenarios,
    resolve_ref,
    unknown_planner,
)
from .config import Scenario
from .errors import ConfigError

# ---------------------------------------------------------------------------------------------
# reading files


def read_config_file(path: Path) -> dict[str, Any]:
    """A TOML, YAML or JSON config file as a dict (by its extension; TOML otherwise): at most
    ``io.MAX_CONFIG_BYTES``, UTF-8 (a byte-order mark is dropped), YAML without alias bombs;
    every problem a one-line error naming the file and the format."""
    from .io import MAX_CONFIG_BYTES, YamlAliasBomb, load_yaml, read_limited

    raw = read_limited(path, MAX_CONFIG_BYTES, "config file")
    try:
        text = raw.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError:
        raise ConfigError("not UTF-8 text", source=str(path)) from None
    ext = path.suffix.lower()
    fmt = "YAML" if ext in (".yaml", ".yml") else "JSON" if ext == ".json" else "TOML"
    try:
        if fmt == "YAML":
            import yaml

            try:
                data = load_yaml(text)
            except yaml.YAMLError as exc:
                raise ConfigError(f"malformed YAML: {str(exc).splitlines()[0]}", source=str(path)) from None
        elif fmt == "JSON":
            data = json.loads(text)
        else:
            data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"malformed TOML: {exc}", source=str(path)) from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"malformed JSON: {exc.msg} at line {exc.lineno}", source=str(path)) from None
    except YamlAliasBomb as exc:
        raise ConfigError(str(exc), source=str(path)) from None
    except RecursionError:
        raise ConfigError(f"{fmt} nested too deep", source=str(path)) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError("top level must be a table/mapping", source=str(path))
    if nesting_depth(data) > MAX_DEPTH:
        raise ConfigError(f"{fmt} nested deeper than {MAX_DEPTH} levels", source=str(path))
    return data


#: tables and lists nested deeper than this are refused (no config key is deeper than 6)
MAX_DEPTH = 32


def nesting_depth(value: Any) -> int:
    """How deep dicts and lists nest in ``value`` (a scalar: 0), counted without recursion."""
    depth, stack = 0, [(value, 1)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict):
            v = list(v.values())
        if isinstance(v, list):
            depth = max(depth, d)
            if d <= MAX_DEPTH:
                stack.extend((x, d + 1) for x in v)
    return depth


def _flatten(d: dict, prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        out.append(key)
        if isinstance(v, dict):
            out.extend(_flatten(v, key + "."))
    return out


def deep_merge(base: dict, over: dict, sources: dict[str, str], source: str, prefix: str = "") -> dict:
    out = dict(base)
    for k, v in over.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v, sources, source, key + ".")
        else:
            out[k] = copy.deepcopy(v)
            sources[key] = source
            if isinstance(v, dict):
                for sub in _flatten(v, key + "."):
                    sources[sub] = source
    return out


def parse_override(item: str) -> tuple[list[str], Any]:
    """``a.b.c=value``; value read as a TOML value (numbers, booleans, arrays, inline tables,
    quoted strings), else as JSON (a sweep writes dict values that way), else as a bare string."""
    if "=" not in item:
        raise ConfigError(f"expected dotted.key=value, got {item!r}", source="--set")
    key, _, value = item.partition("=")
    key = key.strip()
    if not key or any(not p for p in key.split(".")):
        raise ConfigError(f"bad key {key!r}", source="--set")
    value = value.strip()
    try:
        parsed = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        try:
            parsed = json.loads(value) if value[:1] in "{[" else value
        except json.JSONDecodeError:
            parsed = value
        except RecursionError:
            parsed = None
    except RecursionError:
        parsed = None
    if parsed is None or nesting_depth(parsed) > MAX_DEPTH:
        raise ConfigError(f"value nested deeper than {MAX_DEPTH} levels", source=f"--set {key}")
    return key.split("."), parsed


def apply_override(data: dict, keys: list[str], value: Any, item: str = "", label: str = "--set") -> None:
    """Set ``data[k0][k1]...`` = value, making tables on the way. A key that meets a list is an
    index into it (``obstacles.2.start_time``: the third obstacle's start time); the entry must
    exist. ``item`` (the ``--set`` text) names the source of an error."""
    node: Any = data
    for i, k in enumerate(keys):
        last = i == len(keys) - 1
        if isinstance(node, list):
            where = ".".join(keys[:i])
            if not k.isdigit() or int(k) >= len(node):
                raise ConfigError(f"{where}: {k!r} is not an index of its {len(node)} entries "
                                  f"(0..{len(node) - 1})", source=f"{label} {item}" if item else label)
            if last:
                node[int(k)] = value
            else:
                if not isinstance(node[int(k)], (dict, list)):
                    node[int(k)] = {}
                node = node[int(k)]
            continue
        if last:
            node[k] = value
            break
        nxt = node.get(k)
        if not isinstance(nxt, (dict, list)):
            nxt = {}
            node[k] = nxt
        node = nxt


# ---------------------------------------------------------------------------------------------
# validation with one-line, key-naming errors


def _model_at(model: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    cur: Any = model
    for part in loc:
        if not (isinstance(cur, type) and issubclass(cur, BaseModel)):
            return None
        f = cur.model_fields.get(part)
        if f is None:
            return None
        ann = f.annotation
        cur = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
    return cur


def format_validation_error(exc: ValidationError, model: type[BaseModel], sources: dict[str, str],
                            prefix: str = "") -> str:
    errs = exc.errors()
    e = errs[0]
    loc = tuple(str(p) for p in e["loc"])
    key = prefix + ".".join(loc)
    src = _blame(key, loc, prefix, sources, e["msg"])
    msg = e["msg"].removeprefix("Value error, ")
    if e["type"] == "extra_forbidden":
        parent = _model_at(model, e["loc"][:-1]) if model else None
        msg = "unknown key"
        if parent is not None:
            close = difflib.get_close_matches(loc[-1], list(parent.model_fields), n=1, cutoff=0.5)
            if close:
                msg += f"; did you mean {close[0]!r}?"
            else:
                msg += f" (known: {', '.join(parent.model_fields)})"
    elif "input" in e and not isinstance(e["input"], (dict, list)):
        msg += f" (got {e['input']!r})"
    more = f" (and {len(errs) - 1} more error{'s' if len(errs) > 2 else ''})" if len(errs) > 1 else ""
    return f"{src + ': ' if src else ''}{key + ': ' if key else ''}{msg}{more}"


#: how an override is named as the source of a value: the command line's, a sweep's keys
OVERRIDES = ("--set", "sweep key")


def _blame(key: str, loc: tuple, prefix: str, sources: dict[str, str], msg: str) -> str | None:
    """Where the value an error is about came from: a ``--set`` of that key or of a key below it
    (``robot.v_max.x=1`` makes robot.v_max a table), else the last source that set the key or a
    table above it; for an error of the whole config (no key), the last ``--set`` of a key the
    message names."""
    if not loc:
        named = [src for k, src in sources.items() if src.startswith(OVERRIDES) and k and k in msg]
        return named[-1] if named else None
    below = [src for k, src in sources.items() if k.startswith(key + ".") and src.startswith(OVERRIDES)]
    if below:
        return below[-1]
    for n in range(len(loc), 0, -1):
        src = sources.get(prefix + ".".join(loc[:n]))
        if src:
            return src
    return None


def planner_preset(name: str) -> dict[str, Any]:
    """The keys a planner preset sets (``configs/planners/NAME.toml``), as read from its file."""
    presets = bundled_planners()
    if name not in presets:
        raise ConfigError(unknown_planner(name))
    return read_config_file(presets[name])


def load_scenario(ref: str | None = None, overrides: list[str] | tuple[str, ...] = (),
                  extra: dict[str, Any] | None = None, label: str = "--set") -> tuple[Scenario, dict[str, Any]]:
    """Resolve default.toml + planner preset + scenario (a path or a bundled name) + ``extra``
    (a dict of keys, as the command line's ``--map/--start/--goal/--robot`` give) + the robot
    model named by ``robot.model`` + ``--set`` items.

    ``label`` names the overrides in errors (``--set``; a sweep's: ``sweep key``).
    Returns the validated Scenario and the merged raw dict (with ``_base_dir``/``_source`` set)."""
    sources: dict[str, str] = {}
    default_path = bundled_dir("configs") / "default.toml"
    data = deep_merge({}, read_config_file(default_path), sources, str(default_path))
    base_dir = Path.cwd()
    source = "<defaults>"
    scenario_data: dict[str, Any] = {}
    scenario_path: Path | None = None
    if ref:
        path = resolve_ref(ref, bundled_scenarios(), "scenario")
        scenario_data = read_config_file(path)
        scenario_path = path
        base_dir = path.resolve().parent
        source = str(path)
    parsed = [(item, *parse_override(item)) for item in overrides]
    planner = next((v for _, k, v in reversed(parsed) if k == ["planner"]), None)
    planner = planner or (extra or {}).get("planner") or scenario_data.get("planner") or data.get("planner")
    presets = bundled_planners()
    if isinstance(planner, str) and planner in presets:
        data = deep_merge(data, read_config_file(presets[planner]), sources, str(presets[planner]))
    if scenario_path is not None:
        data = deep_merge(data, scenario_data, sources, str(scenario_path))
    if extra:
        data = deep_merge(data, extra, sources, "command line")
    # a robot model's values win over the scenario's [robot] table; --set still changes them
    model = next((v for _, k, v in reversed(parsed) if k == ["robot", "model"]), None)
    if model is None and isinstance(data.get("robot"), dict):
        model = data["robot"].get("model")
    robots = bundled_robots()
    if isinstance(model, str) and model in robots:
        data = deep_merge(data, read_config_file(robots[model]), sources, str(robots[model]))
    for item, keys, value in parsed:
        apply_override(data, keys, value, item, label)
        sources[".".join(keys)] = f"{label} {item}"
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, Scenario, sources)) from None
    data["_base_dir"] = str(base_dir)
    data["_source"] = source
    data["_sources"] = sources
    return scenario, data


def _expand_vars(text: str) -> str:
    """``$NAME`` and ``${NAME}`` in a map path, from the environment (a data set kept outside the
    project, e.g. ``${EADFA_SHARED_DATA}/ros/depot.yaml``); an unset one is an error naming it."""
    import os
    import re

    def value(m: re.Match) -> str:
        name = m.group(1) or m.group(2)
        if name not in os.environ:
            raise ConfigError(f"map.file {text!r}: environment variable {name} is not set")
        return os.environ[name]

    return re.sub(r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}|\$([A-Za-z_][A-Za-z0-9_]*)", value, text)


def resolve_map_path(scenario: Scenario, base_dir: str | Path) -> Path:
    if not scenario.map.file:
        raise ConfigError("map.file is not set (give a scenario, or --map FILE)")
    p = Path(_expand_vars(scenario.map.file)).expanduser()
    if p.is_absolute():
        return p
    for folder in (Path(base_dir), bundled_dir("maps")):
        cand = folder / p
        if cand.exists():
            return cand
    return Path(base_dir) / p
