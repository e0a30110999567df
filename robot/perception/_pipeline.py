"""Detect → verify → localise (paper II-B): composed functions over world-frame point clouds.

Each view is first corrected with its own table plane (the head camera's calibration error
tilts and lifts the cloud; the plane pins tilt and height), then split into table and object
points. Detection groups stitched object points into size-filtered candidates; verification
re-segments a view centred on one candidate; localisation matches height-map templates of
every size-compatible model, refines the best few with viewpoint-constrained ICP and keeps
the best score.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._spatial import FloatArray, matrix_to_quat_wxyz
from ._calibration import CameraCorrection, apply_camera_correction, estimate_camera_correction
from ._cloud import Observation, TableModel, crop_table_region, voxel_downsample
from ._clusters import CELL_M, extent_compatible, footprint_extent, grid_components
from ._colour import colour_score
from ._errors import PerceptionError
from ._icp import DepthImage, IcpResult, refine_pose
from ._models import ObjectModel, check_names
from ._plane import Plane, fit_table_plane, plane_correction, transform_points
from ._templates import CELL_M as TEMPLATE_CELL_M
from ._templates import (
    MIN_HEIGHT_M,
    best_yaws,
    load_library,
    match_templates,
    observed_height_map,
    shift_search,
)

VOXEL_M = 0.005
MIN_CLUSTER_POINTS = 12
# Correct poses score 0.75-0.9 (about 0.55 when partly hidden); poses 3.6 cm or 34° off
# score under 0.42 (tests/perception/test_perception_scene.py).
SCORE_MIN = 0.48
COLOUR_WEIGHT = 0.25  # exponent of the colour term when an RGB frame is available
HYPOTHESES_PER_MODEL = 2
RMSE_SCALE_M = 0.02
# A pose whose model surface the depth image sees through (the table behind a screwdriver's
# shaft that the flipped pose puts there) loses this much score per unit of that fraction.
FREE_SPACE_WEIGHT = 2.0
MODEL_PRUNE = 0.6  # models whose best template score is below this × the best are skipped
FLAT_TEMPLATE = 0.03  # template scores this flat over yaw: one start (yaw does not matter)
# Stitched survey clusters grow a little (two views' residual misalignment, points by the arm):
# detection's size bound is looser; verification re-checks one view with the strict bound.
DETECT_SLACK_M = 0.07
# The strict bound (one view): a tall object's oblique side points widen its footprint's PCA
# box (a floodlight measured 4.6 cm over its short side).
SIZE_SLACK_M = 0.05
MIN_MODEL_FRAC = 0.25  # verify's lower size bound, per model: a ball never tries the shovel
AXIAL_RATIO = 5.0  # models this elongated (long / short) also start shifted along the axis
AXIAL_SHIFT_M = 0.02
SHRINK_M = 0.03  # a re-sampled cluster this much shorter than its candidate saw less of it


@dataclass(frozen=True)
class SegmentedView:
    """One view after the table correction: object points and where the camera was."""

    object_points_m: FloatArray = field(repr=False)
    at_border: NDArray[np.bool_] = field(repr=False)
    camera_centre_world_m: FloatArray
    T_corrected_believed: FloatArray
    plane: Plane = field(repr=False)
    n_table_points: int
    observation: Observation = field(repr=False)


def depth_image(view: SegmentedView) -> DepthImage | None:
    """The view's depth image with its camera in the view's table-corrected frame."""
    obs = view.observation
    if obs.depth_m is None or obs.K is None:
        return None
    T_world_camera = view.T_corrected_believed @ obs.T_world_camera
    return DepthImage(obs.depth_m, obs.K, np.asarray(np.linalg.inv(T_world_camera), dtype=float))


@dataclass(frozen=True)
class Candidate:
    centroid_world_m: FloatArray
    extent_m: FloatArray  # (long, short, height) [m]
    n_points: int
    points_world_m: FloatArray = field(repr=False, compare=False)
    truncated: bool = False  # touches the image border: may continue outside the view
    yaw_rad: float = 0.0  # long axis of the footprint

    def to_dict(self) -> dict[str, Any]:
        return {
            "centroid": [float(v) for v in self.centroid_world_m],
            "extent": [float(v) for v in self.extent_m],
            "n_points": int(self.n_points),
            "truncated": bool(self.truncated),
            "yaw_rad": float(self.yaw_rad),
        }


@dataclass(frozen=True)
class Localization:
    name: str
    T_world_object: FloatArray
    score: float  # the match quality: geometric (fitness, coverage) and colour when known
    fitness: float
    rmse: float
    coverage: float = 0.0
    template_score: float = 0.0
    colour_score: float | None = None
    candidate: Candidate | None = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        T = self.T_world_object
        return {
            "name": self.name,
            "pose": {
                "pos": [float(v) for v in T[:3, 3]],
                "quat_wxyz": [float(v) for v in matrix_to_quat_wxyz(T[:3, :3])],
            },
            "score": float(self.score),
            "fitness": float(self.fitness),
            "rmse_m": float(self.rmse),
            "coverage": float(self.coverage),
            "template_score": float(self.template_score),
            "colour_score": None if self.colour_score is None else float(self.colour_score),
        }


@dataclass
class Detection:
    candidates: list[Candidate]
    rejected: list[Candidate]
    views: list[SegmentedView]
    timings_ms: dict[str, float] = field(default_factory=dict)
    # The head camera's extrinsic fix found from the table edges in the survey views (None:
    # no view showed enough of the edges); pass it to `verify` for every later view.
    camera_fix: CameraCorrection | None = None


def segment_view(
    obs: Observation, table: TableModel, sigma_m: float = 0.0, seed: int = 0
) -> SegmentedView:
    """Fit the table plane, correct the view with it, keep the points above the table."""
    crop = crop_table_region(obs.points_world_m, table)
    pts = obs.points_world_m[crop]
    plane = fit_table_plane(pts, table.height_m, sigma_m, seed=seed)
    T = plane_correction(plane, obs.camera_centre_world_m, table.height_m)
    corrected = transform_points(T, pts)
    inside = np.all(np.abs(corrected[:, :2] - table.centre_xy_m) <= table.half_xy_m, axis=1)
    above = inside & (corrected[:, 2] > table.height_m + max(MIN_HEIGHT_M, 3.0 * sigma_m))
    return SegmentedView(
        corrected[above],
        obs.at_border[crop][above],
        transform_points(T, obs.camera_centre_world_m[None])[0],
        T,
        plane,
        int(plane.inliers.sum()),
        obs,
    )


def make_candidate(points: FloatArray, truncated: bool, table_height_m: float) -> Candidate:
    ext_xy, yaw = footprint_extent(points)
    height = float(points[:, 2].max() - table_height_m)
    return Candidate(
        points.mean(axis=0),
        np.array([ext_xy[0], ext_xy[1], height]),
        len(points),
        points,
        truncated,
        yaw,
    )


def _plausible(c: Candidate, models: dict[str, ObjectModel], slack_m: float = SIZE_SLACK_M) -> bool:
    # A truncated cluster shows only part of its object: only the upper size bound applies.
    min_frac = 0.0 if c.truncated else 0.25
    return any(
        extent_compatible(c.extent_m, m.extent_m, slack_m, min_frac) for m in models.values()
    )


def detect(
    views: Sequence[Observation],
    table: TableModel,
    models: dict[str, ObjectModel],
    sigma_m: float = 0.0,
    cell_m: float = CELL_M,
    seed: int = 0,
    calibrate: bool = True,
) -> Detection:
    """Survey views → stitched object points → connected components → size-filtered candidates.

    With `calibrate`, the head camera's extrinsic error is first estimated from the views'
    table plane and edges (`estimate_camera_correction`) and every view is corrected with it.
    """
    if len(views) == 0:
        raise PerceptionError("no_depth", "detection needs at least one view")
    t0 = time.process_time()
    fix = estimate_camera_correction(views, table, sigma_m, seed) if calibrate else None
    tc = time.process_time()
    seg = [
        segment_view(apply_camera_correction(v, fix), table, sigma_m, seed + i)
        for i, v in enumerate(views)
    ]
    t1 = time.process_time()
    pts = np.concatenate([s.object_points_m for s in seg])
    border = np.concatenate([s.at_border for s in seg])
    groups = grid_components(pts, cell_m, MIN_CLUSTER_POINTS) if len(pts) else []
    t2 = time.process_time()
    kept: list[Candidate] = []
    rejected: list[Candidate] = []
    for g in groups:
        # A cluster seen whole in any view is whole; voxel-thin it for the size statistics.
        c = make_candidate(
            voxel_downsample(pts[g], VOXEL_M),
            bool(border[g].all() or _only_border_view(g, seg)),
            table.height_m,
        )
        (kept if _plausible(c, models, DETECT_SLACK_M) else rejected).append(c)
    t3 = time.process_time()
    ms = {
        "calibrate": (tc - t0) * 1e3,
        "segment": (t1 - tc) * 1e3,
        "cluster": (t2 - t1) * 1e3,
        "filter": (t3 - t2) * 1e3,
    }
    return Detection(kept, rejected, seg, ms, fix)


def _only_border_view(g: NDArray[np.int_], seg: list[SegmentedView]) -> bool:
    """True when every view that saw this group saw some of it at its image border."""
    start = 0
    seen_whole = False
    touched = False
    for s in seg:
        n = len(s.object_points_m)
        mine = g[(g >= start) & (g < start + n)] - start
        if len(mine):
            if s.at_border[mine].any():
                touched = True
            else:
                seen_whole = True
        start += n
    return touched and not seen_whole


def verify(
    candidate: Candidate,
    view: Observation,
    table: TableModel,
    models: dict[str, ObjectModel],
    sigma_m: float = 0.0,
    radius_m: float = 0.06,
    seed: int = 0,
    camera_fix: CameraCorrection | None = None,
) -> tuple[Candidate | None, SegmentedView]:
    """Re-segment a view centred on the candidate; the cluster nearest it must still fit a model.

    `camera_fix` (Detection.camera_fix) corrects the view's extrinsics first.
    """
    seg = segment_view(apply_camera_correction(view, camera_fix), table, sigma_m, seed)
    pts = seg.object_points_m
    if len(pts) == 0:
        return None, seg
    groups = grid_components(pts, CELL_M, MIN_CLUSTER_POINTS)
    best, best_d = None, np.inf
    for g in groups:
        d = float(np.min(np.linalg.norm(pts[g, :2] - candidate.centroid_world_m[:2], axis=1)))
        if d < best_d:
            best, best_d = g, d
    if best is None or best_d > radius_m:
        return None, seg
    c = make_candidate(pts[best], bool(seg.at_border[best].any()), table.height_m)
    if not _plausible(c, models):
        return None, seg
    # The re-centred view can show less of the object than the survey did (the arm in front,
    # the image border): then the survey's stitched points describe it better.
    # Not when the stitched cluster is itself too big for any model (the survey views'
    # residual misalignment grows a big object's outline: the fresh view is then the better).
    saw_less = (c.truncated and not candidate.truncated) or (
        c.extent_m[0] < candidate.extent_m[0] - SHRINK_M and len(candidate.points_world_m)
    )
    if saw_less and _plausible(candidate, models):
        return replace(candidate, truncated=candidate.truncated), seg
    return c, seg


@dataclass(frozen=True)
class _Hypothesis:
    name: str
    T: FloatArray
    template_score: float


def _hypotheses(
    candidate: Candidate,
    models: dict[str, ObjectModel],
    names: list[str],
    table: TableModel,
    cache_dir: Path | str | None,
) -> list[_Hypothesis]:
    hm, centre = observed_height_map(candidate.points_world_m, table.height_m)
    per_model = []
    for n in names:
        m = models[n]
        # Not far smaller than the model either, unless the view cut the cluster off.
        min_frac = 0.0 if candidate.truncated else MIN_MODEL_FRAC
        if not extent_compatible(candidate.extent_m, m.extent_m, SIZE_SLACK_M, min_frac):
            continue
        lib = load_library(m, cache_dir)
        scores = match_templates(lib, hm)
        per_model.append((float(scores.max()), n, lib, scores))
    if not per_model:
        return []
    top = max(s for s, *_ in per_model)
    out = []
    for s_best, n, lib, scores in per_model:
        if s_best < MODEL_PRUNE * top:
            continue
        m = models[n]
        picks = best_yaws(scores, lib.yaws_rad, HYPOTHESES_PER_MODEL)
        if float(scores.max() - scores.min()) < FLAT_TEMPLATE:
            picks = picks[:1]  # round from above (a ball): every yaw is the same start
        # Many objects are nearly 180°-symmetric from above (a lens, a knob tells them
        # apart): always let ICP try the flip of the best template too.
        flip = (picks[0] + len(lib.yaws_rad) // 2) % len(lib.yaws_rad)
        if flip not in picks and len(picks) > 1:
            picks.append(flip)
        for i in picks:
            s_i, di, dj = shift_search(lib.heights_m[i], hm)
            xy = centre + TEMPLATE_CELL_M * np.array([di, dj]) - lib.centre_offset_xy_m[i]
            T = m.pose(xy[0], xy[1], table.height_m + m.rest_height_m, float(lib.yaws_rad[i]))
            out.append(_Hypothesis(n, T, max(s_i, float(scores[i]))))
            if m.extent_m[0] >= AXIAL_RATIO * m.extent_m[1]:
                # A thin rod's axial position is pinned only by its ends (a screwdriver's
                # shaft is seldom segmented): ICP from one start can stop a few cm along it.
                axis = np.array([np.cos(candidate.yaw_rad), np.sin(candidate.yaw_rad), 0.0])
                for shift in (-AXIAL_SHIFT_M, AXIAL_SHIFT_M):
                    Ts = T.copy()
                    Ts[:3, 3] += shift * axis
                    out.append(_Hypothesis(n, Ts, max(s_i, float(scores[i]))))
    return out


def score_of(icp: IcpResult, colour: float | None) -> float:
    # The rmse factor only breaks near-ties (a pose and its 180° flip often explain the same
    # points); alone it does not separate good poses from bad ones (FACTS.md).
    geometric = max(icp.fitness, 0.0) * max(icp.coverage, 0.0)
    geometric *= max(1.0 - FREE_SPACE_WEIGHT * icp.free_space, 0.0)
    geometric *= float(np.exp(-icp.rmse_m / RMSE_SCALE_M)) if np.isfinite(icp.rmse_m) else 0.0
    if colour is None:
        return geometric
    return geometric ** (1 - COLOUR_WEIGHT) * colour**COLOUR_WEIGHT


EXPLAINED_MARGIN_M = 0.015  # explained_by: slack around the model's box (noise, pose error)
EXPLAINED_FRACTION = 0.9  # explained_by: share of a cluster's points that must fall inside


def explained_by(
    candidate: Candidate,
    localization: Localization,
    model: ObjectModel,
    margin_m: float = EXPLAINED_MARGIN_M,
) -> bool:
    """True when the candidate's points lie within the localised object's body-frame box
    (grown by `margin_m`): the cluster is a part of that object, not an object of its own.

    Connectivity can't join what the depth camera sees apart: the pelican case's handle
    bar stands 30 mm off its shell on two mounts that the shell hides from the head, so the
    bar comes out as a cluster of its own. Once the shell is localised, its model says
    where the bar is."""
    if model.name != localization.name:
        raise ValueError(f"model {model.name!r} is not the localised {localization.name!r}")
    pts = np.asarray(candidate.points_world_m, dtype=float)
    if len(pts) == 0:
        return False
    T = np.asarray(localization.T_world_object, dtype=float)
    p_obj = (pts - T[:3, 3]) @ T[:3, :3]  # world -> object frame: R^T (p - t)
    lo = model.points_body_m.min(axis=0) - margin_m
    hi = model.points_body_m.max(axis=0) + margin_m
    inside = np.all((p_obj >= lo) & (p_obj <= hi), axis=1)
    return float(inside.mean()) >= EXPLAINED_FRACTION


def localize(
    candidate: Candidate,
    camera_centre_world_m: FloatArray,
    table: TableModel,
    models: dict[str, ObjectModel],
    names: Sequence[str] | str | None = None,
    cache_dir: Path | str | None = None,
    observation: Observation | None = None,
    min_score: float = SCORE_MIN,
    view: SegmentedView | None = None,
) -> Localization | None:
    """The best-scoring (object, pose) for a candidate's points; None if nothing explains them.

    `names` restricts the models tried (unknown names raise PerceptionError listing the known
    ones). With an `observation` carrying RGB, the colour term joins the score. With the
    `view` the camera centre came from (verify's SegmentedView), its depth image checks each
    pose: model points hidden behind nearer things leave the coverage, and surface the camera
    saw through costs score (`FREE_SPACE_WEIGHT`).
    """
    allowed = check_names(names, models)
    hyps = _hypotheses(candidate, models, allowed, table, cache_dir)
    depth = depth_image(view) if view is not None else None
    best: Localization | None = None
    for h in hyps:
        m = models[h.name]
        icp = refine_pose(
            m, h.T, candidate.points_world_m, camera_centre_world_m, table.height_m, depth=depth
        )
        col = None
        if observation is not None and observation.rgb is not None:
            assert observation.K_rgb is not None and observation.T_world_rgb is not None
            col = colour_score(
                observation.rgb,
                observation.K_rgb,
                observation.T_world_rgb,
                candidate.points_world_m,
                m.colour_rgb,
            )
        s = score_of(icp, col)
        if best is None or s > best.score:
            best = Localization(
                h.name,
                icp.T_world_object,
                s,
                icp.fitness,
                icp.rmse_m,
                icp.coverage,
                h.template_score,
                col,
                candidate,
            )
    if best is None or best.score < min_score:
        return None
    return best
