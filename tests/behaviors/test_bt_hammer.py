"""The paper's three-line hammer example (section II-A), written with our operators."""

from __future__ import annotations

import logging
from collections.abc import Generator

import pytest

from behaviors import Announce, Behavior, Executor, Loop, Node, Status


def make_leaves(trace: list[str]) -> dict[str, Behavior]:
    # camelCase: the paper's leaf names, so the trace reads like the paper
    found = iter([False, True])  # the first search misses the hammer

    def findHammer() -> Generator[None, None, bool]:
        trace.append("findHammer")
        yield
        ok = next(found)
        trace.append(f"findHammer -> {ok}")
        return ok

    def moveToWing() -> Generator[None, None, bool]:
        try:
            for _ in range(2):
                trace.append("moveToWing")
                yield
            trace.append("moveToWing -> True")
            return True
        except GeneratorExit:
            trace.append("moveToWing halted")
            raise

    def planGrasp() -> bool:
        trace.append("planGrasp -> True")
        return True

    def graspHammer() -> Generator[None, None, bool]:
        trace.append("graspHammer")
        yield
        trace.append("graspHammer -> True")
        return True

    return {f.__name__: Behavior(f) for f in (findHammer, moveToWing, planGrasp, graspHammer)}


def build(leaves: dict[str, Behavior]) -> Node:
    # 1) Announce(Behavior(findHammer), "Search for Hammer") * Behavior(moveToWing);
    findHammerAndReadyArm = (
        Announce(leaves["findHammer"], "Search for Hammer") * leaves["moveToWing"]
    )
    # 2) Loop(findHammerAndReadyArm) && Behavior(planGrasp)
    #        && Announce(Behavior(graspHammer), "Caution, moving arm");
    return (
        Loop(findHammerAndReadyArm)
        & leaves["planGrasp"]
        & Announce(leaves["graspHammer"], "Caution, moving arm")
    )


EXPECTED = [
    # tick 1: the parallel starts both branches
    "findHammer",
    "moveToWing",
    # tick 2: the search fails, so the parallel halts the arm motion and fails; Loop goes again
    "findHammer -> False",
    "moveToWing halted",
    # tick 3: second attempt, both branches restart
    "findHammer",
    "moveToWing",
    # tick 4: hammer found; the arm is still moving
    "findHammer -> True",
    "moveToWing",
    # tick 5: arm at the wing: parallel and Loop succeed, the sequence plans and starts grasping
    "moveToWing -> True",
    "planGrasp -> True",
    "graspHammer",
    # tick 6
    "graspHammer -> True",
]


def test_hammer_example_executes_with_the_expected_trace(caplog: pytest.LogCaptureFixture) -> None:
    trace: list[str] = []
    findAndGraspHammer = build(make_leaves(trace))
    with caplog.at_level(logging.INFO, logger="behaviors"):
        # 3) findAndGraspHammer.execute();
        assert findAndGraspHammer.execute() is True
    assert trace == EXPECTED
    announced = [r.getMessage() for r in caplog.records if r.getMessage().startswith("announce")]
    assert len(announced) == 3
    assert ["Caution" in m for m in announced] == [False, False, True]


def test_hammer_example_events_and_flattened_structure() -> None:
    trace: list[str] = []
    root = build(make_leaves(trace))
    ex = Executor(root)
    sub = ex.subscribe(flatten=True)
    assert ex.run_until_done(max_ticks=20) is Status.SUCCESS
    events = sub.drain()
    messages = [e["data"]["message"] for e in events if e["type"] == "announce"]
    assert messages == ["Search for Hammer", "Search for Hammer", "Caution, moving arm"]
    flat = events[0]["data"]["root"]
    assert flat["kind"] == "Sequence"
    assert [c["kind"] for c in flat["children"]] == ["Loop", "Behavior", "Announce"]
    assert events[-1] == {"type": "done", "t": ex.clock.now(), "data": {"status": "success"}}
    assert "[+]" in ex.render(flatten=True)
