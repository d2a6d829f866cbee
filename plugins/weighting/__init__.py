"""Safety-weight strategies (SPEC §4.4): fixed and adaptive-1/2/3."""

from . import strategies  # noqa: F401  (registers)
