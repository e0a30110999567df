"""Task `reach_envelope`: the palm into an object's grasp envelope, reactively (APPLE III-B)."""

from __future__ import annotations

from typing import Literal, get_args

from pydantic import Field

from behaviors import Announce, Node
from robot import BENCH_OBJECTS, BenchObject
from robot.grasping import Envelope, object_envelope

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .skills import REACH_TIMEOUT_S, check_in_envelope_skill, reach_envelope


class ReachEnvelopeParams(Params):
    object: BenchObject = Field(..., description="the object whose envelope to reach")
    kind: Literal["auto", "cylinder_side", "top", "box"] = Field(
        "auto", description="envelope shape (auto: from the object's dimensions)"
    )
    timeout_s: float = Field(REACH_TIMEOUT_S, gt=0.0, le=60.0, allow_inf_nan=False)


def build(p: ReachEnvelopeParams, ctx: TaskContext) -> Node:
    cache: dict[str, Envelope] = {}

    def env() -> Envelope:
        # Sized from the object where it is when the leaf starts, then fixed for the approach.
        if "env" not in cache:
            cache["env"] = object_envelope(ctx.world, p.object, p.kind)
        return cache["env"]

    return Announce(
        reach_envelope(ctx, env, target=p.object, timeout_s=p.timeout_s),
        "Caution, moving arm",
    ) & check_in_envelope_skill(ctx, env)


TASK = Task(
    "reach_envelope",
    "Reach grasp envelope",
    "Move the palm into the object's grasp envelope (APPLE Fig. 3) with the reactive "
    "stack-of-tasks controller: joint limits and collision distances first, the envelope "
    "second, posture last; no planning step.",
    ReachEnvelopeParams,
    build,
)

assert set(get_args(BenchObject)) == set(BENCH_OBJECTS), "keep the object list in step"
