"""The node lifecycle every behavior shares: status, counters, ids, operators, halting."""

from __future__ import annotations

import abc
import contextlib
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any, ClassVar, NoReturn

from behaviors._context import Context, _Held
from behaviors._status import FAILURE, IDLE, RUNNING, SUCCESS, BehaviorError, Status

if TYPE_CHECKING:
    from behaviors._composites import AllOf, AnyOf, Parallel, Selector, Sequence
    from behaviors._decorators import Invert


def check_node(value: object, where: str) -> Node:
    if not isinstance(value, Node):
        raise TypeError(
            f"{where}: expected a behavior (Behavior(fn), a composite or a decorator), got "
            f"{type(value).__name__} {value!r}; wrap a function as Behavior(fn)"
        )
    if value.parent is not None:
        raise BehaviorError(
            f"{where}: {value.describe()} already has a parent ({value.parent.describe()}); "
            "a node lives in one place in a tree: use node.copy() to use it twice"
        )
    return value


def check_children(children: tuple[object, ...], where: str) -> tuple[Node, ...]:
    nodes = tuple(check_node(c, where) for c in children)
    if len({id(n) for n in nodes}) != len(nodes):
        raise BehaviorError(f"{where}: the same node appears twice; use node.copy() for the second")
    return nodes


class Node(abc.ABC):
    """Base of every behavior. Users compose nodes; they never override ``_tick``."""

    __slots__ = (
        "_ctx",
        "_kids",
        "_named",
        "_pending",
        "error",
        "failures",
        "id",
        "last_change_t",
        "name",
        "parent",
        "status",
        "successes",
        "ticks",
    )
    kind: ClassVar[str] = "Node"
    child_attrs: ClassVar[tuple[str, ...]] = ()

    def __init__(self, name: str | None) -> None:
        if name is not None and not isinstance(name, str):
            raise TypeError(f"name must be a str or None, got {type(name).__name__}")
        self._named = name is not None
        self.name: str = name if name is not None else self.kind
        self.id = -1
        self.parent: Node | None = None
        # The children as a tuple kept in step with child_attrs (constructors and replace()
        # set it): walking a tree reads one slot per node instead of rebuilding a tuple.
        self._kids: tuple[Node, ...] = ()
        self.status = IDLE
        self.ticks = 0
        self.successes = 0
        self.failures = 0
        self.last_change_t: float | None = None
        self.error: dict[str, Any] | None = None
        self._ctx: Context | None = None
        # A result to report on the next tick instead of running (skip, or a held failure).
        self._pending: Status | None = None

    # -- structure -----------------------------------------------------------------------------

    @property
    def children(self) -> tuple[Node, ...]:
        return self._kids

    def walk(self) -> Iterator[Node]:
        """This node and its descendants, depth first, left to right (the id order)."""
        return iter(self.subtree())

    def subtree(self) -> list[Node]:
        """``list(self.walk())``, built without a generator (binding a tree walks it once)."""
        out: list[Node] = []
        append = out.append
        stack: list[Node] = [self]
        pop, push = stack.pop, stack.extend
        while stack:
            node = pop()
            append(node)
            kids = node._kids
            if kids:
                push(kids[::-1])
        return out

    def path(self) -> str:
        names: list[str] = []
        node: Node | None = self
        while node is not None:
            names.append(node.name)
            node = node.parent
        return "/".join(reversed(names))

    def describe(self) -> str:
        ident = f"#{self.id} " if self.id >= 0 else ""
        label = "" if self.name == self.kind else f" {self.name!r}"
        return f"{ident}{self.kind}{label}"

    def named(self, name: str) -> Node:
        """Set the display name and return self, for names inside operator expressions."""
        if not isinstance(name, str):
            raise TypeError(f"name must be a str, got {type(name).__name__}")
        self.name = name
        self._named = True
        return self

    def params(self) -> dict[str, Any]:
        """Kind-specific settings and state shown in snapshots."""
        return {}

    @abc.abstractmethod
    def copy(self) -> Node:
        """A fresh, unparented, never-run copy of this subtree (leaf functions are shared)."""

    def replace(self, old: Node, new: Node) -> None:
        """Swap direct child ``old`` for ``new`` at run time; ``old`` is halted and detached."""
        attr = next((a for a in self.child_attrs if getattr(self, a) is old), None)
        if attr is None:
            kids = ", ".join(c.describe() for c in self.children) or "none"
            raise BehaviorError(
                f"replace: {old.describe() if isinstance(old, Node) else repr(old)} is not a "
                f"child of {self.describe()}; its children: {kids}"
            )
        check_node(new, "replace")
        ancestor: Node | None = self
        while ancestor is not None:
            if ancestor is new:
                raise BehaviorError(
                    f"replace: {new.describe()} is an ancestor of {self.describe()}"
                )
            ancestor = ancestor.parent
        ctx = self._ctx
        with ctx.lock if ctx is not None else contextlib.nullcontext():
            old._halt(reset=False)
            setattr(self, attr, new)
            self._kids = tuple(getattr(self, a) for a in self.child_attrs)
            new.parent = self
            old.parent = None
            if ctx is not None:
                ctx.forget(old)
                ctx.adopt(new)
                ctx.version += 1

    # -- status bookkeeping (the hot path) -----------------------------------------------------

    def _change(self, s: Status) -> None:
        self.status = s
        ctx = self._ctx
        if ctx is not None:
            t = self.last_change_t = ctx.t
            rec = ctx.rec
            if rec is not None:
                rec((self.id, s, t))

    def _report(self, s: Status) -> Status:
        if s is not self.status:  # _change inlined: this is the per-node-tick path
            self.status = s
            ctx = self._ctx  # never None here: ticking binds the tree
            t = self.last_change_t = ctx.t  # type: ignore[union-attr]
            rec = ctx.rec  # type: ignore[union-attr]
            if rec is not None:
                rec((self.id, s, t))
        if s is not RUNNING:
            if s is SUCCESS:
                self.successes += 1
            else:
                self.failures += 1
        return s

    def _take_pending(self) -> Status:
        s = self._pending
        assert s is not None
        self._pending = None
        if s is not self.status:
            self._change(s)
        return s

    def _fail(self) -> Status:
        """Report a failure this node originates, pausing here if the policy says so."""
        ctx = self._ctx
        if ctx is not None and ctx.pause_on_failure and ctx.held is None and self._fatal_here():
            self._report(FAILURE)
            self._pending = FAILURE  # a plain resume() lets the failure propagate
            ctx.held = self
            raise _Held(self)
        return self._report(FAILURE)

    def _fatal_here(self) -> bool:
        """Would this node's failure, passed up unchanged, fail the executor's root?"""
        root = self._ctx.root if self._ctx is not None else None
        node: Node = self
        while node is not root:
            parent = node.parent
            if parent is None:
                return True
            if not parent._child_failure_fatal(node):
                return False
            node = parent
        return True

    def _child_failure_fatal(self, child: Node) -> bool:
        return True

    def _raised(self, exc: BaseException) -> Status:
        ctx = self._ctx
        t = ctx.t if ctx is not None else 0.0
        self.error = {
            "path": self.path(),
            "type": type(exc).__name__,
            "message": str(exc),
            "t": t,
        }
        if ctx is not None:
            ctx.emit("error", {"id": self.id, **self.error})
            if ctx.raise_errors:
                raise exc
        return self._fail()

    # -- ticking -------------------------------------------------------------------------------

    @abc.abstractmethod
    def _tick(self) -> Status:
        """One step of this node: the hot path, defined once per kind."""

    def tick(self) -> Status:
        """Advance this tree one step (20 ms of its own simulated time) and return its status."""
        ctx = self._ctx
        if ctx is None:
            ctx = Context(auto_dt=0.02)
            ctx.bind(self)
        elif ctx.live:
            raise BehaviorError(f"{self.describe()} is run by an Executor: use executor.step()")
        with ctx.lock:
            try:
                return self._tick()
            finally:
                ctx.t += ctx.auto_dt

    def execute(
        self, *, rate_hz: float = 50.0, raise_errors: bool = False, max_ticks: int | None = None
    ) -> bool:
        """Run this tree to completion in simulated time (BART's ``execute()``); True on success."""
        from behaviors._executor import Executor

        # Nobody can subscribe to this executor, so it records no deltas and keeps no history.
        with Executor(
            self, rate_hz=rate_hz, raise_errors=raise_errors, record_deltas=False, history=1
        ) as ex:
            s = ex.run_until_done(max_ticks=max_ticks)
            if s is RUNNING:
                raise BehaviorError(f"{self.describe()} did not finish within {max_ticks} ticks")
            return s is SUCCESS

    def halt(self) -> None:
        """Stop RUNNING descendants, running their cleanup (a generator's ``finally``)."""
        ctx = self._ctx
        with ctx.lock if ctx is not None else contextlib.nullcontext():
            self._halt(reset=False)

    def _halt(self, reset: bool) -> None:
        for child in self._kids:
            child._halt(reset)
        self._clear()
        self._pending = None
        if reset:
            self.error = None
            if self.status is not IDLE:
                self._change(IDLE)
        elif self.status is RUNNING:
            self._change(IDLE)

    def _clear(self) -> None:
        """Forget the in-progress run (which child is active, attempts, start time)."""
        return None  # leaves without run state have nothing to forget

    def _is_active_leaf(self) -> bool:
        return False

    # -- operators -----------------------------------------------------------------------------

    def __bool__(self) -> bool:
        raise TypeError(
            f"{self.describe()} has no truth value: Python's and/or/not can't be overloaded, so "
            "write a & b (sequence, BART &&), a | b (selector, BART ||), ~a (invert)"
        )

    def _operand(self, other: object, op: str) -> Node:
        if not isinstance(other, Node):
            raise TypeError(
                f"unsupported operand for {op}: expected a behavior (Behavior(fn), a composite or "
                f"a decorator), got {type(other).__name__} {other!r}"
            )
        return other

    def __and__(self, other: object) -> Sequence:
        from behaviors._composites import Sequence

        return Sequence(self, self._operand(other, "&"))

    def __or__(self, other: object) -> Selector:
        from behaviors._composites import Selector

        return Selector(self, self._operand(other, "|"))

    def __mul__(self, other: object) -> Parallel:
        from behaviors._composites import Parallel

        return Parallel(self, self._operand(other, "*"))

    def __rshift__(self, other: object) -> AllOf:
        from behaviors._composites import AllOf

        return AllOf(self, self._operand(other, ">>"))

    def __add__(self, other: object) -> AnyOf:
        from behaviors._composites import AnyOf

        return AnyOf(self, self._operand(other, "+"))

    def __invert__(self) -> Invert:
        from behaviors._decorators import Invert

        return Invert(self)

    def _reflected(self, other: object, op: str) -> NoReturn:
        raise TypeError(
            f"unsupported operand for {op}: expected a behavior on both sides, got "
            f"{type(other).__name__} {other!r} on the left"
        )

    def __rand__(self, other: object) -> Node:
        return self._reflected(other, "&")

    def __ror__(self, other: object) -> Node:
        return self._reflected(other, "|")

    def __rmul__(self, other: object) -> Node:
        return self._reflected(other, "*")

    def __rrshift__(self, other: object) -> Node:
        return self._reflected(other, ">>")

    def __radd__(self, other: object) -> Node:
        return self._reflected(other, "+")

    # -- introspection -------------------------------------------------------------------------

    def snapshot(self, flatten: bool = False) -> dict[str, Any]:
        """The subtree as a JSON-able dict (binds the tree, assigning ids, if it wasn't)."""
        from behaviors._introspection import snapshot

        if self._ctx is None:
            Context(auto_dt=0.02).bind(self)
        return snapshot(self, flatten=flatten)

    def render(self, flatten: bool = False) -> str:
        """An indented text tree with status marks, for CLI logs."""
        from behaviors._introspection import render_text

        return render_text(self, flatten=flatten)

    def __repr__(self) -> str:
        return f"<{self.describe()} {self.status.name}>"
