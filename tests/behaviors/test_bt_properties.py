"""Property tests: trees of instant leaves agree with Python's own boolean evaluation."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from behaviors import (
    Announce,
    Behavior,
    Executor,
    ForceSuccess,
    Log,
    Loop,
    Node,
    Repeat,
    Status,
    Timeout,
)

Expr = Any  # ("leaf", i) | (op, left, right) | ("not", child)
BINARY = ("and", "or", "all", "any")

exprs = st.recursive(
    st.tuples(st.just("leaf"), st.integers(0, 7)),
    lambda sub: st.one_of(
        st.tuples(st.sampled_from(BINARY), sub, sub),
        st.tuples(st.just("not"), sub),
    ),
    max_leaves=12,
)


def evaluate(expr: Expr, values: list[bool], calls: list[int]) -> bool:
    """Python's semantics: ``and``/``or`` short-circuit, ``&``/``|`` on bools evaluate both."""
    op = expr[0]
    if op == "leaf":
        calls.append(expr[1])
        return values[expr[1]]
    if op == "not":
        return not evaluate(expr[1], values, calls)
    left = lambda: evaluate(expr[1], values, calls)  # noqa: E731
    right = lambda: evaluate(expr[2], values, calls)  # noqa: E731
    if op == "and":
        return left() and right()
    if op == "or":
        return left() or right()
    first = left()
    second = right()
    return (first & second) if op == "all" else (first | second)


def build(expr: Expr, values: list[bool], calls: list[int]) -> Node:
    op = expr[0]
    if op == "leaf":
        i = expr[1]

        def fn() -> bool:
            calls.append(i)
            return values[i]

        return Behavior(fn, name=f"v{i}")
    if op == "not":
        return ~build(expr[1], values, calls)
    left, right = build(expr[1], values, calls), build(expr[2], values, calls)
    operators: dict[str, Callable[[Node, Node], Node]] = {
        "and": lambda a, b: a & b,
        "or": lambda a, b: a | b,
        "all": lambda a, b: a >> b,
        "any": lambda a, b: a + b,
    }
    return operators[op](left, right)


@settings(max_examples=200, deadline=None)
@given(exprs, st.lists(st.booleans(), min_size=8, max_size=8))
def test_tree_result_equals_python_evaluation(expr: Expr, values: list[bool]) -> None:
    expected_calls: list[int] = []
    expected = evaluate(expr, values, expected_calls)
    calls: list[int] = []
    tree = build(expr, values, calls)
    # instant leaves: every composite finishes within the tick that reaches it
    assert tree.tick() is (Status.SUCCESS if expected else Status.FAILURE)
    assert calls == expected_calls  # same leaves, same order: short-circuits match


def decorate(node: Node, kind: int) -> Node:
    wrappers: list[Callable[[Node], Node]] = [
        lambda n: n,
        lambda n: Loop(n, max_attempts=2),
        lambda n: Repeat(n, 2),
        lambda n: Timeout(n, 0.5),
        lambda n: ForceSuccess(n),
        lambda n: Announce(n, "hello"),
        lambda n: Log(n, "step"),
    ]
    return wrappers[kind % len(wrappers)](node)


@settings(max_examples=100, deadline=None)
@given(
    exprs,
    st.lists(st.booleans(), min_size=8, max_size=8),
    st.integers(0, 6),
    st.booleans(),
    st.booleans(),
)
def test_snapshot_round_trips_through_json(
    expr: Expr, values: list[bool], wrapper: int, flatten: bool, raising: bool
) -> None:
    calls: list[int] = []
    tree = decorate(build(expr, values, calls), wrapper)
    if raising:

        def boom() -> bool:
            raise RuntimeError('sensor "offline" ✗')

        tree = tree + Behavior(boom)
    with Executor(tree) as ex:
        ex.run_until_done(max_ticks=20)
        snap = ex.snapshot(flatten=flatten)
    assert json.loads(json.dumps(snap)) == snap
    ids = []
    stack = [snap["root"]]
    while stack:
        item = stack.pop()
        ids.append(item["id"])
        stack.extend(item["children"])
    assert len(ids) == len(set(ids))
