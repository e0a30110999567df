"""Events for observers: a shared transition log plus bounded per-subscriber queues.

The tick never does per-subscriber work for status deltas: it appends to one ring buffer of
transitions, and each subscription reads from it with its own cursor when drained. Only rare,
discrete events (announce, log, error, executor, done, tree) are pushed into subscriber queues.
"""

from __future__ import annotations

import itertools
import logging
import threading
from collections import deque
from collections.abc import Callable
from typing import Any

from behaviors._context import Context
from behaviors._status import STATUS_NAMES, BehaviorError, Delta

log = logging.getLogger("behaviors")

Event = dict[str, Any]


class Subscription:
    """Events ``{type, t, data}`` for one consumer (a websocket, a log writer, a test).

    Types: ``tree`` (full structure with statuses; first, and on every structure change),
    ``tree_delta`` (``{version, changes: [[id, status, t], ...]}``, one per tick that changed
    something), ``announce``, ``log``, ``error``, ``executor`` (paused/running) and ``done``.

    Deltas are latest-wins: a consumer that falls further behind than the executor's transition
    history gets a fresh ``tree`` snapshot instead (``resyncs`` counts these). Discrete events
    are queued, at most ``maxsize``; when full, a queued ``tree`` goes first (also answered by a
    fresh snapshot), else the oldest event is dropped and ``dropped`` counts it.
    """

    def __init__(
        self, hub: EventHub, maxsize: int, notify: Callable[[], object] | None, flatten: bool
    ) -> None:
        self._hub = hub
        self.maxsize = maxsize
        self.flatten = flatten
        self._notify = notify
        self._queue: deque[tuple[int, Event]] = deque()  # (transition seq when emitted, event)
        self._cursor = hub.seq  # next transition this consumer has not seen
        self._version = hub.ctx.version
        self._ready = threading.Event()
        self._woken = False
        self._resync = False
        self.dropped = 0
        self.resyncs = 0
        self.closed = False

    def push(self, seq: int, event: Event) -> None:
        """Called by the hub, under the tree lock, from the ticking thread."""
        queue = self._queue
        if len(queue) >= self.maxsize:
            trees = [i for i, (_, e) in enumerate(queue) if e["type"] == "tree"]
            if trees:
                del queue[trees[0]]
                self._need_resync()
            else:
                queue.popleft()
                self.dropped += 1
        queue.append((seq, event))
        self.wake()

    def wake(self) -> None:
        if not self._woken:  # once per drain: set() takes a condition lock, notify may be costly
            self._woken = True
            self._ready.set()
            if self._notify is not None:
                self._notify()

    def _need_resync(self) -> None:
        if not self._resync:
            self._resync = True
            self.resyncs += 1

    def drain(self) -> list[Event]:
        """Everything new since the last drain, oldest first (non-blocking)."""
        hub = self._hub
        with hub.lock:  # held for a copy only; a tick waits at most that long
            self._ready.clear()
            self._woken = False
            queued = list(self._queue)
            self._queue.clear()
            log_end = hub.seq
            log_start = log_end - len(hub.transitions)
            if self._cursor < log_start:
                self._need_resync()
            if self._resync:
                self._resync = False
                self._cursor = log_end
                tree = hub.tree_event(self.flatten)
                self._version = tree["data"]["version"]
                return [e for _, e in queued if e["type"] != "tree"] + [tree]
            entries = list(itertools.islice(hub.transitions, self._cursor - log_start, None))
            base = self._cursor
            self._cursor = log_end
        out: list[Event] = []
        pos = base
        for seq, event in queued:
            if seq > pos:
                out.extend(self._deltas(entries[pos - base : seq - base]))
                pos = seq
            if event["type"] == "tree":
                self._version = event["data"]["version"]
            out.append(event)
        out.extend(self._deltas(entries[pos - base :]))
        return out

    def _deltas(self, entries: list[Delta]) -> list[Event]:
        """One ``tree_delta`` per tick: consecutive transitions share the tick's time."""
        return [
            {
                "type": "tree_delta",
                "t": t,
                "data": {"version": self._version, "changes": list(group)},
            }
            for t, group in itertools.groupby(entries, key=lambda d: d[2])
        ]

    def wait(self, timeout: float | None = None) -> bool:
        """Block the consumer (never the tick) until something new arrives; False on timeout."""
        return self._ready.wait(timeout)

    def close(self) -> None:
        self._hub.unsubscribe(self)

    def __len__(self) -> int:
        """Discrete events queued (deltas are read from the shared log)."""
        return len(self._queue)


class EventHub:
    """Collects what a tick produced and hands it to the subscriptions and the history.

    Per tick, in order: discrete events emitted during the tick, a ``tree`` snapshot if the
    structure version changed, then the tick's transitions.
    """

    def __init__(self, ctx: Context, history: int, tree_event: Callable[[bool], Event]) -> None:
        self.ctx = ctx
        self.lock = ctx.lock
        self.tree_event = tree_event
        #: (id, status, t) of every status change, most recent last.
        self.transitions: deque[Delta] = deque(maxlen=history)
        self.seq = 0  # transitions ever appended; with len(transitions), locates the window
        self.subs: list[Subscription] = []
        self._outbox: list[Event] = []
        self._sent_version = ctx.version

    def subscribe(
        self, maxsize: int, notify: Callable[[], object] | None, flatten: bool
    ) -> Subscription:
        if isinstance(maxsize, bool) or not isinstance(maxsize, int) or maxsize < 2:
            raise BehaviorError(f"subscribe: maxsize must be an int >= 2, got {maxsize!r}")
        with self.lock:
            sub = Subscription(self, maxsize, notify, flatten)
            sub.push(self.seq, self.tree_event(flatten))
            self.subs.append(sub)
            return sub

    def unsubscribe(self, sub: Subscription) -> None:
        with self.lock:
            if sub in self.subs:
                self.subs.remove(sub)
            sub.closed = True

    def emit(self, kind: str, data: dict[str, Any]) -> None:
        if kind == "error":
            log.warning("behavior error: %s", data)
        elif kind in ("announce", "log"):
            log.info("%s: %s", kind, data)
        if self.subs:
            self._outbox.append({"type": kind, "t": self.ctx.t, "data": data})

    def flush(self) -> None:
        ctx = self.ctx
        subs = self.subs
        if self._outbox:
            events, self._outbox = self._outbox, []
            for event in events:
                for sub in subs:
                    sub.push(self.seq, event)
        if ctx.version != self._sent_version:
            self._sent_version = ctx.version
            trees = {f: self.tree_event(f) for f in {s.flatten for s in subs}}
            for sub in subs:
                sub.push(self.seq, trees[sub.flatten])
        deltas = ctx.deltas
        if deltas:
            self.transitions.extend(deltas)
            self.seq += len(deltas)
            deltas.clear()
            for sub in subs:
                if not sub._woken:
                    sub.wake()

    def history(self, limit: int | None = None) -> list[dict[str, Any]]:
        with self.lock:
            items = list(self.transitions)
        if limit is not None:
            items = items[-limit:] if limit > 0 else []
        return [{"id": i, "status": STATUS_NAMES[s], "t": t} for i, s, t in items]

    def close(self) -> None:
        for sub in list(self.subs):
            self.unsubscribe(sub)
