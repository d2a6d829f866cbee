"""``write_report``: read a sweep folder, write its ``report.md`` and plots."""

from __future__ import annotations

import hashlib
import json
import platform
from importlib import metadata
from pathlib import Path

from ..errors import InputFileError
from ..io import atomic_write_text, finite_json
from ..render.tables import text_table
from ..sweep import SweepConfig, cells, parse_runs, run_specs
from .cells import summarise_cells
from .generic import cells_table, generic_plots
from .metrics import metrics_section
from .verdicts import SECTIONS, Section, verdict_summary

DEFINITIONS = (
    "Definitions: *reached* = the run reached the Target; *clean* = reached with 0 contacts (a run that "
    "did not reach never counts as collision-free); *contacts* = static + dynamic contact events; "
    "length, travel time, compute time and average speed are means over the runs that reached the Target; "
    "the closest gap is the minimum over a cell's runs. ± is the 95 % Student-t CI of the mean; rate error "
    "bars in the plots are 95 % Wilson intervals. The smoothness, efficiency and safety metrics (section "
    "Metrics) are computed from each run's trajectory after the run; `eadfa metrics --list` defines them."
)


VERDICT_RULES = (
    "How a claim is judged (`eadfa_cli/report/judge.py`; the claims are data, `eadfa_cli/report/claims.toml`): "
    "two cells, or an order of cells, by Welch's t-test of the difference of their means at alpha = 0.05 "
    "(no significant difference: *indistinguishable*; identical cells are the same runs and indistinguishable); "
    "a mean against a bound by the one-sample t-test; \"no collision\", \"every run\", \"never\" on the exact "
    "counts (one run refutes them). Means are over the runs that reached the Target for length, times, speed "
    "and the excess over the global path, over all runs for contacts and outcomes. A cell whose seeds all "
    "gave the same run counts as one run (n = 1); a verdict on fewer than 10 runs says so."
)


def sweep_commit(out_dir: Path) -> str | None:
    """The source commit ``sweep.json`` recorded (None: not recorded, or not a git checkout)."""
    try:
        meta = json.loads((Path(out_dir) / "sweep.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return meta.get("commit") if isinstance(meta, dict) and isinstance(meta.get("commit"), str) else None


def read_sweep_folder(out_dir: Path) -> tuple[SweepConfig, list[dict]]:
    """The sweep config of ``sweep.json`` and the records of ``runs.jsonl`` (the last line of a run
    wins; a torn last line is skipped, never cut: the report only reads)."""
    meta_path, runs_path = out_dir / "sweep.json", out_dir / "runs.jsonl"
    for p in (meta_path, runs_path):
        if not p.is_file():
            raise InputFileError("not found: is this a sweep output folder?", source=str(p))
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
        sw = SweepConfig.model_validate(meta["sweep"] if "sweep" in meta else meta)
    except (ValueError, KeyError, TypeError) as exc:
        raise InputFileError(f"not a sweep config: {exc}".splitlines()[0], source=str(meta_path)) from None
    return sw, list(parse_runs(runs_path.read_bytes())[0].values())


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:  # pragma: no cover - every one is a dependency
        return "?"


def _header(sw: SweepConfig, records: list[dict], expected: int, cells_with_runs: int,
            commit: str | None = None) -> list[str]:
    """The sweep's identity: what was swept, which runs exist, which versions wrote them."""
    from .. import __version__

    dump = sw.model_dump(mode="json")
    sweep_hash = hashlib.sha256(json.dumps(dump, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]
    seeds = sorted({int(r["seed"]) for r in records if "seed" in r})
    versions = sorted({str(r["version"]) for r in records if r.get("version")})
    hashes = sorted({str(r["config_hash"]) for r in records if r.get("config_hash")})
    n_errors = sum(1 for r in records if r.get("error"))
    seed_range = f"{sw.seed} … {sw.seed + sw.runs - 1}"
    if seeds:
        recorded = ", ".join(map(str, seeds)) if len(seeds) <= 12 else f"{seeds[0]} … {seeds[-1]}"
        seed_text = f"{seed_range} (recorded: {recorded})"
    else:
        seed_text = f"{seed_range} (none recorded)"
    lines = [f"# Sweep report: {sw.name}", ""]
    if sw.description:
        lines += [sw.description, ""]
    lines += ["## Sweep", ""]
    lines += text_table(["item", "value"], [
        ["scenarios", ", ".join(sw.scenarios)],
        ["planners", ", ".join(sw.planners)],
        ["cells", f"{len(cells(sw))} ({cells_with_runs} with runs)"],
        ["runs per cell", str(sw.runs)],
        ["runs", f"{len(records)} recorded of {expected} expected" + (f", {n_errors} errors" if n_errors else "")],
        ["seeds", seed_text],
        ["base", ", ".join(f"`{k}={json.dumps(v)}`" for k, v in sw.base.items()) or "—"],
        ["grid", ", ".join(f"`{k}` ∈ {json.dumps(v)}" for k, v in sw.grid.items()) or "—"],
        ["zip", ", ".join(f"`{k}` = {json.dumps(v)}" for k, v in sw.zip.items()) or "—"],
        ["sweep config sha256[:16]", f"`{sweep_hash}`"],
        ["eadfa version of the runs", ", ".join(versions) or "—"],
        ["source commit of the sweep", f"`{commit}`" if commit else "— (not a git checkout)"],
        ["run config hashes", f"{len(hashes)} distinct (per cell in the cells table)"],
        ["report written by", f"eadfa {__version__}, Python {platform.python_version()}, "
                              f"numpy {_version('numpy')}, numba {_version('numba')}, "
                              f"matplotlib {_version('matplotlib')}"],
    ])
    lines.append("")
    return lines


def write_report(out_dir: Path, metrics: list[str] | None = None) -> Path:
    """Write ``out_dir/report.md`` and its PNG plots from ``sweep.json`` + ``runs.jsonl``; return the path.

    A sweep whose name has a registered section (the bundled paper sweeps) gets the paper's
    numbers beside ours and the verdicts; any other sweep the generic plots. Every report ends
    with the metrics per cell: ``metrics`` (names) in one table, else a table per metric plugin."""
    out_dir = Path(out_dir)
    sw, records = read_sweep_folder(out_dir)
    wanted = {s.run_id for s in run_specs(sw)}
    foreign = [r for r in records if r["run_id"] not in wanted]
    records = [r for r in records if r["run_id"] in wanted]
    sums = summarise_cells(records, sw)

    lines = _header(sw, records, len(wanted), len(sums), sweep_commit(out_dir))
    if len(records) < len(wanted):
        lines += [f"**Incomplete sweep:** {len(wanted) - len(records)} runs missing "
                  "(continue it with `--resume`).", ""]
    if foreign:
        lines += [f"{len(foreign)} records in runs.jsonl belong to no run of this sweep config and are ignored.",
                  ""]
    config = json.dumps(sw.model_dump(mode="json"), indent=2)
    lines += ["Sweep config (`sweep.json`):", "", "```json", config, "```", ""]
    lines += [DEFINITIONS, ""]

    writer = SECTIONS.get(sw.name)
    section = writer(sums, sw, out_dir) if writer else Section(plots=generic_plots(out_dir, sums, sw))
    if section.verdicts:  # the headline first: the paper's claims only, our own targets apart
        at = lines.index("## Sweep")
        lines[at:at] = ["## Verdicts in short", "", *verdict_summary(section.verdicts), "",
                      "Every verdict, with its figures and, when it does not hold, why: "
                      "[Verdicts](#verdicts-computed-from-the-runs); as data: `verdicts.json`.", ""]
    lines += section.lines
    if section.verdicts:
        lines += ["## Verdicts (computed from the runs)", "", VERDICT_RULES, "", *verdict_summary(section.verdicts), ""]
        for source, title in (("paper", "### The paper's claims"), ("ours", "### Our own targets")):
            mine = [v for v in section.verdicts if v.source == source]
            if mine:
                lines += [title, "", *(v.line() for v in mine), ""]
        atomic_write_text(out_dir / "verdicts.json",
                          finite_json([v.as_json() for v in section.verdicts], indent=1, ensure_ascii=False) + "\n",
                          "report")
    lines += ["## Cells", "", *cells_table(sums, sw), ""]
    lines += metrics_section(sums, sw, metrics)
    if section.plots:
        lines += ["## Plots", ""]
        for name, title in section.plots:
            lines += [f"![{title}]({name})", ""]
    path = out_dir / "report.md"
    atomic_write_text(path, "\n".join(lines).rstrip() + "\n", "report")
    return path
