"""The first catalog tasks: home, move_joints, move_to_pose, look_at."""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from behaviors import Announce, Node
from robot import ARMS, make_transform, quat_wxyz_to_matrix, robot_joint_limits

from ._catalog import CATALOG, Task
from ._context import TaskContext
from ._planning_skills import execute, plan_to
from ._skills import check_pose_skill, hand_skill, look_at_skill, move_joints_skill

Finite = Annotated[float, Field(allow_inf_nan=False)]
# Reachable-workspace box around the robot [m]: anything else is a typo, not a target.
WORKSPACE_M = 2.0


class Params(BaseModel):
    """Task parameters are strict: no coercion (false is not a number), no unknown fields."""

    model_config = ConfigDict(strict=True, extra="forbid")


class HomeParams(Params):
    open_hand: bool = Field(True, description="open the fingers on the way")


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
        limits = robot_joint_limits(ARMS)
        bad = [
            f"{j}={v:.4f} not in [{limits[j][0]:.4f}, {limits[j][1]:.4f}]"
            for j, v in zip(ARMS.arm.joints, q, strict=True)
            if not limits[j][0] <= v <= limits[j][1]
        ]
        if bad:
            raise ValueError("joint target outside limits: " + "; ".join(bad))
        return q


Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]


def _in_workspace(p: list[float]) -> list[float]:
    if max(abs(c) for c in p) > WORKSPACE_M:
        raise ValueError(f"point {p} is outside the ±{WORKSPACE_M} m workspace around the robot")
    return p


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
        return _in_workspace(p)

    @field_validator("orientation_wxyz")
    @classmethod
    def _unit(cls, q: list[float]) -> list[float]:
        n = float(np.linalg.norm(q))
        if not 0.9 < n < 1.1:
            raise ValueError(f"orientation must be a unit quaternion (norm {n:.3f})")
        return [c / n for c in q]


class LookAtParams(Params):
    point: Vec3 = Field(..., description="world point to centre in the camera [m]")
    camera: Literal["tof", "head_rgb", "stereo_left", "stereo_right"] = "tof"

    @field_validator("point")
    @classmethod
    def _point(cls, p: list[float]) -> list[float]:
        return _in_workspace(p)


def _home(p: HomeParams, ctx: TaskContext) -> Node:
    move = move_joints_skill(ctx, ctx.world.home_configuration(), "move_home")
    return move * hand_skill(ctx, 0.0, 0.0, "open_hand") if p.open_hand else move


def _move_joints(p: MoveJointsParams, ctx: TaskContext) -> Node:
    return move_joints_skill(ctx, np.array(p.q), "move_joints")


def _move_to_pose(p: MoveToPoseParams, ctx: TaskContext) -> Node:
    T = make_transform(quat_wxyz_to_matrix(np.array(p.orientation_wxyz)), np.array(p.position))
    # The planning hierarchy (IK straight path, then CHOMP, then RRT) around the scene.
    return (
        plan_to(ctx, T, "plan")
        & Announce(execute(ctx, "plan", "move_arm"), "Caution, moving arm")
        & check_pose_skill(ctx, T, p.tolerance_m, np.deg2rad(p.tolerance_deg))
    )


def _look_at(p: LookAtParams, ctx: TaskContext) -> Node:
    return look_at_skill(ctx, np.array(p.point), p.camera)


for _task in (
    Task("home", "Home", "Move the arm to its home pose and open the hand.", HomeParams, _home),
    Task(
        "move_joints",
        "Move joints",
        "Move the arm to joint angles along a smooth trajectory.",
        MoveJointsParams,
        _move_joints,
    ),
    Task(
        "move_to_pose",
        "Move to pose",
        "Plan to a tool pose (IK straight path, then CHOMP, then RRT-Connect, around the "
        "scene), move there along a smooth joint trajectory, and check the true pose is within "
        "tolerance.",
        MoveToPoseParams,
        _move_to_pose,
    ),
    Task(
        "look_at",
        "Look at",
        "Pan and tilt the neck to centre a world point in a camera.",
        LookAtParams,
        _look_at,
    ),
):
    CATALOG.register(_task)
