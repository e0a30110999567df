"""Leaf behaviors: a function that checks or does something (instant, generator or worker)."""

from __future__ import annotations

import concurrent.futures
import inspect
import types
from collections.abc import Callable
from typing import Any

from behaviors._core import Node
from behaviors._status import RUNNING, SUCCESS, BehaviorError, Status

Hook = Callable[[], object]


def _fn_name(fn: Callable[..., Any]) -> str:
    name = getattr(fn, "__name__", None)
    if name is None and hasattr(fn, "func"):  # functools.partial
        name = getattr(fn.func, "__name__", None)
    return name if isinstance(name, str) else type(fn).__name__


class Behavior(Node):
    """A leaf wrapping ``fn``, which takes no arguments.

    - ``fn()`` returns a bool: an instant leaf, finished in the tick that calls it.
    - ``fn`` is a generator function: each ``yield`` reports RUNNING, ``return True/False`` ends
      it; halting closes the generator, so its ``finally:`` blocks are the cleanup.
    - ``Behavior(fn, worker=True)``: a blocking ``fn`` runs in the executor's worker pool and the
      leaf reports RUNNING until it returns (at least one tick).

    A result that is not a bool (numpy bools are accepted) is an error: the leaf becomes FAILURE
    with a TypeError error record, re-raised under ``Executor(raise_errors=True)``.
    ``on_pause``/``on_resume`` are called when the executor pauses or resumes while the leaf is
    running, so a leaf driving hardware can tell it to hold.
    """

    __slots__ = ("fn", "mode", "on_pause", "on_resume")
    kind = "Behavior"
    mode: str

    def __new__(
        cls,
        fn: Callable[[], Any],
        name: str | None = None,
        *,
        worker: bool = False,
        on_pause: Hook | None = None,
        on_resume: Hook | None = None,
    ) -> Behavior:
        if cls is not Behavior:
            return super().__new__(cls)
        if not callable(fn):
            raise TypeError(
                f"Behavior: expected a callable taking no arguments, got {type(fn).__name__} {fn!r}"
            )
        if not isinstance(worker, bool):
            raise TypeError(f"Behavior: worker must be a bool, got {type(worker).__name__}")
        generator = inspect.isgeneratorfunction(fn)
        if worker and generator:
            raise BehaviorError(
                f"Behavior({_fn_name(fn)}): a worker leaf runs a blocking function; a generator "
                "function already cooperates with the tick, so drop worker=True"
            )
        kind = _WorkerLeaf if worker else _GeneratorLeaf if generator else _InstantLeaf
        return super().__new__(kind)

    def __init__(
        self,
        fn: Callable[[], Any],
        name: str | None = None,
        *,
        worker: bool = False,
        on_pause: Hook | None = None,
        on_resume: Hook | None = None,
    ) -> None:
        for hook_name, hook in (("on_pause", on_pause), ("on_resume", on_resume)):
            if hook is not None and not callable(hook):
                raise TypeError(f"Behavior: {hook_name} must be callable or None")
        super().__init__(name)
        self.fn = fn
        if name is None:
            self.name = _fn_name(fn)
        self.on_pause = on_pause
        self.on_resume = on_resume

    def params(self) -> dict[str, Any]:
        return {"mode": self.mode}

    def copy(self) -> Behavior:
        return Behavior(
            self.fn,
            self.name if self._named else None,
            worker=self.mode == "worker",
            on_pause=self.on_pause,
            on_resume=self.on_resume,
        )

    def _tick(self) -> Status:
        raise AssertionError("Behavior.__new__ always builds a concrete leaf kind")

    def _result(self, value: object) -> Status:
        if value is True:
            return self._report(SUCCESS)
        if value is False:
            return self._fail()
        if type(value).__name__ == "bool_":  # numpy.bool_, without importing numpy
            return self._report(SUCCESS) if bool(value) else self._fail()
        return self._raised(
            TypeError(
                f"leaf {self.name!r} returned {type(value).__name__} {value!r}; a leaf must return "
                "True or False"
            )
        )


class _InstantLeaf(Behavior):
    __slots__ = ()
    mode = "instant"

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        try:
            r = self.fn()
        except Exception as exc:
            return self._raised(exc)
        if r is True:
            if self.status is not SUCCESS:
                self._change(SUCCESS)
            self.successes += 1
            return SUCCESS
        return self._result(r)


class _GeneratorLeaf(Behavior):
    __slots__ = ("_gen",)
    mode = "generator"

    def __init__(self, fn: Callable[[], Any], name: str | None = None, **kw: Any) -> None:
        super().__init__(fn, name, **kw)
        self._gen: types.GeneratorType[Any, Any, Any] | None = None

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        try:
            gen = self._gen
            if gen is None:
                gen = self.fn()
                if not isinstance(gen, types.GeneratorType):
                    return self._result(gen)
                self._gen = gen
            next(gen)
        except StopIteration as stop:
            self._gen = None
            return self._result(stop.value)
        except Exception as exc:
            self._gen = None
            return self._raised(exc)
        return self._report(RUNNING)

    def _clear(self) -> None:
        gen, self._gen = self._gen, None
        if gen is not None:
            try:
                gen.close()  # runs the leaf's finally: blocks
            except Exception as exc:
                self._raised_in_cleanup(exc)

    def _raised_in_cleanup(self, exc: Exception) -> None:
        ctx = self._ctx
        self.error = {"path": self.path(), "type": type(exc).__name__, "message": str(exc)}
        if ctx is not None:
            self.error["t"] = ctx.t
            ctx.emit("error", {"id": self.id, "phase": "cleanup", **self.error})

    def _is_active_leaf(self) -> bool:
        return self._gen is not None


class _WorkerLeaf(Behavior):
    __slots__ = ("_future",)
    mode = "worker"

    def __init__(self, fn: Callable[[], Any], name: str | None = None, **kw: Any) -> None:
        super().__init__(fn, name, **kw)
        self._future: concurrent.futures.Future[Any] | None = None

    def _tick(self) -> Status:
        if self._pending is not None:
            return self._take_pending()
        self.ticks += 1
        ctx = self._ctx
        assert ctx is not None
        future = self._future
        if future is None:
            self._future = ctx.pool().submit(self.fn)
            ctx.inflight.add(self)
            return self._report(RUNNING)
        if not future.done():
            return self._report(RUNNING)
        self._future = None
        ctx.inflight.discard(self)
        exc = future.exception()
        if exc is not None:
            return self._raised(exc)
        return self._result(future.result())

    def _clear(self) -> None:
        future, self._future = self._future, None
        if future is not None:
            # A thread already running can't be stopped: its result is dropped when it returns.
            future.cancel()
            if self._ctx is not None:
                self._ctx.inflight.discard(self)

    def _is_active_leaf(self) -> bool:
        return self._future is not None

    @property
    def future(self) -> concurrent.futures.Future[Any] | None:
        return self._future
