"""Task `detect_objects`: survey the table, detect candidates, verify and localise each."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pydantic import Field, field_validator

from behaviors import Announce, Behavior, ForceSuccess, Loop, Node
from robot import BENCH_OBJECTS, make_transform, quat_wxyz_to_matrix
from robot.perception import Candidate, Localization, explained_by, object_models, pose_errors

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .skills import (
    MAX_CANDIDATES,
    aim_neck_skill,
    capture_skill,
    detect_objects_skill,
    localize_skill,
    verify_skill,
)

# Two pans, this far either side of the work surface's centre, cover the bench table with overlap.
SURVEY_OFFSETS_Y_M = (-0.25, 0.25)


class DetectObjectsParams(Params):
    survey: bool = Field(True, description="pan the neck over the table before detecting")
    objects: list[str] | None = Field(
        None, description="object names that must be found (default: report whatever is found)"
    )
    tolerance_m: float = Field(0.02, gt=0.0, le=0.2, description="ground-truth position check")

    @field_validator("objects")
    @classmethod
    def _known(cls, v: list[str] | None) -> list[str] | None:
        if v is not None:
            bad = [n for n in v if n not in BENCH_OBJECTS]
            if bad:
                raise ValueError(f"unknown object {bad[0]!r}; known: {', '.join(BENCH_OBJECTS)}")
        return v


def build(p: DetectObjectsParams, ctx: TaskContext) -> Node:
    table = ctx.world.surface()
    h = table.top_z_m
    cx, cy = table.center_xy_m
    survey_points = [(cx, cy + dy) for dy in SURVEY_OFFSETS_Y_M]
    survey: Node = capture_skill(ctx, "survey_views", "capture_view")

    def aim_at(xy: tuple[float, float]) -> Callable[[], np.ndarray | None]:
        return lambda: np.array([xy[0], xy[1], h])

    if p.survey:
        steps = [
            aim_neck_skill(ctx, aim_at(xy), f"survey_{i}")
            & capture_skill(ctx, "survey_views", f"capture_{i}")
            for i, xy in enumerate(survey_points)
        ]
        survey = steps[0]
        for s in steps[1:]:
            survey = survey & s
    current = {"i": -1}
    models = object_models(ctx.world.scene)

    def pop() -> bool:
        """The next candidate to verify; candidates already explained by an object localised
        before them (largest first: a handle after its case) are parts of it, not objects,
        and are marked `part_of` rather than localised on their own."""
        q = list(ctx.blackboard.get("queue", []))
        cands: list[Candidate] = ctx.blackboard["candidate_objects"]
        found: dict[str, Localization] = ctx.blackboard.get("localizations", {})
        while q:
            i = q.pop(0)
            owner = next(
                (n for n, loc in found.items() if explained_by(cands[i], loc, models[n])), None
            )
            if owner is None:
                current["i"] = i
                ctx.blackboard["queue"] = q
                return True
            entries = list(ctx.blackboard["candidates"])
            entries[i] = {**entries[i], "part_of": owner}
            ctx.blackboard["candidates"] = entries
            ctx.result["n_parts"] = ctx.result.get("n_parts", 0) + 1
        ctx.blackboard["queue"] = q
        return False

    def queue_empty() -> bool:
        return not ctx.blackboard.get("queue", [])

    def centroid() -> np.ndarray | None:
        c: Candidate = ctx.blackboard["candidate_objects"][current["i"]]
        return c.centroid_world_m

    one = (
        Behavior(pop, name="next_candidate")
        & aim_neck_skill(ctx, centroid, "centre_on_candidate")
        & capture_skill(ctx, "verify_views", "resample")
        & verify_skill(ctx, lambda: current["i"])
        & localize_skill(ctx, index=lambda: current["i"])
    )
    verify_all = Loop(
        ForceSuccess(one) & Behavior(queue_empty, name="all_verified"),
        max_attempts=MAX_CANDIDATES + 1,
        name="verify_each",
    )

    def report() -> bool:
        found: dict[str, Localization] = ctx.blackboard.get("localizations", {})
        objs = []
        worst = 0.0
        for n, loc in sorted(found.items()):
            entry = loc.to_dict()
            if n in ctx.world.objects:  # ground truth check (simulation only)
                pos, quat = ctx.world.object_pose(n)
                pe, re = pose_errors(
                    n, loc.T_world_object, make_transform(quat_wxyz_to_matrix(quat), pos)
                )
                entry.update(pos_err_mm=pe * 1e3, rot_err_deg=float(np.rad2deg(re)))
                worst = max(worst, pe)
            else:
                entry.update(pos_err_mm=None, rot_err_deg=None)
            objs.append(
                {k: entry[k] for k in ("name", "pose", "score", "pos_err_mm", "rot_err_deg")}
            )
        ctx.result["objects"] = objs
        ctx.failure_reason = ctx.failure_detail = None  # per-candidate misses are not the task's
        missing = [n for n in (p.objects or []) if n not in found]
        if missing:
            return ctx.fail("not_detected", f"not found: {', '.join(missing)}")
        if not found:
            return ctx.fail("not_detected", "no object localised")
        wrong = [o["name"] for o in objs if o["pos_err_mm"] is None]
        if wrong:
            return ctx.fail(
                "misidentified", f"reported objects not on the table: {', '.join(wrong)}"
            )
        if worst > p.tolerance_m:
            return ctx.fail("mislocalized", f"an object is {worst * 1e3:.1f} mm off")
        return True

    return (
        Announce(survey, "Surveying the table")
        & detect_objects_skill(ctx)
        & verify_all
        & Behavior(report, name="report")
    )


TASK = Task(
    "detect_objects",
    "Detect objects",
    "Survey the table with the neck, detect object candidates, verify each by re-centring "
    "the camera on it, and localise the known objects (name, pose, match score).",
    DetectObjectsParams,
    build,
    requires=frozenset({"neck", "depth_camera"}),
)
