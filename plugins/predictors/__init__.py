"""How the rollouts foresee the moving squares: none, current, constant-velocity, growing."""

from . import builtin  # noqa: F401  (registers)
