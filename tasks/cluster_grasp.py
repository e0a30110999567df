"""Task `cluster_grasp`: take one item out of a tightly packed cluster of goods (APPLE IV).

    record_ground_truth
    & Announce(move_to_sensing_pose, "Moving to the sensing pose")
    & Announce(capture_palm_depth & detect_cluster, "Detecting the cluster")
    & Announce(open_gripper & pre_grasp & approach, "Caution, moving arm")
    & Announce(grasp_sequence, "Grasping one item")           (Fig. 4, soft wrist)
    & Announce(extract & lift, "Lifting")     (3 cm back out along the approach, then up)
    & judge

Phase timings as APPLE reports them: perception (t^p), approach (t^m, the `motion` phase),
grasp execution (close, optional separation, pull-in, firm close and the lift: `grasp`), total.

Failure reasons: ``not_found`` (no cluster, or not the product asked for), ``unreachable``
(no envelope for the approach could be built) or ``infeasible`` (the stack of tasks cannot get
the palm into it), ``timeout`` (the approach did not finish; a lift that stops short is left
to the judge), ``not_grasped`` (the
fingers closed on nothing), ``dropped`` (no item rose by `min_lift_m`), ``multiple`` (more than
one item came up), ``knocked_over`` (a neighbour tipped over), ``estop``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field

from behaviors import Announce, Behavior, ForceSuccess, Node
from robot import quat_wxyz_to_matrix
from robot.scenes import Product

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .skills import (
    GraspSettings,
    approach_and_grasp_skill,
    belt_gripper,
    cluster_envelopes,
    detect_cluster_skill,
    lift_skill,
    linear_move_skill,
    move_joints_skill,
    sense_cluster_skill,
)

KNOCKED_TILT_DEG = 30.0  # a neighbour leaning this far has fallen (or will)
HELD_NEAR_M = 0.12  # an item this close to the palm origin is in the hand
# Back out of the cluster before lifting: lifted straight from among its neighbours, the item
# and the fingers' outsides dragged the neighbours up by friction and tipped them.
EXTRACT_M = 0.03


class ClusterGraspParams(Params):
    product: Product | None = Field(
        None, description="the product expected on the platform (None: whatever is there)"
    )
    grasp_height_m: float = Field(
        0.085,
        ge=0.07,
        le=0.13,
        allow_inf_nan=False,
        description="palm origin height above the platform while grasping [m]",
    )
    lift_m: float = Field(0.08, ge=0.05, le=0.2, allow_inf_nan=False, description="lift [m]")
    min_lift_m: float = Field(
        0.05, ge=0.01, le=0.15, allow_inf_nan=False, description="lift that counts [m]"
    )
    low_current: float = Field(0.15, gt=0.0, le=0.5, allow_inf_nan=False)
    high_current: float = Field(1.0, ge=0.5, le=1.0, allow_inf_nan=False)
    wrist_stiffness: float = Field(
        0.05,
        ge=0.01,
        le=1.0,
        allow_inf_nan=False,
        description="horizontal wrist stiffness while grasping, as a fraction of the servo's",
    )
    separation: bool = Field(True, description="separate two items with opposite belts")
    approach_timeout_s: float = Field(8.0, gt=0.0, le=30.0, allow_inf_nan=False)


def build(p: ClusterGraspParams, ctx: TaskContext) -> Node:
    w = ctx.world
    truth: dict[str, Any] = {}
    envs: dict[str, Any] = {}

    def record() -> bool:
        # Ground truth for the judge only; no leaf that acts reads it.
        belt_gripper(ctx)
        truth["start"] = {n: w.object_pose(n)[0].copy() for n in w.objects}
        return True

    def envelope(which: str) -> Any:
        def get() -> Any:
            if not envs:
                envs["pre"], envs["grasp"] = cluster_envelopes(
                    ctx.blackboard["cluster"], p.grasp_height_m
                )
            return envs[which]

        return get

    def judge() -> bool:
        return _judge(ctx, truth["start"], p.min_lift_m)

    settings = GraspSettings(
        low_current=p.low_current,
        high_current=p.high_current,
        wrist_stiffness=p.wrist_stiffness,
        separate=p.separation,
    )
    t = p.approach_timeout_s
    return (
        Behavior(record, name="record_ground_truth")
        & Announce(
            move_joints_skill(ctx, w.home_configuration(), name="move_to_sensing_pose"),
            "Moving to the sensing pose",
        )
        & Announce(
            sense_cluster_skill(ctx) & detect_cluster_skill(ctx, p.product),
            "Detecting the cluster",
        )
        & approach_and_grasp_skill(ctx, envelope, settings, t, "Grasping one item")
        # The lift only shows whether the grasp holds (APPLE's "brief lifting phase"): the
        # judge measures how far the item rose, so a lift that stops short is not a failure.
        & Announce(
            ForceSuccess(
                linear_move_skill(
                    ctx,
                    lambda: -EXTRACT_M * ctx.blackboard["cluster"].approach_dir,
                    name="extract",
                    phase="grasp",
                )
            )
            & ForceSuccess(lift_skill(ctx, p.lift_m)),
            "Lifting",
        )
        & Behavior(judge, name="judge")
    )


def _tilt_deg(quat_wxyz: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(quat_wxyz_to_matrix(quat_wxyz)[2, 2], -1, 1))))


def _judge(ctx: TaskContext, start: dict[str, np.ndarray], min_lift_m: float) -> bool:
    """Ground truth: exactly one item up by `min_lift_m` and in the hand; no neighbour over."""
    w = ctx.world
    palm = w.site_pose(w.robot_spec.ee_site)[:3, 3]
    lifted, knocked = [], []
    for name, p0 in start.items():
        pos, quat = w.object_pose(name)
        if pos[2] - p0[2] >= min_lift_m and np.linalg.norm(pos - palm) < HELD_NEAR_M:
            lifted.append(name)
        elif _tilt_deg(quat) > KNOCKED_TILT_DEG:
            knocked.append(name)
    moved = {n: float(np.linalg.norm(w.object_pose(n)[0][:2] - p0[:2])) for n, p0 in start.items()}
    ctx.result.update(
        lifted=lifted,
        knocked_over=knocked,
        neighbours_moved_max_mm=1e3
        * max((m for n, m in moved.items() if n not in lifted), default=0.0),
    )
    if lifted:
        ctx.result["item"] = lifted[0]
        ctx.result["lift_mm"] = 1e3 * float(w.object_pose(lifted[0])[0][2] - start[lifted[0]][2])
    if not lifted:
        return ctx.fail("dropped", f"no item rose by {min_lift_m * 1e3:.0f} mm in the hand")
    if len(lifted) > 1:
        return ctx.fail("multiple", f"{len(lifted)} items came up: {', '.join(lifted)}")
    if knocked:
        return ctx.fail("knocked_over", f"neighbours tipped over: {', '.join(knocked)}")
    return True


TASK = Task(
    "cluster_grasp",
    "Cluster grasp",
    "Take one item out of a packed cluster of goods (APPLE IV): detect the cluster from the "
    "palm camera at the sensing pose, approach its edge item reactively into the Fig. 3(c) "
    "cluster envelope, close the belt gripper on a low current under a soft horizontal wrist, "
    "separate two items with opposite belts if the finger gap says so, pull in, close firmly, "
    "lift; judged on ground truth (one item up, no neighbour over).",
    ClusterGraspParams,
    build,
    requires=frozenset({"arm", "belt_gripper", "depth_camera"}),
)
