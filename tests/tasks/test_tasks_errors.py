"""A leaf that raises is the task's `error` (type, message, node path), never a failure reason;
bad targets are still failures with a reason."""

from __future__ import annotations

import numpy as np
import pytest

from behaviors import Status
from robot import World
from tasks import TaskContext, execute_in_world
from tasks.skills import controller_leaf, execute, plan_to


def test_a_type_error_is_not_an_invalid_target(run_tree) -> None:
    world = World(seed=0, use_gl=False, objects=[])
    ctx = TaskContext(world)

    def broken() -> np.ndarray:
        raise TypeError("a bug in the goal")

    leaf = plan_to(ctx, broken, name="plan_broken")
    assert run_tree(world, leaf, ctx) is Status.FAILURE
    assert ctx.failure_reason is None  # not "invalid_target": the leaf's error record says it
    assert leaf.error is not None and leaf.error["type"] == "TypeError"


def test_controller_leaf_errors_and_bad_targets(run_tree) -> None:
    world = World(seed=0, use_gl=False, objects=[])
    ctx = TaskContext(world)

    def make() -> object:
        raise ZeroDivisionError("oops")

    leaf = controller_leaf(ctx, "broken", make, 1.0)  # type: ignore[type-var]
    assert run_tree(world, leaf, ctx) is Status.FAILURE and ctx.failure_reason is None
    assert leaf.error is not None and leaf.error["type"] == "ZeroDivisionError"
    assert world.arm_mode == "hold"
    ctx = TaskContext(world)  # a missing plan is bad input: a reason, not an error
    assert run_tree(world, execute(ctx, "no_such_plan"), ctx) is Status.FAILURE
    assert ctx.failure_reason == "invalid_target" and "no_such_plan" in (ctx.failure_detail or "")


def test_a_raising_leaf_makes_the_outcome_an_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import tasks.grasp._plan as plan  # the fault goes in where plan_grasp calls the robot

    def broken(*_: object) -> list:
        raise TypeError("grasp_candidates broke")

    monkeypatch.setattr(plan, "grasp_candidates", broken)
    world = World(seed=0, realism="ideal", objects=["rock"], use_gl=False)
    out = execute_in_world(world, "grasp", {"object": "rock", "localize": "ground_truth"})
    assert not out.success and out.failure_reason == "error"
    assert out.error is not None and out.error["type"] == "TypeError"
    assert out.error["message"] == "grasp_candidates broke"
    assert str(out.error["path"]).endswith("plan_grasp")
    assert "grasp_candidates broke" in out.result["failure_detail"]
    assert out.to_dict()["error"]["path"] == out.error["path"]
