"""Binary composites: Sequence (&), Selector (|), Parallel (*), AllOf (>>), AnyOf (+)."""

from __future__ import annotations

from behaviors._core import Node, check_children
from behaviors._status import FAILURE, IDLE, RUNNING, SUCCESS, Status


class Composite(Node):
    """Two children, combined by one of BART's binary logical operators.

    ``Sequence(a, b, c)`` is shorthand for ``Sequence(Sequence(a, b), c)``: the tree stays binary
    as in the paper; ``snapshot(flatten=True)`` shows such chains as one n-ary node.
    """

    __slots__ = ("left", "right")
    child_attrs = ("left", "right")

    def __init__(self, *children: Node, name: str | None = None) -> None:
        where = f"{type(self).__name__}()"
        if len(children) < 2:
            raise TypeError(f"{where} takes at least two behaviors, got {len(children)}")
        nodes = check_children(children, where)
        super().__init__(name)
        left: Node = type(self)(*nodes[:-1]) if len(nodes) > 2 else nodes[0]
        self.left = left
        self.right = nodes[-1]
        self._kids = (left, self.right)
        left.parent = self
        self.right.parent = self
        self._clear()

    def copy(self) -> Composite:
        return type(self)(
            self.left.copy(), self.right.copy(), name=self.name if self._named else None
        )


class Sequence(Composite):
    """``a & b`` (BART ``&&``): run a; if it succeeds run b. The right side is short-circuited.

    Sequence and Selector differ only in the status that moves on to the right side; they stay
    two copies on purpose: a shared base reading that status from the class cost 0.38 against
    0.32 µs per node-tick in `bench/bt_tick.py` (the tick is the engine's hot path).
    """

    __slots__ = ("_idx",)
    kind = "Sequence"

    def _clear(self) -> None:
        self._idx = 0

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        if self._idx == 0:
            s = self.left._tick()
            if s is not SUCCESS:
                return self._report(s)
            self._idx = 1
        s = self.right._tick()
        if s is not RUNNING:
            self._idx = 0
        return self._report(s)


class Selector(Composite):
    """``a | b`` (BART ``||``): run a; if it fails run b."""

    __slots__ = ("_idx",)
    kind = "Selector"

    def _clear(self) -> None:
        self._idx = 0

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        if self._idx == 0:
            s = self.left._tick()
            if s is not FAILURE:
                return self._report(s)
            self._idx = 1
        s = self.right._tick()
        if s is not RUNNING:
            self._idx = 0
        return self._report(s)

    def _child_failure_fatal(self, child: Node) -> bool:
        return child is self.right


class Parallel(Composite):
    """``a * b``: tick both every tick; succeed when both have, fail as soon as one does.

    The left child is ticked first. When one fails, the other is halted (its cleanup runs) and,
    if it was the right one failing first, the left is not ticked again.
    """

    __slots__ = ("_ls", "_rs")
    kind = "Parallel"

    def _clear(self) -> None:
        self._ls = IDLE
        self._rs = IDLE

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        ls = self._ls
        if ls is not SUCCESS:
            ls = self.left._tick()
            if ls is FAILURE:
                self._clear()
                self.right._halt(reset=False)
                return self._report(FAILURE)
            self._ls = ls
        rs = self._rs
        if rs is not SUCCESS:
            rs = self.right._tick()
            if rs is FAILURE:
                self._clear()
                self.left._halt(reset=False)
                return self._report(FAILURE)
            self._rs = rs
        if ls is SUCCESS and rs is SUCCESS:
            self._clear()
            return self._report(SUCCESS)
        return self._report(RUNNING)


class _RunBoth(Composite):
    """Non-short-circuit composites: run a, then b regardless, then combine both results."""

    __slots__ = ("_first", "_idx")

    def _clear(self) -> None:
        self._idx = 0
        self._first = IDLE

    def _combine(self, first: Status, second: Status) -> bool:
        raise TypeError(f"{type(self).__name__} must define _combine")

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        if self._idx == 0:
            s = self.left._tick()
            if s is RUNNING:
                return self._report(RUNNING)
            self._first = s
            self._idx = 1
        s = self.right._tick()
        if s is RUNNING:
            return self._report(RUNNING)
        ok = self._combine(self._first, s)
        self._clear()
        return self._report(SUCCESS if ok else FAILURE)


class AllOf(_RunBoth):
    """``a >> b``: non-short-circuit and. Run a, then b regardless; succeed iff both did."""

    __slots__ = ()
    kind = "AllOf"

    def _combine(self, first: Status, second: Status) -> bool:
        return first is SUCCESS and second is SUCCESS


class AnyOf(_RunBoth):
    """``a + b``: non-short-circuit or. Run a, then b regardless; succeed iff either did."""

    __slots__ = ()
    kind = "AnyOf"

    def _combine(self, first: Status, second: Status) -> bool:
        return first is SUCCESS or second is SUCCESS

    def _child_failure_fatal(self, child: Node) -> bool:
        return child is self.right and self._first is FAILURE
