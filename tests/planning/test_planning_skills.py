"""Planning leaf skills in behavior trees: plan/execute, guarded move, and failures as ctx.fail."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from behaviors import Status
from robot import World, make_transform
from tasks import TaskContext
from tasks.skills import execute, guarded_move, plan_to, servo_to

R_DOWN = np.diag([1.0, -1.0, -1.0])


def test_plan_execute_then_guarded_move_onto_the_table(tmp_path: Path, run_tree) -> None:
    world = World(seed=0, use_gl=False, objects=[], realism="ideal")
    ctx = TaskContext(world)
    T = make_transform(R_DOWN, np.array([0.6, 0.0, 0.95]))
    tree = (
        plan_to(ctx, T, "plan", ranking_path=tmp_path / "r.json")
        & execute(ctx, "plan")
        & guarded_move(ctx, np.array([0.0, 0.0, -1.0]), 3.0)
    )
    assert run_tree(world, tree, ctx) is Status.SUCCESS, (ctx.failure_reason, ctx.failure_detail)
    assert ctx.result["plan"]["layer"] == "ik"
    assert ctx.result["guarded_move"]["contact"]
    assert ctx.timings["planning"]["wall_s"] > 0 and ctx.timings["motion"]["sim_s"] > 0.2


def test_failures_become_reasons_not_exceptions(tmp_path: Path, run_tree) -> None:
    world = World(seed=0, use_gl=False, objects=[])
    ctx = TaskContext(world)
    far = make_transform(R_DOWN, np.array([1.8, 0.0, 0.9]))
    assert (
        run_tree(world, plan_to(ctx, far, ranking_path=tmp_path / "r.json"), ctx) is Status.FAILURE
    )
    assert ctx.failure_reason == "unreachable" and "no IK solution" in (ctx.failure_detail or "")
    ctx = TaskContext(world)
    assert run_tree(world, plan_to(ctx, np.full((4, 4), np.nan)), ctx) is Status.FAILURE
    assert ctx.failure_reason == "invalid_input"
    ctx = TaskContext(world)
    assert run_tree(world, guarded_move(ctx, np.zeros(3), 3.0), ctx) is Status.FAILURE
    assert ctx.failure_reason == "invalid_target" and "direction" in (ctx.failure_detail or "")
    ctx = TaskContext(world)
    assert run_tree(world, execute(ctx, "missing_key"), ctx) is Status.FAILURE
    assert ctx.failure_reason == "invalid_target"
    ctx = TaskContext(world)
    # Moving up into free air: no contact within the allowed distance.
    up = guarded_move(ctx, np.array([0.0, 0.0, 1.0]), 3.0, speed_m_s=0.05, max_distance_m=0.03)
    assert run_tree(world, up, ctx) is Status.FAILURE and ctx.failure_reason == "no_contact"
    ctx = TaskContext(world)
    goal = world.true_ee_pose()
    goal[:3, 3] += [0.0, 0.04, 0.0]
    assert run_tree(world, servo_to(ctx, goal), ctx) is Status.SUCCESS
