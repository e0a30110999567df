"""Clocks: the executor reads simulated time from any object with ``now()``."""

from __future__ import annotations

from typing import Protocol

from behaviors._status import BehaviorError


class Clock(Protocol):
    """Simulated seconds; the runtime passes the World's clock."""

    def now(self) -> float: ...


class ManualClock:
    """Simulated time that moves only when told to (tests, and ``execute()``)."""

    def __init__(self, t: float = 0.0) -> None:
        self.t = float(t)

    def now(self) -> float:
        return self.t

    def advance(self, dt_s: float) -> float:
        if not dt_s >= 0:
            raise BehaviorError(f"ManualClock.advance: dt_s must be >= 0, got {dt_s!r}")
        self.t += dt_s
        return self.t

    def set(self, t: float) -> None:
        self.t = float(t)
