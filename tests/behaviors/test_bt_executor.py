"""Executor commands: pause/resume, on_failure="pause" with retry/skip, halt, replace, events."""

from __future__ import annotations

from collections.abc import Generator

import pytest

from behaviors import (
    Announce,
    Behavior,
    BehaviorError,
    Executor,
    Loop,
    ManualClock,
    Selector,
    Status,
    Timeout,
)

R, S, F = Status.RUNNING, Status.SUCCESS, Status.FAILURE


def counting(name: str, n: int, trace: list[str], result: bool = True) -> Behavior:
    """RUNNING for n ticks (tracing ``name:k``), then ``result``; ``name!`` when halted."""

    def run() -> Generator[None, None, bool]:
        try:
            for k in range(n):
                trace.append(f"{name}:{k}")
                yield
            trace.append(f"{name}:done")
            return result
        except GeneratorExit:
            trace.append(f"{name}!")
            raise

    run.__name__ = name
    return Behavior(run)


def flaky(name: str, results: list[bool], trace: list[str]) -> Behavior:
    """An instant leaf returning results in turn (the last one forever)."""

    def fn() -> bool:
        trace.append(name)
        return results.pop(0) if len(results) > 1 else results[0]

    fn.__name__ = name
    return Behavior(fn)


def test_no_leaf_is_ticked_while_paused_and_resume_continues_the_same_child() -> None:
    trace: list[str] = []
    tree = counting("a", 3, trace) & counting("b", 1, trace)
    ex = Executor(tree)
    ex.step()
    ex.step()
    ex.pause()
    for _ in range(5):
        assert ex.step() is R
    assert trace == ["a:0", "a:1"]
    ex.resume()
    assert ex.run_until_done(max_ticks=10) is S
    assert trace == ["a:0", "a:1", "a:2", "a:done", "b:0", "b:done"]


def test_pause_tells_running_leaves_to_hold() -> None:
    calls: list[str] = []

    def move() -> Generator[None, None, bool]:
        while True:
            yield

    leaf = Behavior(
        move, on_pause=lambda: calls.append("hold"), on_resume=lambda: calls.append("go")
    )
    idle = Behavior(lambda: False, on_pause=lambda: calls.append("never"))
    ex = Executor(idle | leaf)
    ex.step()
    ex.pause()
    assert ex.paused
    ex.resume()
    assert calls == ["hold", "go"]


def build_pipeline(trace: list[str], c_results: list[bool]) -> tuple[Behavior, ...]:
    a = flaky("a", [True], trace)
    b = flaky("b", [True], trace)
    c = flaky("c", c_results, trace)
    d = flaky("d", [True], trace)
    return a, b, c, d


def test_on_failure_pause_stops_at_the_failing_node_before_parents_see_it() -> None:
    trace: list[str] = []
    a, b, c, d = build_pipeline(trace, [False, True])
    inner = b & c
    root = a & inner & d
    ex = Executor(root, on_failure="pause")
    sub = ex.subscribe()
    assert ex.step() is R
    assert ex.paused and ex.paused_on == c.id
    assert c.status is F
    # the failure has not propagated: no ancestor reports FAILURE
    assert inner.status is not F and root.status is not F and root.left.status is not F
    assert trace == ["a", "b", "c"]
    paused = [e for e in sub.drain() if e["type"] == "executor"]
    assert paused[-1]["data"] == {"state": "paused", "paused_on": c.id, "reason": "failure"}


def test_retry_reruns_only_the_failed_leaf_and_the_parent_carries_on() -> None:
    trace: list[str] = []
    a, b, c, d = build_pipeline(trace, [False, True])
    root = a & (b & c) & d
    ex = Executor(root, on_failure="pause")
    ex.step()
    ex.retry(c.id)
    assert ex.run_until_done(max_ticks=10) is S
    assert trace == ["a", "b", "c", "c", "d"]
    assert (a.ticks, b.ticks, c.ticks, d.ticks) == (1, 1, 2, 1)


def test_retry_of_an_ancestor_reruns_that_whole_subtree_only() -> None:
    trace: list[str] = []
    a, b, c, d = build_pipeline(trace, [False, True])
    inner = b & c
    root = a & inner & d
    ex = Executor(root, on_failure="pause")
    ex.step()
    ex.retry(inner.id)
    assert ex.run_until_done(max_ticks=10) is S
    assert trace == ["a", "b", "c", "b", "c", "d"]


def test_retry_of_a_long_running_leaf_restarts_it() -> None:
    trace: list[str] = []
    results = [False, True]

    def grasp() -> Generator[None, None, bool]:
        trace.append("grasp:start")
        yield
        return results.pop(0)

    g = Behavior(grasp)
    ex = Executor(flaky("plan", [True], trace) & g, on_failure="pause")
    ex.run_until_done(max_ticks=10)
    assert ex.paused_on == g.id
    ex.retry(g.id)
    assert ex.run_until_done(max_ticks=10) is S
    assert trace == ["plan", "grasp:start", "grasp:start"]


def test_skip_counts_the_failed_node_as_succeeded() -> None:
    trace: list[str] = []
    a, b, c, d = build_pipeline(trace, [False])
    root = a & (b & c) & d
    ex = Executor(root, on_failure="pause")
    ex.step()
    ex.skip(c.id)
    assert ex.run_until_done(max_ticks=10) is S
    assert c.status is S
    assert trace == ["a", "b", "c", "d"]


def test_skip_a_running_node_while_paused_by_the_operator() -> None:
    trace: list[str] = []
    slow = counting("slow", 100, trace)
    ex = Executor(slow & flaky("next", [True], trace))
    ex.step()
    ex.pause()
    ex.skip(slow.id)
    assert ex.run_until_done(max_ticks=10) is S
    assert trace == ["slow:0", "slow!", "next"]


def test_resume_after_a_held_failure_lets_it_propagate() -> None:
    trace: list[str] = []
    a, b, c, d = build_pipeline(trace, [False, True])
    ex = Executor(a & (b & c) & d, on_failure="pause")
    ex.step()
    ex.resume()
    assert ex.run_until_done(max_ticks=10) is F
    assert trace == ["a", "b", "c"]  # c's failure was reported, not re-run
    assert ex.state == "failed"


def test_retry_inside_a_parallel_leaves_the_sibling_running() -> None:
    trace: list[str] = []
    arm = counting("arm", 3, trace)
    look = flaky("look", [False, True], trace)
    ex = Executor(arm * look, on_failure="pause")
    ex.step()
    assert ex.paused_on == look.id
    ex.retry(look.id)
    assert ex.run_until_done(max_ticks=10) is S
    # the arm was neither halted nor restarted: its count goes on from where it was
    assert trace == ["arm:0", "look", "arm:1", "look", "arm:2", "arm:done"]


def test_a_timeout_pauses_on_the_timeout_node_and_retry_restarts_its_clock() -> None:
    trace: list[str] = []
    clock = ManualClock()
    results = [False, True]

    def wait_for_contact() -> Generator[None, None, bool]:
        if results.pop(0):
            return True
        while True:
            trace.append("waiting")
            yield

    guard = Timeout(Behavior(wait_for_contact), 0.05)
    ex = Executor(guard, clock=clock, on_failure="pause")
    assert ex.run_until_done(max_ticks=10) is R
    assert ex.paused_on == guard.id and clock.now() == pytest.approx(0.06)
    assert trace == ["waiting"] * 3
    ex.retry(guard.id)
    assert ex.run_until_done(max_ticks=10) is S


def test_handled_failures_do_not_pause() -> None:
    trace: list[str] = []
    tree = Selector(flaky("first", [False], trace), flaky("second", [True], trace))
    loop = Loop(flaky("try", [False, False, True], trace), max_attempts=3)
    ex = Executor(tree & ~flaky("inverted", [False], trace) & loop, on_failure="pause")
    assert ex.run_until_done(max_ticks=10) is S
    assert trace == ["first", "second", "inverted", "try", "try", "try"]


def test_the_last_loop_attempt_pauses_and_retry_gives_it_another_go() -> None:
    trace: list[str] = []
    leaf = flaky("try", [False, False, True], trace)
    loop = Loop(leaf, max_attempts=2)
    ex = Executor(loop, on_failure="pause")
    assert ex.run_until_done(max_ticks=10) is R
    assert ex.paused_on == leaf.id and loop.attempts == 1
    ex.retry(leaf.id)
    assert ex.run_until_done(max_ticks=10) is S


def test_a_selector_right_side_failure_is_fatal_and_pauses() -> None:
    trace: list[str] = []
    right = flaky("b", [False], trace)
    ex = Executor(flaky("a", [False], trace) | right, on_failure="pause")
    ex.step()
    assert ex.paused_on == right.id


def test_halt_runs_cleanups_and_finishes_halted() -> None:
    trace: list[str] = []
    tree = counting("arm", 50, trace) * counting("head", 50, trace)
    ex = Executor(tree)
    sub = ex.subscribe()
    ex.step()
    ex.halt()
    assert trace == ["arm:0", "head:0", "arm!", "head!"]
    assert ex.state == "halted" and ex.done
    assert all(n.status is Status.IDLE for n in tree.walk())
    assert ex.step() is Status.IDLE  # a finished executor ticks nothing
    assert trace[-1] == "head!"
    done = [e for e in sub.drain() if e["type"] == "done"]
    assert [e["data"] for e in done] == [{"status": "halted"}]


def test_replace_at_run_time_shows_in_the_next_snapshot() -> None:
    trace: list[str] = []
    old = counting("old", 50, trace)
    first = flaky("first", [True], trace)
    root = first & old
    ex = Executor(root)
    sub = ex.subscribe()
    ex.step()
    version = ex.version
    new = counting("new", 1, trace)
    ex.replace(old.id, new)
    assert trace[-1] == "old!"  # the running subtree was halted
    snap = ex.snapshot()
    assert ex.version == version + 1 == snap["version"]
    names = [c["name"] for c in snap["root"]["children"]]
    assert names == ["first", "new"]
    assert new.id == 3  # new ids continue after the tree's existing 0..2
    assert ex.run_until_done(max_ticks=10) is S
    assert trace[-2:] == ["new:0", "new:done"]
    trees = [e for e in sub.drain() if e["type"] == "tree"]
    assert len(trees) == 2 and trees[-1]["data"]["version"] == version + 1


def test_deltas_carry_only_what_changed() -> None:
    trace: list[str] = []
    a = counting("a", 2, trace)
    b = flaky("b", [True], trace)
    root = a & b
    clock = ManualClock()
    ex = Executor(root, clock=clock)
    sub = ex.subscribe()
    sub.drain()
    ex.step()  # t=0: a and root start RUNNING
    clock.advance(0.02)
    ex.step()  # t=0.02: nothing changes
    clock.advance(0.02)
    ex.step()  # t=0.04: a, b and root succeed
    deltas = [e["data"]["changes"] for e in sub.drain() if e["type"] == "tree_delta"]
    assert deltas == [
        [(a.id, "running", 0.0), (root.id, "running", 0.0)],
        [(a.id, "success", 0.04), (b.id, "success", 0.04), (root.id, "success", 0.04)],
    ]
    assert list(ex.transitions)[-1] == (root.id, S, 0.04)
    assert root.last_change_t == 0.04
    assert ex.history(limit=1) == [{"id": root.id, "status": "success", "t": 0.04}]


def test_a_lagging_subscriber_never_blocks_and_resyncs_with_a_snapshot() -> None:
    trace: list[str] = []
    tree = Loop(flaky("x", [False, True] * 50, trace) & flaky("y", [False], trace))
    ex = Executor(tree, repeat=True, history=8)
    sub = ex.subscribe(maxsize=4)
    for _ in range(40):  # far more transitions than the 8 the history keeps
        ex.step()
    events = sub.drain()
    assert sub.resyncs == 1
    assert [e["type"] for e in events] == ["tree"]
    assert events[0]["data"]["root"]["ticks"] == 40
    ex.step()
    assert [e["type"] for e in sub.drain()] == ["tree_delta"]  # back to deltas


def test_a_consumer_draining_every_few_ticks_gets_one_delta_per_tick() -> None:
    trace: list[str] = []
    leaf = flaky("x", [True, False] * 20, trace)
    clock = ManualClock()
    ex = Executor(leaf, clock=clock, repeat=True)
    sub = ex.subscribe()
    for _ in range(4):
        ex.step()
        clock.advance(0.02)
    events = sub.drain()
    assert [e["type"] for e in events] == ["tree"] + ["tree_delta"] * 4
    assert [e["data"]["changes"] for e in events[1:]] == [
        [(leaf.id, "success", 0.0)],
        [(leaf.id, "failure", 0.02)],
        [(leaf.id, "success", 0.04)],
        [(leaf.id, "failure", 0.06)],
    ]
    assert sub.drain() == []


def test_discrete_events_are_counted_when_dropped() -> None:
    tree = Behavior(lambda: True, name="leaf")
    for k in range(5):  # five nested announcements: five events in one tick
        tree = Announce(tree, str(k))
    ex = Executor(tree)
    sub = ex.subscribe(maxsize=3)
    ex.step()
    events = sub.drain()
    # six discrete events ("4" .. "0", then done) into three slots: the state events went first
    # (replaced by a fresh snapshot at the end), then the three oldest announcements
    assert [e["type"] for e in events] == ["announce", "announce", "done", "tree"]
    assert [e["data"]["message"] for e in events[:2]] == ["1", "0"]
    assert sub.dropped == 3 and sub.resyncs == 1


def test_notify_is_called_and_close_unsubscribes() -> None:
    pings: list[int] = []
    flips = iter([True, False] * 5)
    ex = Executor(Behavior(lambda: next(flips)), repeat=True)
    sub = ex.subscribe(notify=lambda: pings.append(1))
    assert pings == [1]  # the initial tree event
    ex.step()
    assert pings == [1]  # edge-triggered: nothing more until the consumer drains
    sub.drain()
    ex.step()
    assert pings == [1, 1]
    sub.close()
    assert sub.closed


def test_executor_refuses_a_tree_another_executor_runs() -> None:
    tree = Behavior(lambda: True)
    ex = Executor(tree)
    with pytest.raises(BehaviorError, match="live Executor"):
        Executor(tree)
    ex.close()
    Executor(tree).close()
