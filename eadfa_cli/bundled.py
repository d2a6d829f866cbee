"""Where the bundled data lives: ``configs/`` (default.toml, planners/, robots/, scenarios/, sweeps/) and
``maps/``, and lookup of a bundled file by name with "did you mean".

Standard library only: ``eadfa --help`` lists the planner presets without importing pydantic.
"""

from __future__ import annotations

import difflib
from pathlib import Path

from .errors import ConfigError


def bundled_dir(kind: str) -> Path:
    """``configs`` or ``maps``: the source tree's folder, or the installed package's."""
    here = Path(__file__).resolve().parent.parent / kind
    if here.is_dir():
        return here
    import importlib.resources as res

    return Path(str(res.files(f"eadfa_{kind}")))


def bundled_configs(folder: str) -> dict[str, Path]:
    """The ``*.toml`` files of ``configs/FOLDER`` by name (file stem), sorted by name."""
    found = {p.stem: p for p in (bundled_dir("configs") / folder).glob("*.toml")}
    return {name: found[name] for name in sorted(found)}


def bundled_scenarios() -> dict[str, Path]:
    return bundled_configs("scenarios")


def bundled_planners() -> dict[str, Path]:
    """The planner presets (``configs/planners/NAME.toml``), by name."""
    return bundled_configs("planners")


def bundled_robots() -> dict[str, Path]:
    """The robot models (``configs/robots/NAME.toml``), by name."""
    return bundled_configs("robots")


def did_you_mean(name: str, known, cutoff: float, n: int = 3) -> str:
    """``"; did you mean 'x'?"`` (or ``'x' or 'y'``) for the close names in ``known``, else ``""``."""
    close = difflib.get_close_matches(name, list(known), n=n, cutoff=cutoff)
    return f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""


def unknown_planner(name: str) -> str | None:
    """The one-line complaint about a planner name that has no preset file, or None if it has one."""
    known = bundled_planners()
    if name in known:
        return None
    return f"unknown planner {name!r}{did_you_mean(name, known, 0.3, n=1)} (one of {', '.join(known)})"


def unknown_robot(name: str) -> str | None:
    """The one-line complaint about a robot model with no file, or None ("custom" or a bundled one)."""
    known = bundled_robots()
    if name == "custom" or name in known:
        return None
    return f"unknown robot model {name!r}{did_you_mean(name, known, 0.3, n=1)} (custom, or one of {', '.join(known)})"


def resolve_ref(ref: str, known: dict[str, Path], what: str) -> Path:
    """A file path, or a bundled name (no suffix) looked up in ``known``, with "did you mean"."""
    path = Path(ref)
    if path.exists() or path.suffix:
        return path
    if ref not in known:
        raise ConfigError(f"no {what} file or bundled {what} named {ref!r}{did_you_mean(ref, known, 0.4)} "
                          f"(bundled: {', '.join(known)})")
    return known[ref]
