"""Recovery behaviours (Nav2's spin / backup / wait, and ours): rotate, backup, wait, replan, retreat."""

from . import builtin  # noqa: F401  (registers)
