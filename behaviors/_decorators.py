"""Decorators wrapping one behavior: Invert, Loop, Repeat, Timeout, ForceSuccess, Announce, Log."""

from __future__ import annotations

import math
from typing import Any

from behaviors._core import Node, check_node
from behaviors._status import FAILURE, RUNNING, STATUS_NAMES, SUCCESS, BehaviorError, Status


def _count(value: object, what: str, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(
            f"{where}: {what} must be an int >= 1, got {type(value).__name__} {value!r}"
        )
    if value < 1:
        raise BehaviorError(f"{where}: {what} must be an int >= 1, got {value}")
    return value


def _seconds(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"{where}: seconds must be a number > 0, got {type(value).__name__}")
    if not (math.isfinite(value) and value > 0):
        raise BehaviorError(f"{where}: seconds must be a finite number > 0, got {value!r}")
    return float(value)


class Decorator(Node):
    """Wraps one child and changes how it runs or what it reports."""

    __slots__ = ("child",)
    child_attrs = ("child",)

    def __init__(self, child: Node, name: str | None = None) -> None:
        check_node(child, f"{type(self).__name__}()")
        super().__init__(name)
        self.child = child
        self._kids = (child,)
        child.parent = self
        self._clear()

    def _keep_name(self) -> str | None:
        return self.name if self._named else None


class Invert(Decorator):
    """``~a``: success becomes failure and failure success."""

    __slots__ = ()
    kind = "Invert"

    def copy(self) -> Invert:
        return Invert(self.child.copy(), self._keep_name())

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        s = self.child._tick()
        if s is SUCCESS:
            return self._fail()
        return self._report(SUCCESS if s is FAILURE else RUNNING)

    def _child_failure_fatal(self, child: Node) -> bool:
        return False


class ForceSuccess(Decorator):
    """Run the child to completion and succeed whatever it reported."""

    __slots__ = ()
    kind = "ForceSuccess"

    def copy(self) -> ForceSuccess:
        return ForceSuccess(self.child.copy(), self._keep_name())

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        s = self.child._tick()
        return self._report(RUNNING if s is RUNNING else SUCCESS)

    def _child_failure_fatal(self, child: Node) -> bool:
        return False


class Loop(Decorator):
    """Re-run the child until it succeeds; fail after ``max_attempts`` failures (None: never).

    One attempt per tick at most: after a failed attempt Loop reports RUNNING and restarts the
    child on the next tick, so an always-failing instant leaf can't spin the tick forever.
    """

    __slots__ = ("_active", "attempts", "max_attempts")
    kind = "Loop"

    def __init__(
        self, child: Node, max_attempts: int | None = None, name: str | None = None
    ) -> None:
        if max_attempts is not None:
            _count(max_attempts, "max_attempts", "Loop()")
        self.max_attempts = max_attempts
        self.attempts = 0  # failed attempts in the current (or last) run
        super().__init__(child, name)

    def copy(self) -> Loop:
        return Loop(self.child.copy(), self.max_attempts, self._keep_name())

    def params(self) -> dict[str, Any]:
        return {"max_attempts": self.max_attempts, "attempts": self.attempts}

    def _clear(self) -> None:
        self._active = False

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        if not self._active:
            self._active = True
            self.attempts = 0
        s = self.child._tick()
        if s is RUNNING:
            return self._report(RUNNING)
        if s is SUCCESS:
            self._active = False
            return self._report(SUCCESS)
        self.attempts += 1
        if self.max_attempts is not None and self.attempts >= self.max_attempts:
            self._active = False
            return self._report(FAILURE)
        return self._report(RUNNING)

    def _child_failure_fatal(self, child: Node) -> bool:
        return self.max_attempts is not None and self.attempts + 1 >= self.max_attempts


class Repeat(Decorator):
    """Run the child ``times`` times in a row (one run per tick at most); fail on a failure."""

    __slots__ = ("_active", "count", "times")
    kind = "Repeat"

    def __init__(self, child: Node, times: int, name: str | None = None) -> None:
        self.times = _count(times, "times", "Repeat()")
        self.count = 0  # successful runs in the current (or last) run
        super().__init__(child, name)

    def copy(self) -> Repeat:
        return Repeat(self.child.copy(), self.times, self._keep_name())

    def params(self) -> dict[str, Any]:
        return {"times": self.times, "count": self.count}

    def _clear(self) -> None:
        self._active = False

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        if not self._active:
            self._active = True
            self.count = 0
        s = self.child._tick()
        if s is RUNNING:
            return self._report(RUNNING)
        if s is FAILURE:
            self._active = False
            return self._report(FAILURE)
        self.count += 1
        if self.count >= self.times:
            self._active = False
            return self._report(SUCCESS)
        return self._report(RUNNING)


class Timeout(Decorator):
    """Fail, halting the child, once it has run ``seconds`` of simulated time without finishing.

    The deadline is checked before the child is ticked, so the child never runs past it.
    """

    __slots__ = ("_start", "seconds")
    kind = "Timeout"

    def __init__(self, child: Node, seconds: float, name: str | None = None) -> None:
        self.seconds = _seconds(seconds, "Timeout()")
        super().__init__(child, name)

    def copy(self) -> Timeout:
        return Timeout(self.child.copy(), self.seconds, self._keep_name())

    def params(self) -> dict[str, Any]:
        return {"seconds": self.seconds}

    def _clear(self) -> None:
        self._start: float | None = None

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        ctx = self._ctx
        assert ctx is not None
        now = ctx.t
        if self._start is None:
            self._start = now
        elif now - self._start >= self.seconds - 1e-9:  # 1e-9: clocks built by adding 0.02 steps
            self.child._halt(reset=False)
            self._start = None
            self.error = {
                "path": self.path(),
                "type": "Timeout",
                "message": f"{self.child.name!r} still running after {self.seconds:g} s",
                "t": now,
            }
            ctx.emit("error", {"id": self.id, **self.error})
            return self._fail()
        s = self.child._tick()
        if s is not RUNNING:
            self._start = None
        return self._report(s)


class Announce(Decorator):
    """Emit one ``announce`` event (``message``) each time the child starts, then run it."""

    __slots__ = ("_active", "message")
    kind = "Announce"

    def __init__(self, child: Node, message: str, name: str | None = None) -> None:
        if not isinstance(message, str):
            raise TypeError(f"Announce(): message must be a str, got {type(message).__name__}")
        self.message = message
        super().__init__(child, name)

    def copy(self) -> Announce:
        return Announce(self.child.copy(), self.message, self._keep_name())

    def params(self) -> dict[str, Any]:
        return {"message": self.message}

    def _clear(self) -> None:
        self._active = False

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        if not self._active:
            self._active = True  # set first: a pause inside the child must not re-announce
            ctx = self._ctx
            if ctx is not None:
                ctx.emit("announce", {"id": self.id, "message": self.message})
        s = self.child._tick()
        if s is not RUNNING:
            self._active = False
        return self._report(s)


class Log(Decorator):
    """Record a ``log`` event when the child starts and when it finishes (with its status)."""

    __slots__ = ("_active", "message")
    kind = "Log"

    def __init__(self, child: Node, message: str | None = None, name: str | None = None) -> None:
        if message is not None and not isinstance(message, str):
            raise TypeError(f"Log(): message must be a str or None, got {type(message).__name__}")
        self.message = message
        super().__init__(child, name)

    def copy(self) -> Log:
        return Log(self.child.copy(), self.message, self._keep_name())

    def params(self) -> dict[str, Any]:
        return {"message": self.message}

    def _clear(self) -> None:
        self._active = False

    def _record(self, phase: str, status: Status) -> None:
        ctx = self._ctx
        if ctx is not None:
            ctx.emit(
                "log",
                {
                    "id": self.id,
                    "name": self.child.name,
                    "message": self.message,
                    "phase": phase,
                    "status": STATUS_NAMES[status],
                },
            )

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        if not self._active:
            self._active = True
            self._record("start", RUNNING)
        s = self.child._tick()
        if s is not RUNNING:
            self._active = False
            self._record("finish", s)
        return self._report(s)
