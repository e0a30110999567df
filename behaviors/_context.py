"""The per-tree context: simulated time, ids, the delta list, policy flags, the worker pool."""

from __future__ import annotations

import concurrent.futures
import logging
import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from behaviors._status import IDLE, BehaviorError, Delta

if TYPE_CHECKING:
    from behaviors._core import Node

log = logging.getLogger("behaviors")


class _Held(BaseException):
    """Unwinds a tick at a failing node under on_failure="pause", before any parent sees it.

    BaseException so a user's broad ``except Exception`` can never swallow the pause.
    """

    def __init__(self, node: Node) -> None:
        super().__init__(node.id)
        self.node = node


EventSink = Callable[[str, dict[str, Any]], None]

_default_pool: concurrent.futures.ThreadPoolExecutor | None = None
_default_pool_lock = threading.Lock()


def default_pool() -> concurrent.futures.Executor:
    """The worker pool of trees ticked without an Executor (created on first use)."""
    global _default_pool
    with _default_pool_lock:
        if _default_pool is None:
            _default_pool = concurrent.futures.ThreadPoolExecutor(
                max_workers=4, thread_name_prefix="bt-worker"
            )
        return _default_pool


def _log_event(kind: str, data: dict[str, Any]) -> None:
    log.info("%s %s", kind, data)


class Context:
    """State shared by all nodes of one bound tree: time, ids, delta list, policy hooks."""

    def __init__(
        self,
        emit: EventSink = _log_event,
        pool: Callable[[], concurrent.futures.Executor] = default_pool,
        record: bool = False,
        auto_dt: float = 0.0,
    ) -> None:
        self.t = 0.0
        self.auto_dt = auto_dt  # a tree ticked on its own advances simulated time itself
        self.deltas: list[Delta] = []
        # Bound append of ``deltas`` (None: deltas off); one attribute load on the hot path.
        self.rec: Callable[[Delta], None] | None = self.deltas.append if record else None
        self.nodes: dict[int, Node] = {}
        self.next_id = 0
        self.version = 0
        self.root: Node | None = None
        self.pause_on_failure = False
        self.raise_errors = False
        self.held: Node | None = None
        self.emit = emit
        self.pool = pool
        self.inflight: set[Any] = set()  # worker leaves whose future is not yet harvested
        self.lock = threading.RLock()
        self.live = False  # True while an Executor owns the tree

    def bind(self, root: Node) -> bool:
        """Give every node of the tree an id and this context. Returns True when the tree is
        fresh (every node IDLE, nothing pending, no error): nothing to reset.

        One walk collects and checks (nothing changes if a node belongs to a live executor),
        one tight loop assigns: binding is most of a one-shot ``execute()``'s cost."""
        nodes: list[Node] = []
        append = nodes.append
        stack: list[Node] = [root]
        pop, push = stack.pop, stack.extend
        fresh = True
        while stack:
            node = pop()
            append(node)
            other = node._ctx
            if other is not None and other is not self and other.live:
                raise BehaviorError(
                    f"{node.describe()} is already run by a live Executor; close that executor "
                    "first, or run node.copy()"
                )
            if fresh and (
                node.status is not IDLE or node._pending is not None or node.error is not None
            ):
                fresh = False
            kids = node._kids
            if kids:
                push(kids[::-1])
        self.root = root
        self.next_id = 0
        self.nodes.clear()
        self._adopt(nodes)
        return fresh

    def adopt(self, subtree: Node) -> None:
        self._adopt(subtree.subtree())

    def _adopt(self, nodes: list[Node]) -> None:
        first = self.next_id
        for i, node in enumerate(nodes, first):
            node.id = i
            node._ctx = self
        self.nodes.update(enumerate(nodes, first))
        self.next_id = first + len(nodes)

    def forget(self, subtree: Node) -> None:
        for node in subtree.subtree():
            self.nodes.pop(node.id, None)
            node._ctx = None
            node.id = -1
