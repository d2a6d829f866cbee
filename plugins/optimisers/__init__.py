"""Global-path optimisers: the paper's three stages, line-of-sight shortcutting, and none."""

from . import line_of_sight, none, redundant_deletion, relaxation  # noqa: F401  (registers)
