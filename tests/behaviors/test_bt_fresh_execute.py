"""The one-shot path: binding skips the reset only for a fresh tree, children stay in step."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from behaviors import Behavior, BehaviorError, Executor, Sequence, Status


def _ok() -> bool:
    return True


def test_children_follow_replace() -> None:
    a, b, c = Behavior(_ok, name="a"), Behavior(_ok, name="b"), Behavior(_ok, name="c")
    root = a & b
    root.replace(b, c)
    assert root.children == (a, c)
    assert [n.name for n in root.walk()] == ["Sequence", "a", "c"]
    assert [ch["name"] for ch in root.snapshot()["children"]] == ["a", "c"]
    assert root.execute()


def test_a_tree_that_ran_is_reset_before_it_runs_again() -> None:
    cleaned: list[str] = []

    def long() -> Iterator[None]:
        try:
            yield
            yield
        finally:
            cleaned.append("long")
        return True

    calls = iter([False, True])
    root = Behavior(long, name="long") * Behavior(lambda: True, name="quick")
    flaky = Sequence(Behavior(_ok, name="first"), Behavior(lambda: next(calls), name="flaky"))
    assert root.tick() is Status.RUNNING  # left RUNNING: not fresh
    with Executor(root) as ex:
        assert cleaned == ["long"]  # the old run's generator was closed by the reset
        assert all(n.status is Status.IDLE for n in root.walk())
        assert ex.run_until_done() is Status.SUCCESS
    assert not flaky.execute()
    assert flaky.execute()  # ran before (FAILURE statuses left): reset, then a clean run
    assert flaky.status is Status.SUCCESS


def test_a_skipped_node_is_not_fresh() -> None:
    """An IDLE node with a pending result (a skip) makes the tree not fresh: it is reset."""
    leaf = Behavior(lambda: False, name="fails")
    root = Behavior(_ok) & leaf
    leaf._pending = Status.SUCCESS  # what skip() leaves behind
    assert not root.execute()  # the reset dropped the pending SUCCESS: the leaf really ran


def test_binding_a_node_of_a_live_executor_changes_nothing() -> None:
    shared = Behavior(_ok, name="shared")
    tree = Behavior(_ok) & shared
    with Executor(tree):
        ids = [n.id for n in tree.walk()]
        other = Behavior(_ok, name="other")
        # Steal the node into a second tree behind the executor's back, then try to run it.
        shared.parent = None
        thief = other & shared
        with pytest.raises(BehaviorError, match="already run by a live Executor"):
            Executor(thief)
        assert [n.id for n in tree.walk()] == ids
        assert other.id == -1  # nothing in the refused tree was bound
