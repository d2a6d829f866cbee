"""The plugin registry: ``@register(kind, name)``, ``get``, ``available``; entry-point discovery.

Plugins are classes. A module becomes a plugin provider by being named in the entry-point group
``eadfa.plugins`` of any installed distribution (eadfa's own built-ins use that same group) or by
being listed explicitly in a config's ``plugins.modules``. Importing such a module runs its
``@register`` decorators. Nothing else is imported: no path scanning, no eval.
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Callable, Iterable

from .errors import PluginError

ENTRY_POINT_GROUP = "eadfa.plugins"
KINDS = ("optimizer", "evaluator", "weighting", "metric", "predictor", "recovery")

_REGISTRY: dict[str, dict[str, type]] = {k: {} for k in KINDS}
_discovered = False


def register(kind: str, name: str) -> Callable[[type], type]:
    """Class decorator: register ``cls`` as plugin ``name`` of ``kind``. Duplicates are refused."""
    if kind not in _REGISTRY:
        raise PluginError(f"unknown plugin kind {kind!r} (kinds: {', '.join(KINDS)})")

    def deco(cls: type) -> type:
        existing = _REGISTRY[kind].get(name)
        if existing is not None and existing is not cls:
            raise PluginError(
                f"{kind} plugin {name!r} is already registered by "
                f"{existing.__module__}.{existing.__qualname__}"
            )
        cls.plugin_kind = kind
        cls.plugin_name = name
        _REGISTRY[kind][name] = cls
        return cls

    return deco


def unregister(kind: str, name: str) -> None:
    """Remove a plugin (tests and interactive use)."""
    _REGISTRY[kind].pop(name, None)


def discover(extra_modules: Iterable[str] = ()) -> None:
    """Import every entry point of ``eadfa.plugins`` once, then any explicitly named modules."""
    global _discovered
    if not _discovered:
        from importlib.metadata import entry_points

        for ep in entry_points(group=ENTRY_POINT_GROUP):
            try:
                obj = ep.load()
            except Exception as exc:  # a broken third-party plugin must not break the tool
                raise PluginError(f"entry point {ep.name!r} ({ep.value}) failed to load: {exc}") from exc
            _register_loaded(obj)
        _discovered = True
    for mod in extra_modules:
        try:
            importlib.import_module(mod)
        except ImportError as exc:
            raise PluginError(f"plugin module {mod!r} cannot be imported: {exc}", source="plugins.modules") from exc


def _register_loaded(obj: object) -> None:
    # An entry point may name a module (its decorators registered it) or a class with kind/name.
    kind = getattr(obj, "plugin_kind", None)
    name = getattr(obj, "plugin_name", None)
    if isinstance(obj, type) and kind and name and _REGISTRY.get(kind, {}).get(name) is not obj:
        register(kind, name)(obj)


def get(kind: str, name: str) -> type:
    """The plugin class; unknown names answer with the closest registered names."""
    discover()
    table = _REGISTRY.get(kind)
    if table is None:
        raise PluginError(f"unknown plugin kind {kind!r} (kinds: {', '.join(KINDS)})")
    try:
        return table[name]
    except KeyError:
        close = difflib.get_close_matches(name, list(table), n=3, cutoff=0.5)
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        known = ", ".join(sorted(table)) or "none"
        raise PluginError(f"unknown {kind} plugin {name!r}{hint} (available: {known})") from None


def available(kind: str | None = None) -> dict[str, dict[str, type]]:
    """``{kind: {name: cls}}`` of every registered plugin, sorted by name."""
    discover()
    kinds = [kind] if kind else list(KINDS)
    return {k: dict(sorted(_REGISTRY[k].items())) for k in kinds}
