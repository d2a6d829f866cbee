"""Sweep report: ``DIR/report.md`` plus PNG plots from ``DIR/sweep.json`` and ``DIR/runs.jsonl``.

The runs are re-aggregated with :func:`eadfa_cli.sweep.aggregate`. A bundled paper sweep
(``table4-saturation``, ``table5-strategies``, ``compare``) has a section registered under its
name (:func:`sweep_section`) that sets the paper's own numbers (``paper.toml``, SPEC §8) beside
ours and gives every claim a :class:`Verdict` computed from the runs -- holds / does not hold /
not evaluated (the sweep has no cell for it) -- with the figures it was computed from, and whether
the claim is the paper's or one of our own targets. Any other sweep gets a generic report: a
table of cells and plots per swept key.

Definitions used throughout (SPEC §7): *success* = the run reached the Target; *clean* = reached
with 0 contacts (a run that did not reach never counts as collision-free); *contacts* = static +
dynamic contact events of a run; travel time and path length are compared over reached runs only
(a timed-out run's time is the time limit, its length a fragment); average speed and minimum gap
over all runs. Means carry a 95 % Student-t CI, rates a 95 % Wilson interval.
"""

# importing a section module registers its section
from . import compare, gain_scan, sensitivity, table4, table5  # noqa: F401
from .verdicts import SECTIONS, Section, Verdict, sweep_section
from .writer import write_report

__all__ = ["SECTIONS", "Section", "Verdict", "sweep_section", "write_report"]
