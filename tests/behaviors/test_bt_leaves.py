"""Leaf kinds: instant, generator and worker leaves, and leaves that raise."""

from __future__ import annotations

import threading
from collections.abc import Generator

import pytest

from behaviors import Behavior, BehaviorError, Executor, Status

R, S, F = Status.RUNNING, Status.SUCCESS, Status.FAILURE


def test_default_name_is_the_function_name() -> None:
    def plan_grasp() -> bool:
        return True

    assert Behavior(plan_grasp).name == "plan_grasp"
    assert Behavior(plan_grasp, name="plan").name == "plan"


def test_generator_leaf_is_running_while_it_yields() -> None:
    def move() -> Generator[None, None, bool]:
        yield
        yield
        return True

    leaf = Behavior(move)
    assert [leaf.tick() for _ in range(3)] == [R, R, S]
    assert leaf.params() == {"mode": "generator"}


def test_generator_leaf_that_returns_without_yielding_finishes_in_one_tick() -> None:
    def check() -> Generator[None, None, bool]:
        return False
        yield  # makes this a generator function

    assert Behavior(check).tick() is F


def test_non_bool_result_is_a_failure_with_a_type_error_record() -> None:
    leaf = Behavior(lambda: None, name="forgot_return")
    assert leaf.tick() is F
    assert leaf.error is not None
    assert leaf.error["type"] == "TypeError"
    assert "forgot_return" in leaf.error["message"] and "None" in leaf.error["message"]


def test_generator_returning_non_bool_is_an_error_too() -> None:
    def gen() -> Generator[None, None, str]:
        yield
        return "done"

    leaf = Behavior(gen)
    assert [leaf.tick(), leaf.tick()] == [R, F]
    assert leaf.error is not None and leaf.error["type"] == "TypeError"


def test_raising_leaf_becomes_failure_with_its_error_record() -> None:
    def find_hammer() -> bool:
        raise ValueError("no hammer on the table")

    root = Behavior(lambda: True, name="ok") & Behavior(find_hammer)
    ex = Executor(root)
    sub = ex.subscribe()
    assert ex.step() is F
    err = root.right.error
    assert err == {
        "path": "Sequence/find_hammer",
        "type": "ValueError",
        "message": "no hammer on the table",
        "t": 0.0,
    }
    assert ex.snapshot()["root"]["children"][1]["error"] == err
    errors = [e for e in sub.drain() if e["type"] == "error"]
    assert len(errors) == 1 and errors[0]["data"]["id"] == root.right.id


def test_raise_errors_reraises_the_leaf_exception() -> None:
    def broken() -> bool:
        raise RuntimeError("boom")

    ex = Executor(Behavior(broken), raise_errors=True)
    with pytest.raises(RuntimeError, match="boom"):
        ex.step()


def test_worker_leaf_is_running_until_its_function_returns() -> None:
    release = threading.Event()
    started = threading.Event()

    def plan() -> bool:
        started.set()
        assert release.wait(10)
        return True

    ex = Executor(Behavior(plan, worker=True))
    assert ex.step() is R
    assert started.wait(10)
    assert ex.waiting_on_workers
    assert ex.step() is R
    release.set()
    assert ex.wait_for_workers(timeout_s=10)
    assert not ex.waiting_on_workers
    assert ex.step() is S
    ex.close()


def test_worker_exception_becomes_an_error_record() -> None:
    def perceive() -> bool:
        raise OSError("camera unplugged")

    leaf = Behavior(perceive, worker=True)
    with Executor(leaf) as ex:
        assert ex.run_until_done(max_ticks=10) is F
    assert leaf.error is not None and leaf.error["message"] == "camera unplugged"


def test_run_until_done_holds_simulated_time_while_a_worker_computes() -> None:
    gate = threading.Event()

    def slow() -> bool:
        return gate.wait(10)

    with Executor(Behavior(slow, worker=True)) as ex:
        assert ex.step() is R
        timer = threading.Timer(0.05, gate.set)  # finishes while the loop below waits on it
        timer.start()
        assert ex.run_until_done(max_ticks=10) is S
        timer.join()
        # submitted at t=0, harvested on the next tick: one period, however long it computed
        assert ex.clock.now() == pytest.approx(0.02)


def test_worker_generator_is_refused() -> None:
    def gen() -> Generator[None, None, None]:
        yield

    with pytest.raises(BehaviorError, match="generator"):
        Behavior(gen, worker=True)


def test_execute_returns_the_bool_result() -> None:
    assert Behavior(lambda: True).execute() is True
    assert Behavior(lambda: False).execute() is False
