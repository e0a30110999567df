"""Perception on generated bench scenes with ground truth (ideal preset, no GL)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from robot import (
    BENCH_OBJECTS,
    REALISTIC,
    World,
    look_at,
    make_transform,
    quat_wxyz_to_matrix,
)
from robot.perception import (
    SCORE_MIN,
    Candidate,
    Observation,
    PerceptionError,
    detect,
    edge_samples,
    estimate_camera_correction,
    localize,
    object_models,
    observe,
    pose_errors,
    refine_pose,
    segment_view,
    table_model,
    verify,
)
from robot.perception._pipeline import score_of
from tasks import CATALOG, TaskContext, execute_in_world
from tasks.skills import localize_skill


def _aim(w: World, p: np.ndarray) -> None:
    s = w.state()
    q = np.concatenate([s.q_arm_rad, s.q_hand_rad, s.q_neck])
    w.set_neck(look_at(w.robot, q, np.asarray(p, dtype=float)).q_neck)
    w.run_for(0.8)


def _truth(w: World, name: str) -> np.ndarray:
    p, q = w.object_pose(name)
    return make_transform(quat_wxyz_to_matrix(q), p)


FullScene = tuple[World, list[Observation]]


@pytest.fixture(scope="module")
def full_scene() -> tuple[World, list[Observation]]:
    w = World(seed=2, realism="ideal", use_gl=False)
    views = []
    for y in (-0.25, 0.25):
        _aim(w, np.array([0.6, y, 0.75]))
        views.append(observe(w))
    return w, views


def test_table_plane_in_the_ideal_scene(full_scene: FullScene) -> None:
    w, views = full_scene
    seg = segment_view(views[0], table_model(w))
    assert np.rad2deg(np.arccos(seg.plane.normal[2])) < 0.05
    assert abs(-seg.plane.d / seg.plane.normal[2] - w.table_height_m()) < 0.0005
    assert seg.n_table_points > 5000


def test_candidate_count_matches_the_objects(full_scene: FullScene) -> None:
    w, views = full_scene
    det = detect(views, table_model(w), object_models())
    assert len(det.candidates) == len(BENCH_OBJECTS)
    for n in w.objects:  # each object's origin lies on exactly one candidate
        xy = w.object_pose(n)[0][:2]
        near = [c for c in det.candidates if _xy_gap(c, xy) < 0.03]
        assert len(near) == 1, n


def _xy_gap(c: Candidate, xy: np.ndarray) -> float:
    return float(np.min(np.linalg.norm(c.points_world_m[:, :2] - xy, axis=1)))


@pytest.mark.parametrize("name", BENCH_OBJECTS)
def test_each_object_verified_and_localised_within_5mm_3deg(name: str) -> None:
    w = World(seed=3, realism="ideal", use_gl=False, objects=[name])
    table, models = table_model(w), object_models()
    _aim(w, np.array([0.6, 0.0, 0.75]))
    det = detect([observe(w)], table, models)
    assert len(det.candidates) == 1
    _aim(w, det.candidates[0].centroid_world_m)  # verification: re-centre and re-sample
    vc, seg = verify(det.candidates[0], observe(w), table, models)
    assert vc is not None and not vc.truncated
    loc = localize(vc, seg.camera_centre_world_m, table, models)
    assert loc is not None and loc.name == name
    pe, re = pose_errors(name, loc.T_world_object, _truth(w, name))
    assert pe < 0.005 and np.rad2deg(re) < 3.0, (pe, np.rad2deg(re))


def test_verification_rejects_an_empty_spot(full_scene: FullScene) -> None:
    w, views = full_scene
    ghost = Candidate(np.array([0.6, 0.0, 0.78]), np.array([0.1, 0.05, 0.03]), 50, np.zeros((0, 3)))
    vc, _ = verify(ghost, views[0], table_model(w), object_models())
    assert vc is None  # the target sheet is flat: nothing there


def test_score_separates_correct_from_wrong_poses() -> None:
    w = World(seed=4, realism="ideal", use_gl=False, objects=["hammer", "radio"])
    table, models = table_model(w), object_models()
    _aim(w, np.array([0.6, 0.0, 0.75]))
    det = detect([observe(w)], table, models)
    cam = det.views[0].camera_centre_world_m
    for name in ("hammer", "radio"):
        T = _truth(w, name)
        c = min(det.candidates, key=lambda c: np.linalg.norm(c.centroid_world_m[:2] - T[:2, 3]))
        pts = c.points_world_m

        def score(model: str, T0: np.ndarray, pts: np.ndarray = pts) -> float:
            r = refine_pose(models[model], T0, pts, cam, table.height_m, iterations=0)
            return score_of(r, None)

        good = score(name, T)
        shifted = T.copy()
        shifted[:2, 3] += [0.03, -0.02]
        turned = T.copy()
        c30, s30 = np.cos(0.6), np.sin(0.6)
        turned[:3, :3] = np.array([[c30, -s30, 0], [s30, c30, 0], [0, 0, 1]]) @ T[:3, :3]
        other = "radio" if name == "hammer" else "hammer"
        wrong_obj = models[other].pose(
            T[0, 3], T[1, 3], table.height_m + models[other].rest_height_m, 0.3
        )
        bad = [score(name, shifted), score(name, turned), score(other, wrong_obj)]
        assert good > SCORE_MIN > max(bad), (good, bad)


def test_no_table_in_view_is_a_perception_error(full_scene: FullScene) -> None:
    w, views = full_scene
    v = views[0]
    floor = v.points_world_m[v.points_world_m[:, 2] < 0.5]
    blind = Observation(
        floor, np.zeros(len(floor), bool), v.camera_centre_world_m, v.T_world_camera
    )
    with pytest.raises(PerceptionError, match="no table in view"):
        detect([blind], table_model(w), object_models())


def test_detect_objects_task_reports_name_pose_score() -> None:
    w = World(seed=5, realism="ideal", use_gl=False, objects=["ball", "shovel"])
    out = execute_in_world(w, "detect_objects", {"objects": ["ball", "shovel"]}, max_sim_s=30)
    assert out.success, out.failure_reason
    got = {o["name"]: o for o in out.result["objects"]}
    assert set(got) == {"ball", "shovel"}
    for o in got.values():
        assert o["score"] > SCORE_MIN and o["pos_err_mm"] < 5.0
        assert len(o["pose"]["pos"]) == 3 and len(o["pose"]["quat_wxyz"]) == 4
    assert out.timings["perception"]["wall_s"] > 0


def test_task_params_and_leaf_failures_are_clear() -> None:
    task = CATALOG.get("detect_objects")
    with pytest.raises(ValueError, match="unknown object 'hamer'; known: rock"):
        task.parse({"objects": ["hamer"]})
    w = World(seed=0, realism="ideal", use_gl=False, objects=["ball"])
    ctx = TaskContext(w)
    assert localize_skill(ctx, "hamer").execute() is False  # no exception escapes the tree
    assert ctx.failure_reason == "unknown_object"
    assert "known: ball" in (ctx.failure_detail or "")


def test_camera_self_calibration_from_the_table_edges() -> None:
    """The realistic preset's ~1 cm / 0.5° head-camera error: the survey views' table plane
    and edges give E⁻¹, and it carries to a view at another neck pose."""
    w = World(seed=4, realism="realistic", use_gl=False, objects=["rock"])
    table = table_model(w)
    views = []
    for y in (-0.25, 0.25):
        _aim(w, np.array([0.6, y, 0.75]))
        views.append(observe(w))
    fix = estimate_camera_correction(views, table, w.realism.depth_noise_sigma_m)
    assert fix is not None and fix.n_edge_samples > 100 and all(fix.solved)
    _aim(w, np.array([0.75, 0.1, 0.75]))  # a later view, not used for the estimate
    T_true = w.T_world_camera("tof", believed=False)
    T_b = w.T_world_camera("tof", believed=True)
    p = np.array([0.75, 0.1, 0.75, 1.0])

    def err_mm(T: np.ndarray) -> float:
        return float(np.linalg.norm((T @ np.linalg.inv(T_true) @ p - p)[:3]) * 1e3)

    assert err_mm(T_b) > 8.0  # this seed's error is large...
    assert err_mm(T_b @ fix.T_cam_fix) < 3.0  # ...and the edges remove most of it
    # Without a depth image (hand-made clouds) there is nothing to calibrate from.
    bare = Observation(
        views[0].points_world_m,
        views[0].at_border,
        views[0].camera_centre_world_m,
        views[0].T_world_camera,
    )
    assert estimate_camera_correction([bare], table) is None


def test_noisy_depth_does_not_bias_the_table_edges() -> None:
    """Realistic depth noise and (edge) dropout but an exact camera: the edge samples sit on
    the true sides and the correction stays near identity (a side the camera sees from
    outside, whose side face shows past the edge, is left out: its brackets run outward)."""
    realism = replace(
        REALISTIC, name="noisy_depth", camera_calib_trans_m=0.0, camera_calib_rot_deg=0.0
    )
    w = World(seed=1, realism=realism, use_gl=False, objects=["rock"])
    table = table_model(w)
    sigma = w.realism.depth_noise_sigma_m
    c, (hx, hy) = np.asarray(table.centre_xy_m), table.half_xy_m
    normals = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    offsets = np.array([c[0] + hx, -(c[0] - hx), c[1] + hy, -(c[1] - hy)])
    views = []
    for y in (-0.25, 0.25):
        _aim(w, np.array([0.6, y, 0.75]))
        views.append(observe(w))
        got = edge_samples(views[-1], table, sigma)
        assert got is not None
        mid, direction, _, _ = got
        dist = mid @ normals.T - offsets
        near_side = (np.abs(dist[:, 1]) < 0.02) & (direction @ normals[1] > 0.5)
        assert not near_side.any()  # the robot-side edge shows its side face
        for k in (0, 2, 3):
            on = (np.abs(dist[:, k]) < 0.02) & (direction @ normals[k] > 0.5)
            if on.sum() > 30:
                assert abs(float(np.mean(dist[on, k]))) < 0.0012
    fix = estimate_camera_correction(views, table, sigma)
    assert fix is not None
    _aim(w, np.array([0.65, 0.0, 0.75]))
    T_b = w.T_world_camera("tof", believed=True)
    p = np.array([0.65, 0.0, 0.78, 1.0])
    moved = (T_b @ fix.T_cam_fix @ np.linalg.inv(T_b) @ p - p)[:3]
    assert np.linalg.norm(moved) < 0.0012


def test_ideal_camera_needs_no_correction(full_scene: FullScene) -> None:
    w, views = full_scene
    fix = estimate_camera_correction(views, table_model(w))
    assert fix is not None
    assert np.linalg.norm(fix.T_cam_fix[:3, 3]) < 0.003
    assert np.rad2deg(np.arccos((np.trace(fix.T_cam_fix[:3, :3]) - 1) / 2)) < 0.15
