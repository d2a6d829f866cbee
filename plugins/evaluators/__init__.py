"""DWA evaluation terms (SPEC §4): heading, safety, velocity."""

from . import terms  # noqa: F401  (registers)
