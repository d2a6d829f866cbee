"""Typed errors. Each carries the exit code the CLI returns and a one-line message.

Exit codes (also in the README):
    0  success
    1  internal error (a bug: please report it)
    2  usage, config or input error (bad file, bad key, start in a wall, unknown plugin, ...)
    3  planned but failed: no path exists / the run did not reach the Target
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_INPUT = 2
EXIT_FAILED = 3


class EadfaWarning(UserWarning):
    """Something the user should know about their input that does not stop the command (the CLI
    prints it as one ``eadfa: warning:`` line on stderr)."""


class EadfaError(Exception):
    """Base of every error the CLI reports as one line (never a traceback)."""

    exit_code = EXIT_INPUT

    def __init__(self, message: str, *, source: str | None = None):
        self.source = source
        super().__init__(f"{source}: {message}" if source else message)


class ConfigError(EadfaError):
    """A config file or --set override is malformed or fails validation."""


class MapError(EadfaError):
    """A map file cannot be read or is malformed."""


class PluginError(EadfaError):
    """Unknown plugin, duplicate registration, or bad plugin parameters."""


class InputFileError(EadfaError):
    """A file is missing, unreadable, a directory, or an output path cannot be written."""


class PlanningError(EadfaError):
    """Start/goal invalid for the map (outside, blocked)."""


class StartInvalid(PlanningError):
    pass


class GoalInvalid(PlanningError):
    pass


class NoPathFound(PlanningError):
    """Start and goal are valid but not connected."""

    exit_code = EXIT_FAILED
