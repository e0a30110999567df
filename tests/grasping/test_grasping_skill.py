"""reach_envelope in full physics: the leaf and the catalog task reach the envelope; bad,
degenerate and unreachable envelopes fail with a reason while the arm holds."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from behaviors import Executor, Status
from robot import World
from robot.grasping import Envelope, RadialBand, top_envelope
from tasks import CATALOG, TaskContext, execute_in_world
from tasks.skills import reach_envelope


def _tick(world: World, ctx: TaskContext, tree: object, max_s: float = 12.0) -> Status:
    with Executor(tree, clock=world, blackboard=ctx.blackboard) as ex:  # type: ignore[arg-type]
        t0 = world.now()
        while not ex.done and world.now() - t0 < max_s:
            world.run_for(0.02)
            ex.step(world.now())
        assert ex.result is not None
        return ex.result


def test_reach_envelope_task_in_full_physics() -> None:
    world = World(seed=1, realism="realistic", use_gl=False)
    out = execute_in_world(world, "reach_envelope", {"object": "maglite"})
    assert out.success, (out.failure_reason, out.result)
    assert out.result["envelope"] == "cylinder_side"
    assert out.result["min_distance_mm"] > 0
    assert 0 < out.timings["motion"]["sim_s"] < 4.0
    assert world.controller.mode.value == "hold"
    assert np.abs(world.joint_velocities()[:7]).max() < 0.5


def test_unreachable_and_degenerate_envelopes_fail_and_hold() -> None:
    world = World(use_gl=False)
    ctx = TaskContext(world)
    far = top_envelope([2.5, 0.0, 0.8], 0.02)
    assert _tick(world, ctx, reach_envelope(ctx, far, timeout_s=4.0)) is Status.FAILURE
    assert ctx.failure_reason in ("infeasible", "timeout")
    assert world.controller.mode.value == "hold"

    ctx = TaskContext(world)

    def degenerate() -> Envelope:
        return Envelope(
            "shell", (RadialBand(np.array([0.5, 0, 0.8]), np.array([1.0, 0, 0]), 0, 0),)
        )

    assert _tick(world, ctx, reach_envelope(ctx, degenerate)) is Status.FAILURE
    assert ctx.failure_reason == "infeasible"
    assert "zero or negative radius" in (ctx.failure_detail or "")

    ctx = TaskContext(world)

    def nan_target() -> Envelope:
        return top_envelope([np.nan, 0.0, 0.8], 0.02)

    assert _tick(world, ctx, reach_envelope(ctx, nan_target)) is Status.FAILURE
    assert ctx.failure_reason == "infeasible" and "finite" in (ctx.failure_detail or "")
    assert world.controller.mode.value == "hold"


def test_task_params_are_strict() -> None:
    spec = CATALOG.get("reach_envelope")
    with pytest.raises(ValidationError, match="'maglite', 'ball'"):
        spec.parse({"object": "hamer"})
    with pytest.raises(ValidationError, match="speed"):
        spec.parse({"object": "maglite", "speed": 2})
    assert spec.parse({"object": "ball"}).kind == "auto"  # type: ignore[attr-defined]
