"""Task `move_joints`: the arm to joint angles along a smooth trajectory."""

from __future__ import annotations

import numpy as np
from pydantic import Field, field_validator

from behaviors import Node
from robot import ARMS, robot_joint_limits

from ._catalog import Task
from ._context import TaskContext
from ._params import Finite, Params
from .skills import move_joints_skill


class MoveJointsParams(Params):
    q: list[Finite] = Field(
        ...,
        min_length=7,
        max_length=7,
        description="arm joint targets wam_j1..wam_j7 [rad], within the joint limits",
    )

    @field_validator("q")
    @classmethod
    def _within_limits(cls, q: list[float]) -> list[float]:
        # Checked against ARM-S (the only robot with a 7-joint arm the task is offered for);
        # the world's own limits are checked again when the leaf starts.
        limits = robot_joint_limits(ARMS)
        bad = [
            f"{j}={v:.4f} not in [{limits[j][0]:.4f}, {limits[j][1]:.4f}]"
            for j, v in zip(ARMS.arm.joints, q, strict=True)
            if not limits[j][0] <= v <= limits[j][1]
        ]
        if bad:
            raise ValueError("joint target outside limits: " + "; ".join(bad))
        return q


def build(p: MoveJointsParams, ctx: TaskContext) -> Node:
    return move_joints_skill(ctx, np.array(p.q), "move_joints")


TASK = Task(
    "move_joints",
    "Move joints",
    "Move the arm to joint angles along a smooth trajectory.",
    MoveJointsParams,
    build,
)
