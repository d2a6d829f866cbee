"""Run metrics: the run's own (SPEC §7, ``run.py``) and the metric plugins' (smoothness,
efficiency, safety and any installed; ``catalogue.py``), all computed from a run's record after
the loop. ``data.RunData`` is what a metric reads; ``smoothness``, ``efficiency`` and ``safety``
hold the built-in formulas (docs/metrics.md defines each)."""

from .data import MetricInfo, MissingRunData, RunData
from .run import CORE_METRICS, OUTCOMES, Contacts, RunMetrics, run_metrics

__all__ = ["CORE_METRICS", "OUTCOMES", "Contacts", "MetricInfo", "MissingRunData", "RunData", "RunMetrics",
           "run_metrics"]
