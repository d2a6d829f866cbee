"""Contact events (SPEC §7): entering collision, counted apart for static and moving obstacles."""

from __future__ import annotations

from collections.abc import Callable

from ..metrics import Contacts


class ContactCounter:
    """Counts a contact when a gap drops to <= 0 from above; staying in contact is one event."""

    def __init__(self, moving_threshold: float):
        self.moving_threshold = moving_threshold
        self.counts = Contacts()
        self.touching = {"static": False, "dynamic": False}

    @property
    def in_contact(self) -> bool:
        return self.touching["static"] or self.touching["dynamic"]

    def update(self, t: float, x: float, y: float, v: float, gap_static: float, gap_dynamic: float,
               touched: Callable[[], str | None] | None = None) -> list[dict]:
        """The robot at (x, y) moving at v after the step ending at time t: the new events.
        ``touched``: names the moving obstacle a new dynamic contact is with (its ``obstacle``)."""
        events = []
        c = self.counts
        for kind, gap in (("static", gap_static), ("dynamic", gap_dynamic)):
            now = gap <= 0.0
            if now and not self.touching[kind]:
                ev = {"t": t, "kind": kind, "x": x, "y": y, "v": v, "gap": gap}
                if kind == "static":
                    c = Contacts(c.static + 1, c.dynamic, c.dynamic_moving, c.dynamic_standing)
                else:
                    moving = v >= self.moving_threshold
                    c = Contacts(c.static, c.dynamic + 1, c.dynamic_moving + moving, c.dynamic_standing + (not moving))
                    ev["robot"] = "moving" if moving else "standing"
                    name = touched() if touched is not None else None
                    if name is not None:
                        ev["obstacle"] = name
                events.append(ev)
            self.touching[kind] = now
        self.counts = c
        return events
