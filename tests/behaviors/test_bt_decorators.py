"""Tick tables for the decorators; Timeout runs in the executor's simulated time."""

from __future__ import annotations

from collections.abc import Callable, Generator

from behaviors import (
    Announce,
    Behavior,
    Executor,
    ForceSuccess,
    Log,
    Loop,
    ManualClock,
    Node,
    Repeat,
    Status,
    Timeout,
)

R, S, F = Status.RUNNING, Status.SUCCESS, Status.FAILURE


def outcomes(name: str, results: str, trace: list[str]) -> Behavior:
    """An instant leaf whose k-th call returns results[k] (S/F)."""
    it = iter(results)

    def fn() -> bool:
        trace.append(name)
        return next(it) == "S"

    fn.__name__ = name
    return Behavior(fn)


def running_for(name: str, n: int, trace: list[str], result: bool = True) -> Behavior:
    """A generator leaf: RUNNING for n ticks, then ``result``; logs ``name!`` when halted."""

    def run() -> Generator[None, None, bool]:
        try:
            for _ in range(n):
                trace.append(name)
                yield
            trace.append(name)
            return result
        except GeneratorExit:
            trace.append(f"{name}!")
            raise

    run.__name__ = name
    return Behavior(run)


def ticks(tree: Node, n: int) -> list[Status]:
    return [tree.tick() for _ in range(n)]


def test_invert_swaps_results_and_passes_running() -> None:
    trace: list[str] = []
    assert ticks(~running_for("a", 1, trace), 2) == [R, F]
    assert ticks(~outcomes("b", "F", trace), 1) == [S]


def test_force_success() -> None:
    trace: list[str] = []
    assert ticks(ForceSuccess(running_for("a", 1, trace, result=False)), 2) == [R, S]


def test_loop_without_limit_reruns_until_success_one_attempt_per_tick() -> None:
    trace: list[str] = []
    loop = Loop(outcomes("a", "FFFS", trace))
    assert ticks(loop, 4) == [R, R, R, S]
    assert trace == ["a"] * 4
    assert loop.attempts == 3


def test_loop_with_max_attempts_fails_on_the_last_failure() -> None:
    trace: list[str] = []
    loop = Loop(outcomes("a", "FFS", trace), max_attempts=2)
    assert ticks(loop, 2) == [R, F]
    assert trace == ["a", "a"]


def test_loop_restarts_a_long_running_child() -> None:
    trace: list[str] = []
    calls = iter([False, True])

    def attempt() -> Generator[None, None, bool]:
        trace.append("start")
        yield
        return next(calls)

    loop = Loop(Behavior(attempt), max_attempts=3)
    # tick: 1 (start, yield)  2 (False)  3 (start again)  4 (True)
    assert ticks(loop, 4) == [R, R, R, S]
    assert trace == ["start", "start"]


def test_repeat_runs_the_child_n_times() -> None:
    trace: list[str] = []
    rep = Repeat(outcomes("a", "SSS", trace), 3)
    assert ticks(rep, 3) == [R, R, S]
    assert rep.count == 3


def test_repeat_fails_on_the_first_failure() -> None:
    trace: list[str] = []
    assert ticks(Repeat(outcomes("a", "SF", trace), 3), 2) == [R, F]


def test_timeout_fails_in_simulated_time_and_halts_the_child() -> None:
    trace: list[str] = []
    clock = ManualClock()
    tree = Timeout(running_for("slow", 100, trace), 0.1)
    ex = Executor(tree, clock=clock)
    seen = []
    for _ in range(6):
        seen.append(ex.step())
        clock.advance(0.02)
    # t = 0.00 .. 0.08 the child runs; at t = 0.10 the deadline has passed: it is not ticked
    assert seen == [R, R, R, R, R, F]
    assert trace == ["slow"] * 5 + ["slow!"]
    assert tree.child.status is Status.IDLE
    assert tree.error is not None and tree.error["type"] == "Timeout"


def test_timeout_passes_through_a_child_finishing_in_time() -> None:
    trace: list[str] = []
    tree = Timeout(running_for("quick", 2, trace), 1.0)
    assert tree.execute() is True


def test_timeout_depends_on_simulated_time_not_tick_count() -> None:
    trace: list[str] = []
    clock = ManualClock()
    tree = Timeout(running_for("slow", 100, trace), 0.5)
    ex = Executor(tree, clock=clock)
    assert ex.step() is R
    clock.advance(0.49)
    assert ex.step() is R
    clock.advance(0.01)
    assert ex.step() is F


def events_of(make: Callable[[list[str]], Announce | Loop | Log]) -> list[dict[str, object]]:
    trace: list[str] = []
    ex = Executor(make(trace))
    sub = ex.subscribe()
    ex.run_until_done(max_ticks=50)
    return [e for e in sub.drain() if e["type"] in ("announce", "log")]


def test_announce_emits_exactly_one_event_per_start() -> None:
    events = events_of(lambda trace: Announce(running_for("search", 3, trace), "Searching"))
    assert [e["data"]["message"] for e in events] == ["Searching"]  # type: ignore[index]


def test_announce_inside_a_loop_announces_each_attempt() -> None:
    def make(trace: list[str]) -> Loop:
        return Loop(Announce(outcomes("find", "FFS", trace), "Search for Hammer"))

    events = events_of(make)
    assert len(events) == 3
    assert {e["type"] for e in events} == {"announce"}


def test_log_records_start_and_finish() -> None:
    events = events_of(lambda trace: Log(running_for("move", 2, trace, result=False), "moving"))
    phases = [(e["data"]["phase"], e["data"]["status"]) for e in events]  # type: ignore[index]
    assert phases == [("start", "running"), ("finish", "failure")]
