"""Event fan-out to websocket clients: one mailbox per client, so a slow client drops only its
own frames. State is latest-wins; job, e-stop and executor events are never dropped, and a client
so far behind that they pile up past a bound is disconnected instead (it reconnects and re-reads
the jobs); the rest is bounded. No client can make the publishing thread wait or the server's
memory grow without bound."""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import threading
from collections import deque
from collections.abc import Callable
from typing import Any

log = logging.getLogger(__name__)

Event = dict[str, Any]
Encoded = str  # an event as its JSON text: encoded once, however many clients receive it

# base: the pose and tracking error at 10 Hz; a slow client skips samples, not the latest.
LATEST_WINS = frozenset({"state", "base"})
# What a reloaded page needs to redraw a job's feed; the rest (state, deltas) is live-only.
HISTORY_TYPES = frozenset({"announce", "log", "error", "executor", "done"})
HISTORY_PER_JOB = 500
HISTORY_JOBS = 50
# Rare and meant for people: a slow client's flood of deltas must never push these out
# (executor: pauses and resumes, the watchdog's protective stop among them).
CRITICAL = frozenset({"job", "estop", "announce", "log", "error", "executor", "done", "safety"})
MAX_CRITICAL = 1024  # undelivered never-dropped events before a client counts as gone


def _plain(value: Any) -> Any:
    """numpy arrays and scalars as JSON values (anything else is a bug: TypeError)."""
    tolist = getattr(value, "tolist", None)
    if callable(tolist):
        return tolist()
    raise TypeError(f"{type(value).__name__} is not JSON-serialisable")


class MailboxOverflow(Exception):
    """A client fell so far behind that events it must not miss would have been dropped."""


class Mailbox:
    """Thread-safe per-client queue that wakes one asyncio consumer."""

    def __init__(self, loop: asyncio.AbstractEventLoop, maxlen: int = 256) -> None:
        self._loop = loop
        self._lock = threading.Lock()
        self._latest: dict[str, Encoded] = {}
        self._critical: deque[Encoded] = deque()
        self._normal: deque[Encoded] = deque(maxlen=maxlen)
        self._wake = asyncio.Event()
        self.dropped = 0
        self.closed = False
        self.overflowed = False  # set once MAX_CRITICAL piled up: the handler disconnects it

    def put(self, kind: str, event: Encoded) -> None:
        """Called from any thread; never blocks."""
        with self._lock:
            if kind in LATEST_WINS:
                self.dropped += kind in self._latest
                self._latest[kind] = event
            elif kind in CRITICAL:
                if len(self._critical) >= MAX_CRITICAL:
                    self.overflowed = True
                    self.dropped += 1
                else:
                    self._critical.append(event)
            else:
                if len(self._normal) == self._normal.maxlen:
                    self.dropped += 1
                self._normal.append(event)
        self._loop.call_soon_threadsafe(self._wake.set)

    def pending(self) -> int:
        """Events waiting for this client (what a slow reader costs the server)."""
        with self._lock:
            return len(self._critical) + len(self._normal) + len(self._latest)

    def _drain(self) -> list[Encoded]:
        with self._lock:
            out = list(self._critical) + list(self._normal) + list(self._latest.values())
            self._critical.clear()
            self._normal.clear()
            self._latest.clear()
            self._wake.clear()
        return out

    async def get_batch(self) -> list[Encoded]:
        """Wait for at least one event, then return everything pending, in order of urgency."""
        while True:
            if self.overflowed:
                raise MailboxOverflow(f"client fell more than {MAX_CRITICAL} events behind")
            batch = self._drain()
            if batch:
                return batch
            await self._wake.wait()


class EventHub:
    """Broadcasts events from the runtime thread to every subscribed mailbox."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._boxes: list[Mailbox] = []
        # job id -> its recent discrete events (bounded; the oldest job is forgotten first).
        self._history: dict[int, deque[Event]] = {}
        # Called with every published event, on the publishing thread; must never block
        # (the recorder's tap queues it).
        self._taps: list[Callable[[str, float, Any], None]] = []
        self._safety_seq: int | None = None  # the last `safety` event's SafetyStatus.seq

    def add_tap(self, tap: Callable[[str, float, Any], None]) -> None:
        self._taps.append(tap)

    def subscribe(self, loop: asyncio.AbstractEventLoop) -> Mailbox:
        box = Mailbox(loop)
        with self._lock:
            self._boxes.append(box)
        return box

    def unsubscribe(self, box: Mailbox) -> None:
        box.closed = True
        with self._lock:
            if box in self._boxes:
                self._boxes.remove(box)

    @property
    def clients(self) -> int:
        with self._lock:
            return len(self._boxes)

    def history(self, job_id: int, limit: int | None = None) -> list[Event]:
        """The job's recent announce/log/error/executor/done events, oldest first."""
        with self._lock:
            items = list(self._history.get(job_id, ()))
        return items[-limit:] if limit is not None else items

    def _record(self, event: Event) -> None:
        job_id = event["data"].get("job_id") if isinstance(event["data"], dict) else None
        if not isinstance(job_id, int):
            return
        log = self._history.get(job_id)
        if log is None:
            while len(self._history) >= HISTORY_JOBS:
                del self._history[next(iter(self._history))]
            log = self._history[job_id] = deque(maxlen=HISTORY_PER_JOB)
        log.append(event)

    def publish(self, kind: str, t: float, data: Any) -> None:
        if kind == "state":
            self._publish_safety_change(t, data)
        with self._lock:
            if kind in HISTORY_TYPES:
                self._record({"type": kind, "t": t, "data": data})
            boxes = list(self._boxes)
        for tap in self._taps:
            try:
                tap(kind, t, data)
            except Exception:  # a recorder bug must never reach the robot's loop
                log.exception("event tap failed on %r", kind)
        if not boxes:
            return
        try:
            text = json.dumps({"type": kind, "t": t, "data": data}, default=_plain)
        except (TypeError, ValueError):  # a bug in what was published: never the robot's loop
            log.exception("event %r could not be encoded as JSON; dropped", kind)
            return
        for box in boxes:
            # RuntimeError: the client's event loop is gone; its handler will unsubscribe.
            with contextlib.suppress(RuntimeError):
                box.put(kind, text)

    def _publish_safety_change(self, t: float, state: Any) -> None:
        """The `safety` stream: derived from the published state, one event whenever the
        safety layer's status changed (its `seq`: state, or the arm's limit), so every client
        and the recording see each protective stop, warning and arm limit, and its lifting."""
        safety = safety_of(state)
        if safety is None or safety.get("seq") == self._safety_seq:
            return
        self._safety_seq = safety.get("seq")
        self.publish("safety", t, safety)


def safety_of(state: Any) -> dict[str, Any] | None:
    """The `safety` entry of a published state (None for a robot without a safety layer)."""
    if not isinstance(state, dict):
        return None
    safety = state.get("safety")
    return safety if isinstance(safety, dict) else None
