"""The Executor: ticks one tree against a clock and takes the operator's commands."""

from __future__ import annotations

import concurrent.futures
import math
from collections import deque
from collections.abc import Callable
from typing import Any, Literal

from behaviors._blackboard import Blackboard
from behaviors._clock import Clock, ManualClock
from behaviors._context import Context, _Held
from behaviors._core import Node, check_node
from behaviors._events import Event, EventHub, Subscription
from behaviors._introspection import render_text, snapshot
from behaviors._status import IDLE, RUNNING, STATUS_NAMES, SUCCESS, BehaviorError, Delta, Status

State = Literal["ready", "running", "paused", "succeeded", "failed", "halted"]
FINISHED: tuple[State, ...] = ("succeeded", "failed", "halted")
POLICIES = ("fail", "pause")


class Executor:
    """Ticks ``root`` when the runtime calls ``step()`` (every 1/rate_hz s of simulated time).

    The executor owns no loop and no physics: the runtime steps the world, then calls
    ``step()``; in fast mode it first waits while ``waiting_on_workers`` is true. Every method is
    thread-safe: commands from the server take the tree lock, so they land between ticks.

    ``on_failure="pause"``: a failure that would reach the root (none of its ancestors handles
    it: not the left side of a Selector or AnyOf, not under Invert/ForceSuccess, not a Loop
    attempt before the last) pauses the executor at the node that failed, before any parent sees
    it. Then ``retry(id)`` re-runs that node or an ancestor on the failed path, ``skip(id)``
    counts it as succeeded, and ``resume()`` lets the failure propagate.
    """

    def __init__(
        self,
        root: Node,
        *,
        clock: Clock | None = None,
        rate_hz: float = 50.0,
        on_failure: str = "fail",
        raise_errors: bool = False,
        blackboard: Blackboard | None = None,
        pool: concurrent.futures.Executor | None = None,
        history: int = 4096,
        record_deltas: bool = True,
        repeat: bool = False,
    ) -> None:
        if not isinstance(root, Node):
            raise TypeError(
                f"Executor: expected a behavior tree (Behavior, composite or decorator), got "
                f"{type(root).__name__} {root!r}"
            )
        if root.parent is not None:
            raise BehaviorError(
                f"Executor: {root.describe()} is inside {root.parent.describe()}; run the whole "
                "tree, or a node.copy() of this subtree"
            )
        if isinstance(rate_hz, bool) or not isinstance(rate_hz, (int, float)):
            raise TypeError(f"Executor: rate_hz must be a number, got {type(rate_hz).__name__}")
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise BehaviorError(f"Executor: rate_hz must be a finite number > 0, got {rate_hz!r}")
        if on_failure not in POLICIES:
            raise BehaviorError(f"Executor: unknown on_failure {on_failure!r}; known: fail, pause")
        if isinstance(history, bool) or not isinstance(history, int) or history < 1:
            raise BehaviorError(f"Executor: history must be an int >= 1, got {history!r}")
        if clock is not None and not callable(getattr(clock, "now", None)):
            raise TypeError("Executor: clock must have a now() -> float method (simulated seconds)")
        if blackboard is not None and not isinstance(blackboard, Blackboard):
            raise TypeError(f"Executor: blackboard must be a Blackboard, got {blackboard!r}")
        self.clock: Clock = clock if clock is not None else ManualClock()
        self.rate_hz = float(rate_hz)
        self.period_s = 1.0 / self.rate_hz
        self.on_failure = on_failure
        # repeat: restart the root after it finishes (a continuously running, reactive tree).
        self.repeat = bool(repeat)
        self.blackboard = blackboard if blackboard is not None else Blackboard()
        self._pool = pool
        self._own_pool = pool is None
        ctx = Context(emit=self._emit, pool=self._get_pool, record=record_deltas)
        ctx.pause_on_failure = on_failure == "pause"
        ctx.raise_errors = bool(raise_errors)
        fresh = ctx.bind(root)
        ctx.live = True
        ctx.t = float(self.clock.now())
        self.root = root
        self._ctx = ctx
        self._lock = ctx.lock
        self._hub = EventHub(ctx, history, self.tree_event)
        if not fresh:  # a job starts from a fresh tree, whatever ran it before
            root._halt(reset=True)
        self._state: State = "ready"
        self._result: Status = IDLE
        self.paused_on: int | None = None
        self.ticks = 0

    # -- the tick --------------------------------------------------------------------------------

    def step(self, now: float | None = None) -> Status:
        """Tick the tree once at ``now`` (default: the clock's time). No-op while paused or done."""
        with self._lock:
            if self._state == "paused":
                return RUNNING
            if self._state in FINISHED:
                return self._result
            ctx = self._ctx
            ctx.t = float(self.clock.now() if now is None else now)
            self._state = "running"
            self.ticks += 1
            s = RUNNING
            try:
                s = self.root._tick()
            except _Held as held:
                self._enter_pause(held.node)
            finally:
                self._hub.flush()
            if s is not RUNNING:
                if self.repeat:
                    self._result = s
                else:
                    self._finish(s)
            return s

    def run_until_done(
        self,
        clock_advance_fn: Callable[[float], object] | None = None,
        max_ticks: int | None = None,
    ) -> Status:
        """Step until the root finishes or the executor pauses (then RUNNING) — for tests.

        Between ticks: wait for worker leaves (fast mode: simulated time waits for them), then
        advance the clock by one period, with ``clock_advance_fn`` or, for a ManualClock, itself.
        """
        n = 0
        while True:
            s = self.step()
            if s is not RUNNING or self._state == "paused":
                return s
            n += 1
            if max_ticks is not None and n >= max_ticks:
                return s
            self.wait_for_workers()
            if clock_advance_fn is not None:
                clock_advance_fn(self.period_s)
            elif isinstance(self.clock, ManualClock):
                self.clock.advance(self.period_s)

    # -- workers ---------------------------------------------------------------------------------

    def _get_pool(self) -> concurrent.futures.Executor:
        if self._pool is None:
            self._pool = concurrent.futures.ThreadPoolExecutor(
                max_workers=4, thread_name_prefix="bt-worker"
            )
        return self._pool

    def _futures(self) -> list[concurrent.futures.Future[Any]]:
        with self._lock:
            return [leaf.future for leaf in self._ctx.inflight if leaf.future is not None]

    @property
    def waiting_on_workers(self) -> bool:
        """True while a worker leaf's function is still running (fast mode holds time for it)."""
        return any(not f.done() for f in self._futures())

    def wait_for_workers(self, timeout_s: float | None = None) -> bool:
        """Block until every in-flight worker function has returned; False on timeout."""
        futures = self._futures()
        if not futures:
            return True
        _, not_done = concurrent.futures.wait(futures, timeout=timeout_s)
        return not not_done

    # -- operator commands -----------------------------------------------------------------------

    def pause(self) -> None:
        """Stop ticking; running leaves get their ``on_pause`` hook. Idempotent."""
        with self._lock:
            if self._state in FINISHED:
                raise BehaviorError(f"pause: the executor has already {self._state}")
            if self._state != "paused":
                self._enter_pause(None)
                self._hub.flush()

    def resume(self) -> None:
        """Continue ticking the same running children; a held failure now propagates."""
        with self._lock:
            if self._state != "paused":
                raise BehaviorError(f"resume: the executor is {self._state}, not paused")
            self._ctx.held = None  # its pending FAILURE is reported on the next tick
            self._leave_pause()

    def retry(self, node_id: int) -> None:
        """Re-run failed node ``node_id`` (or an ancestor on the failed path) from scratch."""
        with self._lock:
            node = self._on_failed_path(node_id, "retry")
            node._halt(reset=True)
            self._ctx.held = None
            self._leave_pause()

    def skip(self, node_id: int) -> None:
        """Count node ``node_id`` as succeeded and carry on.

        Valid while paused on a failure (for a node on the failed path) or paused by ``pause()``
        (for a RUNNING node, which is halted).
        """
        with self._lock:
            node = self._node(node_id, "skip")
            if self._ctx.held is not None:
                node = self._on_failed_path(node_id, "skip")
            elif self._state != "paused":
                raise BehaviorError(f"skip({node_id}): the executor is {self._state}; pause first")
            elif node.status is not RUNNING:
                raise BehaviorError(
                    f"skip({node_id}): {node.describe()} is {node.status.name}; paused by pause(), "
                    "only a RUNNING node can be skipped"
                )
            node._halt(reset=True)
            node._pending = SUCCESS
            self._ctx.held = None
            self._leave_pause()

    def halt(self) -> None:
        """Stop the run: halt every running node (cleanups run) and finish as ``halted``."""
        with self._lock:
            if self._state in FINISHED:
                return
            self.root._halt(reset=False)
            self._ctx.held = None
            self.paused_on = None
            self._state = "halted"
            self._result = IDLE
            self._emit("done", {"status": "halted"})
            self._hub.flush()

    def replace(self, old: Node | int, new: Node) -> None:
        """Swap subtree ``old`` (a node or its id; the root too) for ``new`` between ticks."""
        with self._lock:
            node = self._node(old, "replace") if not isinstance(old, Node) else old
            if node is self.root:
                check_node(new, "replace")
                node._halt(reset=False)
                self._ctx.forget(node)
                self.root = new
                self._ctx.root = new
                self._ctx.adopt(new)
                self._ctx.version += 1
            elif node.parent is None or node._ctx is not self._ctx:
                raise BehaviorError(f"replace: {node.describe()} is not in this executor's tree")
            else:
                node.parent.replace(node, new)
            held = self._ctx.held
            if held is not None and held._ctx is not self._ctx:
                self._ctx.held = None  # the failed node was replaced away: now a plain pause
                self.paused_on = None
            self._hub.flush()

    # -- state -----------------------------------------------------------------------------------

    @property
    def state(self) -> State:
        return self._state

    @property
    def paused(self) -> bool:
        return self._state == "paused"

    @property
    def done(self) -> bool:
        return self._state in FINISHED

    @property
    def result(self) -> Status:
        """The root's final status (IDLE until finished, and after a halt)."""
        return self._result

    @property
    def version(self) -> int:
        """Structure version: bumped by every replace(); re-fetch the tree when it changes."""
        return self._ctx.version

    def node(self, node_id: int) -> Node:
        with self._lock:
            return self._node(node_id, "node")

    def snapshot(self, flatten: bool = False) -> dict[str, Any]:
        with self._lock:
            return {
                "version": self._ctx.version,
                "t": self._ctx.t,
                "state": self._state,
                "paused_on": self.paused_on,
                "root": snapshot(self.root, flatten),
            }

    def render(self, flatten: bool = False) -> str:
        with self._lock:
            head = f"t={self._ctx.t:.3f}s state={self._state}"
            if self.paused_on is not None:
                head += f" paused_on=#{self.paused_on}"
            return head + "\n" + render_text(self.root, flatten)

    def history(self, limit: int | None = None) -> list[dict[str, Any]]:
        """The latest status transitions as JSON-able dicts, oldest first."""
        return self._hub.history(limit)

    @property
    def transitions(self) -> deque[Delta]:
        """Ring buffer of (id, status, t) for every status change, most recent last."""
        return self._hub.transitions

    # -- events ----------------------------------------------------------------------------------

    def subscribe(
        self,
        maxsize: int = 256,
        notify: Callable[[], object] | None = None,
        flatten: bool = False,
    ) -> Subscription:
        """A new event queue, starting with a ``tree`` snapshot.

        ``notify`` is called from the ticking thread when something new arrives, once until the
        next ``drain()``; it must not block (an asyncio server passes
        ``lambda: loop.call_soon_threadsafe(wake)``).
        """
        return self._hub.subscribe(maxsize, notify, flatten)

    def unsubscribe(self, sub: Subscription) -> None:
        self._hub.unsubscribe(sub)

    def tree_event(self, flatten: bool = False) -> Event:
        return {"type": "tree", "t": self._ctx.t, "data": self.snapshot(flatten)}

    def _emit(self, kind: str, data: dict[str, Any]) -> None:
        self._hub.emit(kind, data)

    # -- internals -------------------------------------------------------------------------------

    def _node(self, node_id: object, verb: str) -> Node:
        if isinstance(node_id, bool) or not isinstance(node_id, int):
            raise TypeError(f"{verb}: node id must be an int, got {type(node_id).__name__}")
        node = self._ctx.nodes.get(node_id)
        if node is None:
            ids = sorted(self._ctx.nodes)
            raise BehaviorError(
                f"{verb}: unknown node id {node_id}; this tree's ids are {_ranges(ids)}"
            )
        return node

    def _on_failed_path(self, node_id: object, verb: str) -> Node:
        node = self._node(node_id, verb)
        held = self._ctx.held
        if self._state != "paused" or held is None:
            why = "paused by pause()" if self._state == "paused" else self._state
            raise BehaviorError(
                f"{verb}({node_id}): the executor is {why}, not paused on a failure; {verb} "
                "needs on_failure='pause' and a failed node"
            )
        path: list[Node] = []
        walk: Node | None = held
        while walk is not None:
            path.append(walk)
            walk = walk.parent if walk is not self.root else None
        if not any(n is node for n in path):
            choices = ", ".join(n.describe() for n in path)
            raise BehaviorError(
                f"{verb}({node_id}): {node.describe()} did not fail; the failed path is {choices}"
            )
        return node

    def _enter_pause(self, failed: Node | None) -> None:
        self._state = "paused"
        self.paused_on = failed.id if failed is not None else None
        self._hooks("on_pause")
        self._emit(
            "executor",
            {
                "state": "paused",
                "paused_on": self.paused_on,
                "reason": "failure" if failed is not None else "operator",
            },
        )

    def _leave_pause(self) -> None:
        self._state = "running"
        self.paused_on = None
        self._hooks("on_resume")
        self._emit("executor", {"state": "running", "paused_on": None})
        self._hub.flush()

    def _hooks(self, which: str) -> None:
        for node in self.root.walk():
            hook = getattr(node, which, None)
            if hook is not None and node._is_active_leaf():
                try:
                    hook()
                except Exception as exc:
                    self._emit(
                        "error",
                        {
                            "id": node.id,
                            "path": node.path(),
                            "phase": which,
                            "type": type(exc).__name__,
                            "message": str(exc),
                            "t": self._ctx.t,
                        },
                    )

    def _finish(self, s: Status) -> None:
        self._state = "succeeded" if s is SUCCESS else "failed"
        self._result = s
        self._emit("done", {"status": STATUS_NAMES[s]})
        self._hub.flush()

    def close(self) -> None:
        """Halt if still running, release the tree and shut down the worker pool if owned."""
        with self._lock:
            if self._state not in FINISHED:
                self.halt()
            self._hub.close()
            self._ctx.live = False
        if self._own_pool and self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<Executor {self.root.describe()} {self._state} t={self._ctx.t:.3f}>"


def _ranges(ids: list[int]) -> str:
    if not ids:
        return "none"
    if ids == list(range(ids[0], ids[-1] + 1)):
        return f"{ids[0]}..{ids[-1]}"
    return ", ".join(map(str, ids))
