"""Run metrics beyond SPEC §7 (docs/metrics.md): smoothness, efficiency, safety."""

from . import efficiency, safety, smoothness  # noqa: F401  (registers)
