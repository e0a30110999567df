"""Each perception step on synthetic clouds: plane, clusters, models, templates, ICP, colour."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from robot import Intrinsics, RobotError, make_transform
from robot.perception import (
    PerceptionError,
    build_library,
    check_names,
    colour_score,
    extent_compatible,
    find_red_dot,
    fit_table_plane,
    grid_components,
    load_library,
    make_candidate,
    match_templates,
    object_models,
    observation_from_depth,
    observed_height_map,
    plane_correction,
    pose_errors,
    refine_pose,
    transform_points,
    visible_mask,
)

H = 0.75


def _tilted_table(rng: np.random.Generator, n: int = 3000) -> tuple[np.ndarray, np.ndarray]:
    xy = rng.uniform(-0.4, 0.4, (n, 2)) + np.array([0.6, 0.0])
    pts = np.column_stack([xy, np.full(n, H)])
    a = np.deg2rad(1.5)  # a mis-calibrated camera tilts and lifts the table
    R = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    pivot = np.array([-0.2, 0.0, 1.6])
    return (pts - pivot) @ R.T + pivot + [0, 0, 0.008], pivot


def test_plane_with_outliers_is_found_and_levelled() -> None:
    rng = np.random.default_rng(0)
    table, pivot = _tilted_table(rng)
    table += rng.normal(0, 0.003, table.shape)
    outliers = np.column_stack([rng.uniform(0.2, 1.0, (1500, 2)), rng.uniform(0.7, 0.8, 1500)])
    floor = np.column_stack([rng.uniform(-1, 2, (3000, 2)), np.zeros(3000)])
    pts = np.concatenate([table, outliers, floor])
    plane = fit_table_plane(pts, H, sigma_m=0.003)
    assert plane.inliers[: len(table)].mean() > 0.98
    assert np.rad2deg(np.arccos(plane.normal[2])) == pytest.approx(1.5, abs=0.15)
    T = plane_correction(plane, pivot, H)
    levelled = transform_points(T, table)
    assert abs(np.median(levelled[:, 2]) - H) < 0.001
    assert np.std(levelled[:, 2]) < 0.0035  # only the depth noise remains


def test_no_table_is_a_clear_error() -> None:
    rng = np.random.default_rng(1)
    floor = np.column_stack([rng.uniform(-1, 2, (3000, 2)), np.zeros(3000)])
    with pytest.raises(PerceptionError, match="no table in view") as e:
        fit_table_plane(floor, H)
    assert e.value.reason == "no_table"
    assert isinstance(e.value, RobotError)


def _box_points(
    centre: tuple[float, float], half: tuple[float, float, float], s: float = 0.005
) -> np.ndarray:
    xs = np.arange(-half[0], half[0] + 1e-9, s)
    ys = np.arange(-half[1], half[1] + 1e-9, s)
    X, Y = np.meshgrid(xs, ys)
    top = np.column_stack(
        [X.ravel() + centre[0], Y.ravel() + centre[1], np.full(X.size, H + 2 * half[2])]
    )
    return top


def test_grid_components_split_separate_objects_and_merge_touching_ones() -> None:
    a = _box_points((0.5, 0.0), (0.05, 0.03, 0.02))
    b = _box_points((0.5 + 0.1 + 0.04, 0.0), (0.05, 0.03, 0.02))  # 4 cm gap
    groups = grid_components(np.concatenate([a, b]))
    assert sorted(len(g) for g in groups) == sorted([len(a), len(b)])
    touching = _box_points((0.5 + 0.1, 0.0), (0.05, 0.03, 0.02))
    merged = grid_components(np.concatenate([a, touching]))
    assert len(merged) == 1
    # The merged pair is too long for a radio (0.21 m) and the size filter says so.
    c = make_candidate(np.concatenate([a, touching]), False, H)
    assert c.extent_m[0] == pytest.approx(0.2, abs=0.01)
    radio = object_models()["radio"].extent_m
    assert extent_compatible(make_candidate(a, False, H).extent_m, radio)
    assert not extent_compatible(c.extent_m * [1.3, 1, 1], radio)


def test_object_partly_outside_the_view_is_flagged_truncated() -> None:
    K = Intrinsics(100.0, 39.5, 29.5, 80, 60)
    T = make_transform(np.eye(3), np.array([0.0, 0.0, 1.75]))  # looks down
    depth = np.full((60, 80), 1.0)
    depth[20:40, 70:] = 0.96  # a 4 cm tall box running off the right image edge
    obs = observation_from_depth(depth, K, T)
    above = obs.points_world_m[:, 2] > H + 0.02
    assert above.sum() == 20 * 10
    assert obs.at_border[above].any()
    depth[20:40, 70:] = 1.0
    depth[20:40, 50:60] = 0.96  # the same box, seen whole
    obs2 = observation_from_depth(depth, K, T)
    assert not obs2.at_border[obs2.points_world_m[:, 2] > H + 0.02].any()


def test_bad_depth_images() -> None:
    K = Intrinsics(100.0, 39.5, 29.5, 80, 60)
    with pytest.raises(PerceptionError, match="empty") as e:
        observation_from_depth(np.full((60, 80), np.nan), K, np.eye(4))
    assert e.value.reason == "no_depth"
    with pytest.raises(PerceptionError, match="60×80"):
        observation_from_depth(np.ones((10, 10)), K, np.eye(4))


def test_models_sample_the_geom_surfaces() -> None:
    models = object_models()
    assert sorted(models) == sorted(
        [
            "rock",
            "maglite",
            "ball",
            "radio",
            "screwdriver",
            "hammer",
            "shovel",
            "pelican_case",
            "floodlight",
        ]
    )
    ball = models["ball"]
    assert np.allclose(np.linalg.norm(ball.points_body_m, axis=1), 0.035, atol=1e-9)
    assert np.allclose(np.linalg.norm(ball.normals_body, axis=1), 1.0)
    radio = models["radio"]
    assert radio.extent_m[0] == pytest.approx(0.21, abs=0.005)
    # No sampled point lies strictly inside the radio's main box (interior faces dropped).
    inside = np.all(
        np.abs(radio.points_body_m) < [0.065 - 1e-3, 0.03 - 1e-3, 0.0175 - 1e-3], axis=1
    )
    assert not inside.any()
    with pytest.raises(PerceptionError, match="unknown object 'hamer'; known: ball, floodlight"):
        check_names(["hamer"], models)


def test_template_library_is_cached_on_disk_by_model_hash(tmp_path: Path) -> None:
    m = object_models()["hammer"]
    lib = load_library(m, tmp_path)
    files = list(tmp_path.glob("hammer-*.npz"))
    assert len(files) == 1 and m.geometry_hash in files[0].name
    again = load_library(m, tmp_path / ".." / tmp_path.name)  # other key, same file on disk
    assert np.array_equal(np.nan_to_num(lib.heights_m), np.nan_to_num(again.heights_m))
    assert len(lib.yaws_rad) == 72  # 5° resolution


def test_templates_find_the_yaw_by_depth_comparison() -> None:
    m = object_models()["hammer"]
    lib = build_library(m)
    yaw = np.deg2rad(40.0)
    T = m.pose(0.5, 0.1, H + m.rest_height_m, yaw)
    pts = m.points_body_m @ T[:3, :3].T + T[:3, 3]
    pts = pts[pts[:, 2] > H + 0.012]
    hm, _ = observed_height_map(pts, H)
    scores = match_templates(lib, hm)
    assert abs(np.rad2deg(lib.yaws_rad[int(np.argmax(scores))]) - 40.0) <= 5.0


def test_visibility_culls_back_faces_and_hidden_points() -> None:
    ball = object_models()["ball"]
    pts = ball.points_body_m + np.array([0.5, 0.0, 0.8])
    vis = visible_mask(pts, ball.normals_body, np.array([0.5, 0.0, 2.0]))
    assert 0.3 < vis.mean() < 0.55
    assert np.all(pts[vis, 2] > 0.8 - 1e-9)


def test_icp_recovers_a_perturbed_pose() -> None:
    m = object_models()["radio"]
    T_true = m.pose(0.55, -0.1, H + m.rest_height_m, 0.7)
    cam = np.array([-0.2, 0.0, 1.6])
    P = m.points_body_m @ T_true[:3, :3].T + T_true[:3, 3]
    seen = P[visible_mask(P, m.normals_body @ T_true[:3, :3].T, cam) & (P[:, 2] > H + 0.01)]
    seen = seen[::3] + np.random.default_rng(0).normal(0, 0.001, (len(seen[::3]), 3))
    T0 = m.pose(0.56, -0.09, H + m.rest_height_m + 0.004, 0.7 + np.deg2rad(7))
    res = refine_pose(m, T0, seen, cam, H)
    pe, re = pose_errors("radio", res.T_world_object, T_true)
    assert pe < 0.001 and np.rad2deg(re) < 0.5
    assert res.fitness > 0.95 and res.coverage > 0.9


def test_symmetry_aware_rotation_errors() -> None:
    T = np.eye(4)
    roll = make_transform(np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float), np.zeros(3))
    assert pose_errors("ball", T, roll)[1] == 0.0
    assert pose_errors("maglite", T, roll)[1] == pytest.approx(0.0, abs=1e-9)
    assert pose_errors("hammer", T, roll)[1] == pytest.approx(np.pi / 2)


def test_colour_score_and_red_dot() -> None:
    K = Intrinsics(100.0, 39.5, 29.5, 80, 60)
    T = make_transform(np.eye(3), np.array([0.0, 0.0, 1.75]))
    grey = np.full((60, 80, 3), 96, dtype=np.uint8)
    pts = np.array([[0.0, 0.0, H + 0.05]] * 10)
    assert colour_score(grey, K, T, pts, np.array([1.0, 0.0, 0.0])) is None  # no GL: no term
    img = grey.copy()
    img[:, :40] = (173, 184, 31)  # the ball's yellow in shade; textured right half
    img[:, 40:] = np.random.default_rng(0).integers(0, 255, (60, 40, 3))
    left = np.array([[-0.05, 0.0, H]] * 10)
    yellow = colour_score(img, K, T, left, np.array([0.85, 0.9, 0.15]))
    blue = colour_score(img, K, T, left, np.array([0.2, 0.5, 0.85]))
    assert yellow is not None and blue is not None and yellow > 0.7 > 0.3 > blue
    depth = np.full((60, 80), 1.0)
    img2 = grey.copy()
    img2[30:33, 60:63] = (220, 20, 20)
    dot = find_red_dot(img2, depth, K, T)
    assert dot.area_px == 9
    assert np.allclose(dot.point_world_m, [(61 - 39.5) / 100, -(31 - 29.5) / 100, 0.75], atol=1e-9)
    with pytest.raises(PerceptionError, match="no red patch"):
        find_red_dot(grey, depth, K, T)


def test_shift_search_puts_the_seen_part_on_the_template() -> None:
    from robot.perception._templates import shift_search

    template = np.full((48, 48), np.nan, dtype=np.float32)
    template[14:34, 23:26] = 0.02  # a 20-cell bar
    observed = np.full((48, 48), np.nan, dtype=np.float32)
    observed[19:29, 23:26] = 0.02  # only its first half seen, re-centred on itself
    half = np.full_like(template, np.nan)
    half[14:24, 23:26] = 0.02
    score, di, dj = shift_search(half, observed)
    assert (di, dj) == (5, 0) and score == 1.0
    _, di, _ = shift_search(template, observed)
    assert di in (0, -5)  # the whole bar: centred on or ending at the seen half


def test_depth_image_check_hidden_and_seen_through() -> None:
    from robot._sensors import Intrinsics
    from robot.perception._icp import DepthImage

    K = Intrinsics(100.0, 49.5, 49.5, 100, 100)
    depth = np.full((100, 100), 1.0)
    depth[:, :50] = 0.5  # something near on the left half
    T_cam_world = np.eye(4)  # camera at the origin looking down −z
    depth[:10, :] = np.nan  # no return along the top rows
    pts = np.array([[-0.2, 0.0, -0.8], [0.2, 0.0, -0.8], [0.2, 0.0, -1.0], [0.2, 0.45, -1.0]])
    hidden, through, agrees = DepthImage(depth, K, T_cam_world).check(pts)
    assert hidden.tolist() == [True, False, False, False]
    assert through.tolist() == [False, True, False, False]
    assert agrees.tolist() == [False, False, True, False]  # no return: says nothing
