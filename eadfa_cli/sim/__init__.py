"""The fusion loop (SPEC §5) in named parts: ``loop.simulate`` drives the ``Stepper`` (decide,
record, move), the ``LocalGoalTracker`` (local goals, replans), the ``ProgressClocks``
(deadlock, no progress) and the ``ContactCounter``; ``metrics.run_metrics`` summarises the record.
It records every step and never plots (rendering reads the record)."""

from .loop import RunResult, simulate

__all__ = ["RunResult", "simulate"]
