"""Before the arm moves: check the request, localise the object, choose the grasp."""

from __future__ import annotations

import numpy as np

from behaviors import Behavior, Node
from robot import RobotError, make_transform, quat_wxyz_to_matrix
from robot.manipulation import grasp_candidates, reachable_above
from robot.perception import Localization

from ..detect_objects import DetectObjectsParams
from ..detect_objects import build as build_detect
from ._params import GraspAndPlaceParams
from ._record import GraspRun

TABLE_MARGIN_M = 0.03  # a place target at least this far inside the table's edges
HELD_ABOVE_M = 0.03  # an object this far above its resting height is taken as held


def check_request(g: GraspRun, place: GraspAndPlaceParams | None) -> Behavior:
    """The object is in the scene and on the table; a place target is on the table, known and
    reachable from above. Records the start height and time."""

    def run() -> bool:
        ctx, world, obj, rec = g.ctx, g.world, g.obj, g.rec
        if obj not in world.objects:
            return ctx.fail("not_detected", f"{obj} is not in this scene")
        pos, _ = world.object_pose(obj)
        rec.z0_m = float(pos[2])
        rec.t0_s = world.now()
        if pos[2] - world.table_height_m() > g.object_height_m() + HELD_ABOVE_M:
            return ctx.fail("already_grasped", f"{obj} is off the table (already grasped?)")
        if place is not None:
            xy = _target_xy(g, place)
            if xy is None:
                return ctx.fail("invalid_target", f"unknown target body {place.target!r}")
            if not world.surface().contains_xy(xy, TABLE_MARGIN_M):
                return ctx.fail(
                    "invalid_target", f"target {np.round(xy, 3).tolist()} is off the table"
                )
            rec.target_xy = xy
            if not reachable_above(world, xy):
                return ctx.fail(
                    "unreachable", f"no arm pose reaches above {np.round(xy, 3).tolist()}"
                )
        return True

    return Behavior(run, name="check_request")


def _target_xy(g: GraspRun, p: GraspAndPlaceParams) -> np.ndarray | None:
    if p.target_xy is not None:
        return np.asarray(p.target_xy, dtype=float)
    try:
        return np.asarray(g.world.body_pose(p.target), dtype=float)[:2, 3]
    except RobotError:
        return None


def find_object(g: GraspRun, localize: str) -> Node:
    """The `detect_objects` tree restricted to the object, or (ground_truth) its true pose;
    either leaves blackboard["object_pose"] or the localisations plan_grasp reads."""
    ctx, world, obj = g.ctx, g.world, g.obj
    if localize == "perception":
        return build_detect(DetectObjectsParams(objects=[obj], tolerance_m=0.2), ctx)

    def truth() -> bool:
        with ctx.phase("perception"):
            pos, quat = world.object_pose(obj)
            ctx.blackboard["object_pose"] = make_transform(quat_wxyz_to_matrix(quat), pos)
        return True

    return Behavior(truth, name=f"localize({obj})")


def plan_grasp(g: GraspRun, localize: str) -> Behavior:
    """Grasp candidates from the localised pose (best first); the first is the default."""

    def run() -> bool:
        ctx, world, obj, rec, bb = g.ctx, g.world, g.obj, g.rec, g.ctx.blackboard
        with ctx.phase("planning"):
            if localize == "perception":
                locs: dict[str, Localization] = bb.get("localizations", {})
                if obj not in locs:
                    return ctx.fail("not_detected", f"{obj} was not localised")
                bb["object_pose"] = np.asarray(locs[obj].T_world_object, dtype=float)
            T_obj = bb["object_pose"]
            pos, _ = world.object_pose(obj)
            rec.loc_err_m = float(np.linalg.norm(T_obj[:3, 3] - pos))
            ctx.result["localization_error_mm"] = rec.loc_err_m * 1e3
            rec.candidates = grasp_candidates(world, g.strategy, T_obj, g.object_height_m())
            rec.T_pre, rec.T_grasp = rec.candidates[0]
            bb["grasp_pose"] = rec.grasp().tolist()
        return True

    return Behavior(run, name="plan_grasp")
