"""Event fan-out to websocket clients: one mailbox per client, so a slow client drops only its
own frames. State is latest-wins; job and e-stop events are never dropped; the rest is bounded."""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections import deque
from typing import Any

Event = dict[str, Any]

LATEST_WINS = frozenset({"state"})
# What a reloaded page needs to redraw a job's feed; the rest (state, deltas) is live-only.
HISTORY_TYPES = frozenset({"announce", "log", "error", "executor", "done"})
HISTORY_PER_JOB = 500
HISTORY_JOBS = 50
# Rare and meant for people: a slow client's flood of deltas must never push these out.
CRITICAL = frozenset({"job", "estop", "announce", "log", "error", "executor", "done"})
EVENT_TYPES = ("state", "tree", "tree_delta", "job", "announce", "log", "estop", "error")


class Mailbox:
    """Thread-safe per-client queue that wakes one asyncio consumer."""

    def __init__(self, loop: asyncio.AbstractEventLoop, maxlen: int = 256) -> None:
        self._loop = loop
        self._lock = threading.Lock()
        self._latest: dict[str, Event] = {}
        self._critical: deque[Event] = deque()
        self._normal: deque[Event] = deque(maxlen=maxlen)
        self._wake = asyncio.Event()
        self.dropped = 0
        self.closed = False

    def put(self, event: Event) -> None:
        """Called from any thread; never blocks."""
        kind = event["type"]
        with self._lock:
            if kind in LATEST_WINS:
                self.dropped += kind in self._latest
                self._latest[kind] = event
            elif kind in CRITICAL:
                self._critical.append(event)
            else:
                if len(self._normal) == self._normal.maxlen:
                    self.dropped += 1
                self._normal.append(event)
        self._loop.call_soon_threadsafe(self._wake.set)

    def _drain(self) -> list[Event]:
        with self._lock:
            out = list(self._critical) + list(self._normal) + list(self._latest.values())
            self._critical.clear()
            self._normal.clear()
            self._latest.clear()
            self._wake.clear()
        return out

    async def get_batch(self) -> list[Event]:
        """Wait for at least one event, then return everything pending, in order of urgency."""
        while True:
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
        event = {"type": kind, "t": t, "data": data}
        with self._lock:
            if kind in HISTORY_TYPES:
                self._record(event)
            boxes = list(self._boxes)
        for box in boxes:
            # RuntimeError: the client's event loop is gone; its handler will unsubscribe.
            with contextlib.suppress(RuntimeError):
                box.put(event)
