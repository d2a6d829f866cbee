"""What the config models share: the base model (unknown keys refused, no NaN, no booleans read
as numbers) and the ranges that keep a run bounded."""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, field_validator


def _known(name: str, complaint) -> str:
    """``name`` if ``complaint(name)`` finds nothing wrong with it, else that complaint as the error."""
    problem = complaint(name)
    if problem:
        raise ValueError(problem)
    return name


_NUMBERS = (int, float, int | None, float | None)
#: ranges that keep a run's memory and time bounded: distances (m), times (s), speeds (m/s)
FAR, LONG, FAST = 1e6, 1e6, 1000.0
MAX_MAP_CELLS = 1_000_000_000
#: control steps of a run (sim.max_time / local_planner.dt) and rollout steps of a control step
#: (candidates x predict_time / dt): beyond these a run could not finish in any reasonable time
MAX_RUN_STEPS = 1_000_000
MAX_ROLLOUT_WORK = 50_000_000


def _coordinates(points, what: str, limit: float = FAR):
    """Finite coordinates within +-``limit`` m (a map is never wider: the memory guard)."""
    for p in points:
        for c in p:
            if not math.isfinite(c) or abs(c) > limit:
                raise ValueError(f"{what} coordinates must be finite numbers within +-{limit:g}, got {c!r}")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_default=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_boolean_numbers(cls, v, info):
        """``true`` is not a number (pydantic would read it as 1)."""
        if isinstance(v, bool) and cls.model_fields[info.field_name].annotation in _NUMBERS:
            raise ValueError("expected a number, got a boolean")
        return v
