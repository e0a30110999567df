"""Task `move_to_pose`: plan to a tool pose, move there, check the true pose."""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import Field, field_validator

from behaviors import Announce, Node
from robot import make_transform, quat_wxyz_to_matrix

from ._catalog import Task
from ._context import TaskContext
from ._params import Finite, Params, Vec3, in_workspace
from .skills import check_pose_skill, execute, plan_to


class MoveToPoseParams(Params):
    position: Vec3 = Field(..., description="tool (ee_site) position in the world [m]")
    orientation_wxyz: Annotated[list[Finite], Field(min_length=4, max_length=4)] = Field(
        [0.0, 1.0, 0.0, 0.0],
        description="tool orientation (w, x, y, z); the default points the palm down",
    )
    tolerance_m: Finite = Field(0.01, gt=0.0, le=0.1, description="position tolerance [m]")
    tolerance_deg: Finite = Field(3.0, gt=0.0, le=30.0, description="orientation tolerance")

    @field_validator("position")
    @classmethod
    def _position(cls, p: list[float]) -> list[float]:
        return in_workspace(p)

    @field_validator("orientation_wxyz")
    @classmethod
    def _unit(cls, q: list[float]) -> list[float]:
        n = float(np.linalg.norm(q))
        if not 0.9 < n < 1.1:
            raise ValueError(f"orientation must be a unit quaternion (norm {n:.3f})")
        return [c / n for c in q]


def build(p: MoveToPoseParams, ctx: TaskContext) -> Node:
    T = make_transform(quat_wxyz_to_matrix(np.array(p.orientation_wxyz)), np.array(p.position))
    # The planning hierarchy (IK straight path, then CHOMP, then RRT) around the scene.
    return (
        plan_to(ctx, T, "plan")
        & Announce(execute(ctx, "plan", "move_arm"), "Caution, moving arm")
        & check_pose_skill(ctx, T, p.tolerance_m, np.deg2rad(p.tolerance_deg))
    )


TASK = Task(
    "move_to_pose",
    "Move to pose",
    "Plan to a tool pose (IK straight path, then CHOMP, then RRT-Connect, around the "
    "scene), move there along a smooth joint trajectory, and check the true pose is within "
    "tolerance.",
    MoveToPoseParams,
    build,
)
