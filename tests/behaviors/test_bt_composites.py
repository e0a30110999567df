"""Tick tables for the binary composites, with scripted leaves.

A script is one letter per tick of the leaf: R = RUNNING (the generator yields), S/F = it
returns True/False. ``trace`` records every leaf tick by name, and ``name!`` when halted.
"""

from __future__ import annotations

from collections.abc import Generator

import pytest

from behaviors import AllOf, AnyOf, Behavior, Node, Parallel, Selector, Sequence, Status

R, S, F = Status.RUNNING, Status.SUCCESS, Status.FAILURE


def leaf(name: str, script: str, trace: list[str]) -> Behavior:
    steps = iter(script)

    def run() -> Generator[None, None, bool]:
        try:
            while True:
                trace.append(name)
                code = next(steps)
                if code in "SF":
                    return code == "S"
                yield
        except GeneratorExit:
            trace.append(f"{name}!")
            raise

    run.__name__ = name
    return Behavior(run)


def ticks(tree: Node, n: int) -> list[Status]:
    return [tree.tick() for _ in range(n)]


def test_sequence_runs_right_after_left_succeeds() -> None:
    trace: list[str] = []
    tree = leaf("a", "RS", trace) & leaf("b", "RS", trace)
    # tick:   1          2                      3
    # a:      R          S                      -
    # b:      -          R (same tick as a's S) S
    assert ticks(tree, 3) == [R, R, S]
    assert trace == ["a", "a", "b", "b"]


def test_sequence_short_circuits_the_right_side() -> None:
    trace: list[str] = []
    tree = leaf("a", "RF", trace) & leaf("b", "S", trace)
    assert ticks(tree, 2) == [R, F]
    assert trace == ["a", "a"]
    assert tree.right.ticks == 0


def test_selector_runs_right_only_after_left_fails() -> None:
    trace: list[str] = []
    tree = leaf("a", "RF", trace) | leaf("b", "RS", trace)
    assert ticks(tree, 3) == [R, R, S]
    assert trace == ["a", "a", "b", "b"]


def test_selector_short_circuits_on_success() -> None:
    trace: list[str] = []
    tree = leaf("a", "S", trace) | leaf("b", "S", trace)
    assert ticks(tree, 1) == [S]
    assert trace == ["a"]


def test_parallel_ticks_both_each_tick_until_both_succeed() -> None:
    trace: list[str] = []
    tree = leaf("a", "RRS", trace) * leaf("b", "RS", trace)
    # tick: 1      2      3
    # a:    R      R      S
    # b:    R      S      - (finished, not ticked again)
    assert ticks(tree, 3) == [R, R, S]
    assert trace == ["a", "b", "a", "b", "a"]


def test_parallel_failure_halts_the_sibling_and_runs_its_cleanup() -> None:
    trace: list[str] = []
    tree = leaf("a", "RF", trace) * leaf("b", "RRRRS", trace)
    assert ticks(tree, 2) == [R, F]
    # a fails on tick 2 before b is ticked again: b is halted, its finally ran
    assert trace == ["a", "b", "a", "b!"]
    assert tree.right.status is Status.IDLE


def test_parallel_right_failure_halts_the_left() -> None:
    trace: list[str] = []
    tree = leaf("a", "RRRS", trace) * leaf("b", "RF", trace)
    assert ticks(tree, 2) == [R, F]
    assert trace == ["a", "b", "a", "b", "a!"]
    assert tree.left.status is Status.IDLE


def test_allof_always_runs_the_right_side() -> None:
    trace: list[str] = []
    tree = leaf("a", "F", trace) >> leaf("b", "RS", trace)
    assert ticks(tree, 2) == [R, F]
    assert trace == ["a", "b", "b"]


@pytest.mark.parametrize(
    ("a", "b", "expected"), [("S", "S", S), ("S", "F", F), ("F", "S", F), ("F", "F", F)]
)
def test_allof_truth_table(a: str, b: str, expected: Status) -> None:
    trace: list[str] = []
    assert (leaf("a", a, trace) >> leaf("b", b, trace)).tick() is expected
    assert trace == ["a", "b"]


@pytest.mark.parametrize(
    ("a", "b", "expected"), [("S", "S", S), ("S", "F", S), ("F", "S", S), ("F", "F", F)]
)
def test_anyof_truth_table_runs_both(a: str, b: str, expected: Status) -> None:
    trace: list[str] = []
    assert (leaf("a", a, trace) + leaf("b", b, trace)).tick() is expected
    assert trace == ["a", "b"]


def test_anyof_waits_for_a_running_left() -> None:
    trace: list[str] = []
    tree = leaf("a", "RS", trace) + leaf("b", "F", trace)
    assert ticks(tree, 2) == [R, S]
    assert trace == ["a", "a", "b"]


def test_a_finished_composite_starts_over_from_the_left() -> None:
    trace: list[str] = []
    tree = leaf("a", "SS", trace) & leaf("b", "SS", trace)
    assert ticks(tree, 2) == [S, S]
    assert trace == ["a", "b", "a", "b"]


def test_each_operator_builds_a_new_binary_node() -> None:
    a, b, c = (Behavior(lambda: True) for _ in range(3))
    tree = a & b & c
    assert isinstance(tree, Sequence)
    assert isinstance(tree.left, Sequence)
    assert (tree.left.left, tree.left.right, tree.right) == (a, b, c)


def test_nary_constructor_folds_left_into_binary_nodes() -> None:
    a, b, c = (Behavior(lambda: True) for _ in range(3))
    tree = Selector(a, b, c, name="choose")
    assert tree.name == "choose"
    assert isinstance(tree.left, Selector)
    assert tree.left.children == (a, b)
    assert tree.right is c


def test_operator_precedence_follows_python() -> None:
    a, b, c = (Behavior(lambda: True) for _ in range(3))
    sel = a | b & c
    assert isinstance(sel, Selector) and isinstance(sel.right, Sequence)
    x, y, z = (Behavior(lambda: True) for _ in range(3))
    seq = x * y & z
    assert isinstance(seq, Sequence) and isinstance(seq.left, Parallel)
    p, q, r = (Behavior(lambda: True) for _ in range(3))
    mixed = p & q >> r
    assert isinstance(mixed, Sequence) and isinstance(mixed.right, AllOf)
    u, v, w = (Behavior(lambda: True) for _ in range(3))
    anyof = u >> v + w
    assert isinstance(anyof, AllOf) and isinstance(anyof.right, AnyOf)
