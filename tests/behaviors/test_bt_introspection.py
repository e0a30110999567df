"""Ids, counters, snapshots (plain and flattened) and the text rendering."""

from __future__ import annotations

from behaviors import Behavior, Executor, Loop, ManualClock, Sequence, Status, render_text


def leaf(name: str, result: bool = True) -> Behavior:
    return Behavior(lambda: result, name=name)


def test_ids_are_small_ints_in_depth_first_order() -> None:
    a, b, c = leaf("a"), leaf("b"), leaf("c")
    root = (a & b) | c
    Executor(root).close()
    assert [n.id for n in root.walk()] == [0, 1, 2, 3, 4]
    assert (root.id, a.id, b.id, c.id) == (0, 2, 3, 4)


def test_counters_and_last_change_time() -> None:
    results = iter([False, False, True])
    flaky = Behavior(lambda: next(results), name="flaky")
    clock = ManualClock()
    with Executor(Loop(flaky), clock=clock) as ex:
        ex.run_until_done(max_ticks=10)
    assert (flaky.ticks, flaky.successes, flaky.failures) == (3, 1, 2)
    assert flaky.last_change_t == 0.04
    assert flaky.parent is not None and flaky.parent.ticks == 3


def test_snapshot_fields() -> None:
    root = Loop(leaf("a", False), max_attempts=1, name="retry_a")
    with Executor(root) as ex:
        ex.step()
        snap = ex.snapshot()
    assert snap["state"] == "failed" and snap["version"] == 0 and snap["paused_on"] is None
    node = snap["root"]
    assert {k: node[k] for k in ("id", "name", "kind", "status", "ticks")} == {
        "id": 0,
        "name": "retry_a",
        "kind": "Loop",
        "status": "failure",
        "ticks": 1,
    }
    assert node["params"] == {"max_attempts": 1, "attempts": 1}
    assert node["children"][0]["params"] == {"mode": "instant"}


def test_flatten_shows_a_same_operator_chain_as_one_node() -> None:
    a, b, c, d = leaf("a"), leaf("b"), leaf("c"), leaf("d")
    root = a & b & c & d
    plain = root.snapshot()
    assert [ch["kind"] for ch in plain["children"]] == ["Sequence", "Behavior"]
    flat = root.snapshot(flatten=True)
    assert [ch["name"] for ch in flat["children"]] == ["a", "b", "c", "d"]
    inner = root.left
    assert isinstance(inner, Sequence) and isinstance(inner.left, Sequence)
    assert flat["merged_ids"] == [inner.id, inner.left.id]


def test_flatten_keeps_named_subexpressions_and_other_operators() -> None:
    a, b, c, d = leaf("a"), leaf("b"), leaf("c"), leaf("d")
    root = (a & b).named("approach") & (c | d)
    flat = root.snapshot(flatten=True)
    assert [ch["name"] for ch in flat["children"]] == ["approach", "Selector"]
    assert flat["merged_ids"] == []


def test_render_text_shows_statuses_ids_and_errors() -> None:
    def broken() -> bool:
        raise ValueError("no grasp found")

    root = leaf("look") & Behavior(broken, name="plan")
    root.tick()
    text = render_text(root)
    assert text.splitlines() == [
        "[x] #0 Sequence",
        "    [+] #1 Behavior 'look'",
        "    [x] #2 Behavior 'plan'  ! ValueError: no grasp found",
    ]
    assert root.render() == text


def test_status_is_a_json_friendly_string_enum() -> None:
    assert Status.SUCCESS == "success"
    assert [s.value for s in Status] == ["idle", "running", "success", "failure"]
