"""Perception leaves: capture, detect, verify, localise (paper II-B).

Leaves write JSON-able results to the blackboard (shapes in robot/perception's docstring):
"candidates" (detected clusters, with "verified" once re-sampled) and "localized"
(name → pose and score). Compute runs in worker leaves inside ctx.phase("perception"); the
neck is aimed by `aim_neck_skill` (skills/_neck.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from behaviors import Behavior
from robot.perception import (
    Candidate,
    Localization,
    PerceptionError,
    check_names,
    detect,
    localize,
    object_models,
    observe,
    table_model,
    verify,
    voxel_downsample,
)

from .._context import TaskContext

MAX_CANDIDATES = 16
CONSOLE_POINTS = 400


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
