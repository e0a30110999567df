"""Bad input fails with a clear exception naming what was expected, and changes nothing."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import pytest

from behaviors import (
    Announce,
    Behavior,
    BehaviorError,
    Executor,
    Loop,
    Repeat,
    Selector,
    Sequence,
    Status,
    Timeout,
)


def leaf(name: str, result: bool = True) -> Behavior:
    return Behavior(lambda: result, name=name)


@pytest.mark.parametrize(
    "compose",
    [
        lambda a: a & 3,
        lambda a: a | "x",
        lambda a: a * None,
        lambda a: a >> 1.5,
        lambda a: a + {"not": "a behavior"},
        lambda a: 3 & a,
        lambda a: "x" | a,
        lambda a: Sequence(a, "x"),  # type: ignore[arg-type]
        lambda a: Selector(a, print),  # type: ignore[arg-type]  # a plain callable is not wrapped silently
        lambda a: Loop("a"),  # type: ignore[arg-type]
        lambda a: Executor("tree"),  # type: ignore[arg-type]
        lambda a: Behavior(42),  # type: ignore[arg-type]
    ],
)
def test_composing_a_non_behavior_is_a_type_error(compose: Callable[[Behavior], Any]) -> None:
    a = leaf("a")
    with pytest.raises(TypeError, match="expected a"):
        compose(a)
    assert a.parent is None


def test_bool_of_a_behavior_explains_the_operators() -> None:
    a, b = leaf("a"), leaf("b")
    with pytest.raises(TypeError, match=r"a & b"):
        bool(a)
    with pytest.raises(TypeError):
        _ = a and b
    with pytest.raises(TypeError):
        _ = not a


@pytest.mark.parametrize(
    ("make", "what"),
    [
        (lambda a: Loop(a, max_attempts=-1), "max_attempts"),
        (lambda a: Loop(a, max_attempts=0), "max_attempts"),
        (lambda a: Repeat(a, -2), "times"),
        (lambda a: Timeout(a, -1.0), "seconds"),
        (lambda a: Timeout(a, 0), "seconds"),
        (lambda a: Timeout(a, math.nan), "seconds"),
        (lambda a: Timeout(a, math.inf), "seconds"),
    ],
)
def test_negative_counts_and_timeouts_are_refused(
    make: Callable[[Behavior], Any], what: str
) -> None:
    a = leaf("a")
    with pytest.raises(BehaviorError, match=what):
        make(a)
    assert a.parent is None  # the child was not adopted


@pytest.mark.parametrize(
    "make",
    [
        lambda a: Loop(a, max_attempts=2.5),  # type: ignore[arg-type]
        lambda a: Repeat(a, True),
        lambda a: Timeout(a, "1"),  # type: ignore[arg-type]
        lambda a: Announce(a, 3),  # type: ignore[arg-type]
    ],
)
def test_wrongly_typed_parameters_are_type_errors(make: Callable[[Behavior], Any]) -> None:
    with pytest.raises(TypeError):
        make(leaf("a"))


def test_a_node_lives_in_one_place() -> None:
    a, b = leaf("a"), leaf("b")
    tree = a & b
    with pytest.raises(BehaviorError, match=r"copy\(\)"):
        _ = a | leaf("c")
    with pytest.raises(BehaviorError, match="already has a parent"):
        Selector(leaf("x"), b)
    same = leaf("same")
    with pytest.raises(BehaviorError, match="twice"):
        Sequence(same, same)
    assert same.parent is None
    copy = a.copy()
    assert copy is not a and copy.name == "a" and copy.parent is None
    assert (tree & copy).right is copy


def failed_executor() -> tuple[Executor, Behavior, Behavior]:
    ok, bad = leaf("ok"), leaf("bad", result=False)
    ex = Executor(ok & bad, on_failure="pause")
    ex.step()
    assert ex.paused_on == bad.id
    return ex, ok, bad


def test_retrying_a_node_that_did_not_fail_is_refused_and_changes_nothing() -> None:
    ex, ok, _bad = failed_executor()
    before = ex.snapshot()
    with pytest.raises(BehaviorError, match=r"did not fail; the failed path is"):
        ex.retry(ok.id)
    with pytest.raises(BehaviorError, match="did not fail"):
        ex.skip(ok.id)
    assert ex.snapshot() == before and ex.paused


def test_unknown_node_ids_name_the_valid_ones() -> None:
    ex, _ok, _bad = failed_executor()
    before = ex.snapshot()
    with pytest.raises(BehaviorError, match=r"unknown node id 99; this tree's ids are 0\.\.2"):
        ex.retry(99)
    with pytest.raises(BehaviorError, match="unknown node id"):
        ex.skip(-1)
    with pytest.raises(TypeError, match="int"):
        ex.retry("2")  # type: ignore[arg-type]
    assert ex.snapshot() == before


def test_retry_needs_a_pause_on_failure() -> None:
    a = leaf("a")
    ex = Executor(a)
    with pytest.raises(BehaviorError, match="not paused on a failure"):
        ex.retry(a.id)
    ex.pause()
    with pytest.raises(BehaviorError, match="paused by pause"):
        ex.retry(a.id)
    with pytest.raises(BehaviorError, match="only a RUNNING node"):
        ex.skip(a.id)
    ex.resume()
    with pytest.raises(BehaviorError, match="not paused"):
        ex.resume()
    assert ex.step() is Status.SUCCESS
    with pytest.raises(BehaviorError, match="already succeeded"):
        ex.pause()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"on_failure": "stop"}, "known: fail, pause"),
        ({"rate_hz": 0}, "rate_hz"),
        ({"rate_hz": -50.0}, "rate_hz"),
        ({"history": 0}, "history"),
    ],
)
def test_bad_executor_settings(kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(BehaviorError, match=match):
        Executor(leaf("a"), **kwargs)


def test_replace_checks_its_arguments() -> None:
    a, b = leaf("a"), leaf("b")
    root = a & b
    with pytest.raises(BehaviorError, match="is not a child"):
        root.replace(leaf("stranger"), leaf("c"))
    with pytest.raises(TypeError, match="expected a behavior"):
        root.replace(a, "c")  # type: ignore[arg-type]
    with pytest.raises(BehaviorError, match="already has a parent"):
        root.replace(a, b)
    assert root.children == (a, b)


def test_ticking_a_tree_owned_by_an_executor_directly_is_refused() -> None:
    a = leaf("a")
    ex = Executor(a)
    with pytest.raises(BehaviorError, match=r"executor\.step"):
        a.tick()
    ex.close()
