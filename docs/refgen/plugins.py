"""The plugins page: the kinds and the built-in plugins of the registry, with their parameters
(and, for metrics, their outputs)."""

from __future__ import annotations

from .config import allowed, type_name
from .markdown import HEADER, code, docs, escape, table, toml

#: where a scenario chooses the plugins of each kind, and where their parameters go
CONFIGURED_BY = {
    "optimizer": "`global_planner.optimizers` names the chain; `global_planner.instances.NAME` gives an instance "
                 "its `plugin` and `params`",
    "evaluator": "`local_planner.weights`: plugin name -> weight (0 switches a term off)",
    "weighting": "`local_planner.weighting` names it; `local_planner.weighting_params` holds its parameters",
    "metric": "every metric plugin runs on every run; `[metrics]` has one table of parameters per plugin, "
              "`metrics.PLUGIN.KEY`",
    "predictor": "`local_planner.predictor` names it (unset: the one `local_planner.dynamic_obstacles` names); "
                 "`local_planner.predictor_params` holds its parameters",
    "recovery": "`recovery.behaviours` lists them in the order they are tried; `recovery.params.NAME` holds "
                "each one's parameters",
}
BUILTIN = "eadfa_plugins."  # the package of the plugins eadfa ships


def _base_class(kind: str) -> type:
    from eadfa_cli import plugin_api

    bases = [c for c in vars(plugin_api).values() if isinstance(c, type) and issubclass(c, plugin_api.Plugin)
             and c is not plugin_api.Plugin and c.plugin_kind == kind]
    return bases[0]


def _params(cls) -> list[str]:
    rows = []
    for name, f in cls.Params.model_fields.items():
        extra = f.json_schema_extra if isinstance(f.json_schema_extra, dict) else {}
        run = extra.get("from_run")
        default = f"the run's {code(run)}" if run and f.default is None else code(toml(f.default))
        rows.append([code(name), escape(type_name(f.annotation), cell=True), default, extra.get("unit", ""),
                     allowed(f), escape(f.description or "", cell=True)])
    if not rows:
        return ["No parameters.", ""]
    return table(["Parameter", "Type", "Default", "Unit", "Allowed", "Description"], rows)


def plugins_page() -> str:
    from eadfa_cli import registry

    builtin = {k: {n: c for n, c in t.items() if c.__module__.startswith(BUILTIN)}
               for k, t in registry.available().items()}
    missing = [k for k in builtin if k not in CONFIGURED_BY]
    if missing:
        raise SystemExit(f"docs/refgen/plugins.py: say in CONFIGURED_BY how a scenario uses the kind(s) {missing}")
    lines = [HEADER, "", "# Plugins", "",
             "The optimisers, the terms of the DWA objective, the safety weight, the metrics, the predictors of "
             "the moving obstacles and the recovery behaviours are plugins: "
             "classes registered under a kind and a name. This page lists the plugins eadfa ships. "
             "`eadfa plugins` lists every registered plugin, with those of installed packages (entry-point group "
             f"{code(registry.ENTRY_POINT_GROUP)}) and of the modules a scenario names in `plugins.modules`.", ""]
    lines += table(["Kind", "Built-in plugins", "Used by a scenario through"],
                   [[f"[{k}](#{k})", ", ".join(code(n) for n in t), CONFIGURED_BY[k]] for k, t in builtin.items()])
    for kind, plugins in builtin.items():
        lines += [f"## {kind}", "", *docs(_base_class(kind).__doc__)]
        for name, cls in plugins.items():
            lines += [f"### {kind} {code(name)}", "", escape(cls.summary, cell=False) + ".", "",
                      f"Class: {code(f'{cls.__module__}.{cls.__qualname__}')}", "", *_params(cls)]
            outputs = getattr(cls, "outputs", ())
            if outputs:
                lines += ["Outputs:", ""]
                lines += table(["Output", "Unit", "Definition", "Reference"],
                               [[code(o.name), o.unit, escape(o.definition, cell=True), escape(o.reference, cell=True)]
                                for o in outputs])
            if getattr(cls, "requires", ()):
                lines += ["Reads from the run: " + ", ".join(code(r) for r in cls.requires) + ".", ""]
    return "\n".join(lines).rstrip() + "\n"
