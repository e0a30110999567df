"""Perception leaves and the `detect_objects` task: survey, verify, localise (paper II-B).

Leaves write JSON-able results to the blackboard (shapes in robot/perception's docstring):
"candidates" (detected clusters, with "verified" once re-sampled) and "localized"
(name → pose and score). Compute runs in worker leaves inside ctx.phase("perception");
neck motion runs in generator leaves that yield while the neck moves.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Any

import numpy as np
from pydantic import Field, field_validator

from behaviors import Announce, Behavior, ForceSuccess, Loop, Node
from robot import BENCH_OBJECTS, LimitError, look_at, make_transform, quat_wxyz_to_matrix
from robot.perception import (
    Candidate,
    Localization,
    PerceptionError,
    check_names,
    detect,
    localize,
    object_models,
    observe,
    pose_errors,
    table_model,
    verify,
    voxel_downsample,
)

from ._catalog import CATALOG, Task
from ._context import TaskContext
from ._motion_tasks import Params

NECK_TIMEOUT_S = 4.0
# The neck's PD holds a small steady-state gravity error (~0.2 deg in tilt, realistic preset):
# settle on speed, with a loose bound on the error.
NECK_SETTLED_RAD = np.deg2rad(1.0)
NECK_SETTLED_SPEED = 0.01
SURVEY_POINTS_M = ((0.6, -0.25), (0.6, 0.25))  # two pans cover the bench table with overlap
MAX_CANDIDATES = 16
CONSOLE_POINTS = 400


def _q_full(ctx: TaskContext) -> np.ndarray:
    s = ctx.world.state()
    return np.concatenate([s.q_arm_rad, s.q_hand_rad, s.q_neck])


def aim_neck_skill(
    ctx: TaskContext, target: Callable[[], np.ndarray | None], name: str = "aim_neck"
) -> Behavior:
    """Centre a world point (given when the leaf starts) in the depth camera; wait to settle."""

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        p = target()
        if p is None:
            return ctx.fail("not_detected", "no point to look at")
        try:
            res = look_at(world.robot, _q_full(ctx), np.asarray(p, dtype=float), "tof")
        except LimitError as exc:
            return ctx.fail("invalid_target", str(exc))
        if not res.success:
            return ctx.fail("unreachable", "the neck cannot centre that point in the camera")
        world.set_neck(res.q_neck)
        deadline = world.now() + NECK_TIMEOUT_S
        with ctx.phase("motion"):
            while world.now() < deadline:
                s = world.state()
                if (
                    np.abs(s.q_neck - res.q_neck).max() < NECK_SETTLED_RAD
                    and np.abs(world.joint_velocities()[-4:]).max() < 0.02
                ):
                    return True
                yield
        return ctx.fail("timeout", "the neck did not settle")

    return Behavior(run, name=name)


def capture_skill(ctx: TaskContext, key: str, name: str = "capture") -> Behavior:
    """Take a depth view (robot self-filtered) and append it to blackboard[key]."""

    def run() -> bool:
        with ctx.phase("perception"):
            try:
                obs = observe(ctx.world)
            except PerceptionError as exc:
                return ctx.fail(exc.reason, str(exc))
        views = list(ctx.blackboard.get(key, []))
        views.append(obs)
        ctx.blackboard[key] = views
        return True

    return Behavior(run, name=name)


def _candidate_entry(c: Candidate, verified: bool) -> dict[str, Any]:
    d = c.to_dict()
    d["verified"] = verified
    pts = voxel_downsample(c.points_world_m, 0.01)[:CONSOLE_POINTS]
    d["points"] = np.round(pts, 4).tolist()
    return d


def detect_objects_skill(ctx: TaskContext, views_key: str = "survey_views") -> Behavior:
    """Worker leaf: stitched survey views → candidates (blackboard "candidates")."""
    models = object_models(ctx.world.scene)

    def run() -> bool:
        with ctx.phase("perception"):
            try:
                det = detect(
                    ctx.blackboard.get(views_key, []),
                    table_model(ctx.world),
                    models,
                    ctx.world.realism.depth_noise_sigma_m,
                    seed=ctx.world.seed,
                )
            except PerceptionError as exc:
                return ctx.fail(exc.reason, str(exc))
        ctx.blackboard["camera_fix"] = det.camera_fix  # the head camera's extrinsic fix
        ctx.blackboard["candidate_objects"] = det.candidates[:MAX_CANDIDATES]
        ctx.blackboard["candidates"] = [_candidate_entry(c, False) for c in det.candidates]
        ctx.blackboard["queue"] = list(range(min(len(det.candidates), MAX_CANDIDATES)))
        ctx.result["n_candidates"] = len(det.candidates)
        if not det.candidates:
            return ctx.fail("not_detected", "no object-sized cluster on the table")
        return True

    return Behavior(run, name="detect_objects", worker=True)


def verify_skill(ctx: TaskContext, index: Callable[[], int]) -> Behavior:
    """Worker leaf: re-segment the newest (centred) view around candidate index()."""
    models = object_models(ctx.world.scene)

    def run() -> bool:
        i = index()
        cand: Candidate = ctx.blackboard["candidate_objects"][i]
        with ctx.phase("perception"):
            try:
                vc, seg = verify(
                    cand,
                    ctx.blackboard["verify_views"][-1],
                    table_model(ctx.world),
                    models,
                    ctx.world.realism.depth_noise_sigma_m,
                    seed=ctx.world.seed + i,
                    camera_fix=ctx.blackboard.get("camera_fix"),
                )
            except PerceptionError as exc:
                return ctx.fail(exc.reason, str(exc))
        if vc is None:
            return ctx.fail(
                "not_verified", f"candidate {i} vanished or changed size on re-sampling"
            )
        ctx.blackboard["verified"] = {**ctx.blackboard.get("verified", {}), i: (vc, seg)}
        entries = list(ctx.blackboard["candidates"])
        entries[i] = _candidate_entry(vc, True)
        ctx.blackboard["candidates"] = entries
        return True

    return Behavior(run, name="verify", worker=True)


def localize_skill(
    ctx: TaskContext, name: str | None = None, index: Callable[[], int] | None = None
) -> Behavior:
    """Worker leaf: localise verified candidates (one, or all) as `name` (or any object).

    Several candidates for one name: the best match score is the solution (paper II-B).
    """
    models = object_models(ctx.world.scene)

    def run() -> bool:
        try:
            names = check_names(name, models)
        except PerceptionError as exc:
            return ctx.fail(exc.reason, str(exc))
        verified: dict[int, Any] = ctx.blackboard.get("verified", {})
        keys = [index()] if index is not None else list(verified)
        table = table_model(ctx.world)
        found: dict[str, Localization] = dict(ctx.blackboard.get("localizations", {}))
        with ctx.phase("perception"):
            for k in keys:
                if k not in verified:
                    continue
                vc, seg = verified[k]
                try:
                    loc = localize(
                        vc,
                        seg.camera_centre_world_m,
                        table,
                        models,
                        names,
                        observation=seg.observation,
                        view=seg,
                    )
                except PerceptionError as exc:
                    return ctx.fail(exc.reason, str(exc))
                if loc is not None and (loc.name not in found or loc.score > found[loc.name].score):
                    found[loc.name] = loc
        ctx.blackboard["localizations"] = found
        ctx.blackboard["localized"] = {n: f.to_dict() for n, f in found.items()}
        if name is not None and name not in found:
            return ctx.fail("not_detected", f"no candidate matched {name!r} well enough")
        return bool(found) or index is not None or ctx.fail("not_detected", "nothing localised")

    return Behavior(run, name=f"localize({name})" if name else "localize", worker=True)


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


def _build(p: DetectObjectsParams, ctx: TaskContext) -> Node:
    h = ctx.world.table_height_m()
    survey: Node = capture_skill(ctx, "survey_views", "capture_view")

    def aim_at(xy: tuple[float, float]) -> Callable[[], np.ndarray | None]:
        return lambda: np.array([xy[0], xy[1], h])

    if p.survey:
        steps = [
            aim_neck_skill(ctx, aim_at(xy), f"survey_{i}")
            & capture_skill(ctx, "survey_views", f"capture_{i}")
            for i, xy in enumerate(SURVEY_POINTS_M)
        ]
        survey = steps[0]
        for s in steps[1:]:
            survey = survey & s
    current = {"i": -1}

    def pop() -> bool:
        q = ctx.blackboard.get("queue", [])
        if not q:
            return False
        current["i"] = q[0]
        ctx.blackboard["queue"] = q[1:]
        return True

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


CATALOG.register(
    Task(
        "detect_objects",
        "Detect objects",
        "Survey the table with the neck, detect object candidates, verify each by re-centring "
        "the camera on it, and localise the known objects (name, pose, match score).",
        DetectObjectsParams,
        _build,
    )
)
