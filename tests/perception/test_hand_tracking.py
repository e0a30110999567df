"""Stereo hand tracking (ARM-S II-C): recovery from wrong joint angles, left/right consistency,
the convergence classifier on held-out runs, and the not_visible outcome."""

from __future__ import annotations

import hashlib
import json

import cv2
import numpy as np
import pytest

from robot import UnknownNameError, World, make_transform, quat_wxyz_to_matrix, yaw_matrix
from robot.perception.hands import (
    FEATURES,
    NOT_VISIBLE,
    SILHOUETTE,
    TRACKED,
    HandGeometry,
    HandTracker,
    HandTrackingError,
    Pinhole,
    Primitive,
    TrackerConfig,
    apply_steps,
    believed_configuration,
    capture_frame,
    classifier_from_json,
    consistent_pairs,
    edge_model,
    edge_normals,
    fit_logistic,
    hand_sdf,
    irls_step,
    irls_steps,
    labelled_runs,
    load_classifier,
    overlay_payload,
    pose_error_mm_deg,
    pose_rows,
    present_hand,
    project,
    tool_site,
    track_hand,
    true_hand_in_camera,
)

R_DOWN = np.diag([1.0, -1.0, -1.0])  # tool approach axis pointing down


def _tilt(axis: list[float], deg: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    h = np.deg2rad(deg) / 2.0
    return quat_wxyz_to_matrix(np.concatenate([[np.cos(h)], np.sin(h) * a]))


# Spread over the workspace (x 0.36-0.57 m, y -0.18-0.2 m, z 0.9-1.06 m), yaw -1 to 1.2 rad,
# three tilted 15-25 deg: the "centre" and "right" poses alone had let a tracker that was
# 2.4 deg off at one of them pass on a lucky layout. The three with the fingers pointing at the
# cameras ("near_left", "near_left_low", "mid_left") are where depth decides: with stereo edges
# alone (TrackerConfig(use_depth=False)) "near_left" ended 2.6 mm off and "mid_left" 1.8 mm,
# nearly all along the optical axis, and "near_left_low" was not converged under the edge-only
# classifier; fusing the time-of-flight depth brings every pose here within 0.6 mm / 0.8 deg
# (seed 0; "right" keeps the thinnest margin, 0.6-0.8 deg).
POSES = {
    "centre": make_transform(yaw_matrix(0.4) @ R_DOWN, np.array([0.45, 0.1, 0.95])),
    "right": make_transform(yaw_matrix(-0.3) @ R_DOWN, np.array([0.5, -0.12, 1.0])),
    "near_left": make_transform(yaw_matrix(1.2) @ R_DOWN, np.array([0.36, 0.18, 0.95])),
    "far": make_transform(yaw_matrix(-1.0) @ R_DOWN, np.array([0.57, 0.02, 0.97])),
    "tilted": make_transform(
        _tilt([1, 1, 0], 25) @ yaw_matrix(0.9) @ R_DOWN, np.array([0.42, -0.18, 1.05])
    ),
    "high_far_left": make_transform(
        _tilt([0, 1, 0], -20) @ yaw_matrix(-0.5) @ R_DOWN, np.array([0.55, 0.2, 1.06])
    ),
    "mid_left": make_transform(yaw_matrix(1.4) @ R_DOWN, np.array([0.42, 0.16, 0.9])),
    "near_left_low": make_transform(
        _tilt([0, 1, 0], 15) @ yaw_matrix(0.6) @ R_DOWN, np.array([0.37, 0.2, 0.9])
    ),
}


@pytest.fixture(scope="module")
def world() -> World:
    w = World("bench", seed=0, realism="ideal")
    if not w.gl_available:
        pytest.skip("hand tracking needs RGB images: no offscreen GL on this machine")
    return w


def _present(w: World, name: str) -> None:
    """The arm at the named pose, reached from home: IK is seeded from the current joints, so
    without this each pose's arm (and what it hides) would depend on the order tests ran in."""
    w.move_joints(w.home_configuration())
    while not w.trajectory_done():
        w.run_for(0.1)
    assert present_hand(w, POSES[name]), f"IK found no arm pose for the {name} hand pose"


def _wrong_joints(w: World, trans_m: float = 0.01, rot_deg: float = 3.0) -> np.ndarray:
    """Believed joint angles whose FK is trans_m / rot_deg away from the true hand pose."""
    q = believed_configuration(w)
    J = w.robot.frame_jacobian(q, tool_site(w))[:, w.robot.arm_idx]
    twist = np.concatenate(
        [trans_m * np.array([0.6, -0.64, 0.48]), np.deg2rad(rot_deg) * np.array([0.0, 0.6, 0.8])]
    )
    q_wrong = q.copy()
    q_wrong[w.robot.arm_idx] += np.linalg.pinv(J) @ twist
    return q_wrong


@pytest.mark.parametrize("pose", sorted(POSES))
def test_recovers_the_true_hand_pose_from_wrong_joint_angles(world: World, pose: str) -> None:
    _present(world, pose)
    q_wrong = _wrong_joints(world)
    T_true_world = world.site_pose(tool_site(world))
    start_mm, start_deg = pose_error_mm_deg(world.robot.frame_pose(q_wrong), T_true_world)
    assert 9.0 < start_mm < 11.0 and 2.7 < start_deg < 3.3, (start_mm, start_deg)

    res = track_hand(world, q_rad=q_wrong)

    assert res.status == TRACKED, res.detail
    assert res.T_cam_hand is not None and res.T_world_hand is not None
    assert res.T_fk_to_seen is not None
    mm, deg = pose_error_mm_deg(res.T_cam_hand, true_hand_in_camera(world))
    assert mm <= 2.0 and deg <= 1.0, f"camera-frame error {mm:.2f} mm / {deg:.2f} deg"
    # Ideal sensors: the believed cameras are the true ones, so the world pose is right too,
    # and the correction undoes the injected joint error.
    mm_w, deg_w = pose_error_mm_deg(res.T_world_hand, T_true_world)
    assert mm_w <= 2.0 and deg_w <= 1.0, f"world-frame error {mm_w:.2f} mm / {deg_w:.2f} deg"
    np.testing.assert_allclose(res.T_world_hand_fk @ res.T_fk_to_seen, res.T_world_hand, atol=1e-9)
    fix_mm, fix_deg = pose_error_mm_deg(np.eye(4), res.T_fk_to_seen)
    assert abs(fix_mm - start_mm) < 2.0 and abs(fix_deg - start_deg) < 1.0


def _distractor_scene(w: World) -> tuple[dict, np.ndarray, np.ndarray, float]:
    """Left/right images with a bright line drawn into the left one only, 5 px off and parallel
    to the hand's best-detected straight silhouette edge; returns the images, that edge's
    control point mask, the true pose and the line's offset [px] along the edge normals."""
    _present(w, "centre")
    clean = capture_frame(w)
    tracker = HandTracker(w)
    prep = tracker.prepare(clean)
    assert not isinstance(prep, str), prep
    T_true = true_hand_in_camera(w)
    m = tracker.edge_matches(clean, T_true, radius_px=8)
    # The longest straight edge found in the clean left image (side lines of the palm etc.),
    # among those of moderate contrast (a finger against the table, not the dark palm against
    # the white sheet), so that a full-contrast line outshines it in a single image.
    edges = prep.model.edge_id
    straight = np.abs(np.einsum("ij,ij->i", prep.model.tangents[:, None, :][:, 0], [[0, 0, 1]]))
    best, best_n = -1, 0
    for e in np.unique(edges):
        sel = (edges == e) & m.ok_left & (straight > 0.99) & (m.strength_left < 50.0)
        if np.count_nonzero(sel) > best_n:
            best, best_n = int(e), int(np.count_nonzero(sel))
    assert best_n >= 8, "no long straight hand edge found in the clean image"
    on_edge = edges == best
    offset = 5.0
    line = m.uv_left[on_edge] + offset * m.n_left[on_edge]
    left = clean.images["stereo_left"].copy()
    # Black on a bright background, white on a dark one: stronger than the hand's own edge.
    ij = np.round(line).astype(int)
    grey = float(left[ij[:, 1].clip(0, 239), ij[:, 0].clip(0, 319)].mean())
    colour = (0, 0, 0) if grey > 128 else (255, 255, 255)
    pts = np.round(line * 16).astype(np.int32)  # cv2 draws at 1/16 px with shift=4
    cv2.polylines(left, [pts], False, colour, 2, cv2.LINE_AA, 4)
    images = {"stereo_left": left, "stereo_right": clean.images["stereo_right"]}
    return images, on_edge, T_true, offset


def test_left_right_consistency_rejects_an_edge_seen_in_one_image(world: World) -> None:
    images, on_edge, T_true, offset = _distractor_scene(world)
    frame = capture_frame(world, images=images)

    def on_distractor(tracker: HandTracker) -> int:
        m = tracker.edge_matches(frame, T_true, radius_px=8)
        # The 2-px anti-aliased line shows two flanks, about offset ± 2 px; the hand edge is at 0.
        hit = m.ok_left & on_edge & (np.abs(m.off_left - offset) < 2.6)
        return int(np.count_nonzero(hit))

    without = on_distractor(HandTracker(world, TrackerConfig(stereo_consistency=False)))
    with_lr = on_distractor(HandTracker(world))
    n_edge = int(np.count_nonzero(on_edge))
    # The distractor is the strongest edge for a single image, and consistency drops it.
    assert without >= n_edge // 2, f"distractor won only {without} of {n_edge} searches"
    assert with_lr == 0, f"{with_lr} left edges on the one-image line survived consistency"

    res = track_hand(world, q_rad=_wrong_joints(world), images=images)
    assert res.status == TRACKED, res.detail
    assert res.T_cam_hand is not None
    mm, deg = pose_error_mm_deg(res.T_cam_hand, T_true)
    assert mm <= 2.0 and deg <= 1.0, f"with the distractor: {mm:.2f} mm / {deg:.2f} deg"


def _heldout_seed() -> int:
    h = hashlib.sha256(b"hand_tracker:heldout-test:0").digest()
    return int.from_bytes(h[:8], "little") >> 1


def test_convergence_classifier_separates_held_out_runs() -> None:
    w = World("bench", seed=_heldout_seed(), realism="realistic")
    if not w.gl_available:
        pytest.skip("hand tracking needs RGB images: no offscreen GL on this machine")
    tracker = HandTracker(w)
    X, y, _ = labelled_runs(w, tracker, np.random.default_rng(20261217), 3, n_random_seeds=12)
    n_conv, n_div = int(y.sum()), int(len(y) - y.sum())
    assert n_conv >= 5 and n_div >= 5, f"held-out set needs both classes: {n_conv} / {n_div}"
    clf = tracker.classifier
    p = clf.probability(X)
    said = clf.converged(X)
    acc = float(np.mean(said == (y > 0.5)))
    false_accept = int(np.count_nonzero(said & (y < 0.5)))
    msg = (
        f"held-out accuracy {acc:.3f} on {len(y)} runs ({n_conv} converged, {n_div} diverged) "
        f"at p >= {clf.accept_p:.2f}; {false_accept} diverged runs accepted; "
        f"mean p(converged) {p[y > 0.5].mean():.2f} vs {p[y < 0.5].mean():.2f}"
    )
    print(msg)
    assert acc >= 0.85 and false_accept <= 1, msg


def test_a_camera_that_does_not_see_the_hand_gives_not_visible(world: World) -> None:
    _present(world, "centre")
    world.set_neck([1.5, 0.0, 0.0, 0.0])  # look far to the left, away from the arm
    world.run_for(1.5)
    res = track_hand(world)
    assert res.status == NOT_VISIBLE
    assert res.T_cam_hand is None and res.T_world_hand is None and res.T_fk_to_seen is None
    assert "visible" in res.detail and not res.ok


def test_bad_input_is_a_clear_error(world: World) -> None:
    with pytest.raises(HandTrackingError, match="q_rad must be"):
        track_hand(world, q_rad=np.zeros(3))
    bad = {
        "stereo_left": np.zeros((10, 10, 3), np.uint8),
        "stereo_right": np.zeros((10, 10, 3), np.uint8),
    }
    with pytest.raises(HandTrackingError, match="must be 240×320×3 uint8"):
        track_hand(world, images=bad)
    with pytest.raises(UnknownNameError, match="stereo_left"):
        track_hand(world, cameras=("stereo_left", "kinect"))


def test_overlay_payload_has_outlines_for_both_cameras(world: World) -> None:
    _present(world, "centre")
    frame = capture_frame(world)
    res = HandTracker(world).track(frame)
    payload = overlay_payload(res, frame)
    json.dumps(payload)  # JSON-able as it is
    for cam in ("stereo_left", "stereo_right"):
        lines = payload["outlines"][cam]
        assert len(lines["fk"]) > 5 and len(lines["tracked"]) == len(lines["fk"])
        uv = np.concatenate([np.array(pl) for pl in lines["tracked"]])
        assert uv.min() > -1 and uv[:, 0].max() < 320 and uv[:, 1].max() < 240


def test_consistency_test_accepts_common_motion_and_rejects_one_image_offsets() -> None:
    a = np.tile([300.0, 0.0, 0.0], (3, 1))  # px per metre: an edge with a horizontal normal
    a_r = a + np.array([0.0, 0.0, 40.0])  # the right camera sees depth change as disparity
    off_l = np.array([[2.0, np.nan], [5.0, np.nan], [5.0, 0.2]])
    off_r = np.array([[2.1, np.nan], [0.0, np.nan], [0.0, np.nan]])
    pol = np.ones((3, 2))
    d_l, d_r, chi2, ok = consistent_pairs(a, a_r, off_l, pol, off_r, pol, 0.012, 0.6)
    assert ok.tolist() == [True, False, True]
    assert d_l[2] == pytest.approx(0.2) and d_r[2] == pytest.approx(0.0)  # the consistent pair
    assert chi2[1] > 9.21 > chi2[0]


def test_tukey_irls_ignores_outliers() -> None:
    rng = np.random.default_rng(0)
    rows = rng.normal(size=(200, 6)) * np.array([300, 300, 300, 20, 20, 20])
    delta = np.array([0.002, -0.001, 0.004, 0.01, -0.02, 0.005])
    d = rows @ delta + rng.normal(0, 0.3, 200)
    d[:30] += 25.0  # edges that belong to something else
    est, w, _ = irls_step(rows, d, inner=10)
    clean = np.linalg.lstsq(rows[30:], d[30:], rcond=None)[0]  # the fit without the outliers
    np.testing.assert_allclose(est, clean, atol=2e-4)
    naive = np.linalg.lstsq(rows, d, rcond=None)[0]
    assert np.abs(naive - clean).max() > 10 * np.abs(est - clean).max()
    assert np.all(w[:30] == 0.0) and np.all(w[30:] > 0.0)


def test_classifier_file_and_fit_are_deterministic() -> None:
    clf = load_classifier()
    assert clf.features == FEATURES and clf.meta["trained_by"] == "tools/train_hand_tracker.py"
    assert classifier_from_json(clf.to_json()).to_json() == clf.to_json()
    rng = np.random.default_rng(1)
    X = rng.normal(size=(200, len(FEATURES)))
    y = (X[:, 0] - X[:, 2] + 0.3 * rng.normal(size=200) > 0).astype(float)
    a, b = fit_logistic(X, y, meta={"seed": 1}), fit_logistic(X, y, meta={"seed": 1})
    assert a.to_json() == b.to_json()
    assert np.mean((a.probability(X) >= 0.5) == (y > 0.5)) > 0.9
    with pytest.raises(HandTrackingError, match="both converged and diverged"):
        fit_logistic(X, np.ones(200))


def test_edge_model_of_a_box_shows_nine_edges_from_a_corner_view() -> None:
    box = Primitive("b", "box", np.array([0.02, 0.03, 0.01]), np.eye(4), 0)
    geo = HandGeometry((box,), np.array([0]), np.array([0]))
    model = edge_model(geo, np.array([0.5, 0.6, 0.4]), step_m=0.002)
    kinds = {int(e): int(model.kind[model.edge_id == e][0]) for e in np.unique(model.edge_id)}
    # Three faces turn to the camera: their 9 edges show, 6 on the outline, 3 creases inside.
    assert len(kinds) == 9
    assert sorted(kinds.values()).count(SILHOUETTE) == 6
    assert np.all(np.abs(model.points_m) <= box.size_m + 1e-12)
    # From straight above only the top face shows: its 4 edges, all silhouette.
    top = edge_model(geo, np.array([0.0, 0.0, 1.0]), step_m=0.002)
    assert len(np.unique(top.edge_id)) == 4 and np.all(top.kind == SILHOUETTE)


def test_cylinder_outline_is_tangent_to_the_view_rays() -> None:
    cyl = Primitive("c", "cylinder", np.array([0.04, 0.05, 0.0]), np.eye(4), 0)
    geo = HandGeometry((cyl,), np.array([0]), np.array([0]))
    eye = np.array([0.6, 0.2, 0.3])
    model = edge_model(geo, eye, step_m=0.003)
    side = model.tangents[:, 2] > 0.999  # the side lines run along the axis
    p = model.points_m[side]
    radial = p.copy()
    radial[:, 2] = 0.0
    # At a tangent point the surface normal is perpendicular to the ray from the eye.
    np.testing.assert_allclose(np.einsum("ij,ij->i", radial, eye - p), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(radial, axis=1), 0.04)


def test_pose_rows_match_finite_differences_of_the_projection() -> None:
    """The IRLS Jacobian rows (edge motion along its normal per (v, ω)) for both cameras,
    against moving the pose by a small step and re-projecting."""
    rng = np.random.default_rng(3)
    K = Pinhole(257.0, 159.5, 119.5, 320, 240)
    X_hand = rng.normal(size=(20, 3)) * 0.05
    R0 = yaw_matrix(0.7) @ _tilt([1, 0.3, 0], 35)
    t0 = np.array([0.05, -0.03, 0.9])
    R_rl, t_rl = _tilt([0, 1, 0], 4), np.array([-0.12, 0.0, 0.01])  # right ← left optical

    def project_both(R: np.ndarray, t: np.ndarray) -> tuple:
        X_l = X_hand @ R.T + t
        return project(K, X_l), project(K, X_l @ R_rl.T + t_rl), X_l

    (uv_l, J_l, _), (uv_r, J_r, _), X_l = project_both(R0, t0)
    tangents = rng.normal(size=(20, 3))
    n_l = edge_normals(J_l, tangents)
    n_r = edge_normals(J_r, tangents @ R_rl.T)
    a_l = np.einsum("ni,nij->nj", n_l, J_l)
    a_r = np.einsum("ni,nij->nj", n_r, J_r) @ R_rl
    rows = {"left": pose_rows(a_l, X_l, np.tile(t0, (20, 1))),
            "right": pose_rows(a_r, X_l, np.tile(t0, (20, 1)))}  # fmt: skip
    h = 1e-6
    for k in range(6):
        step = np.zeros((1, 6))
        step[0, k] = h
        R1, t1 = apply_steps(R0[None], t0[None], step, 1.0, 1.0)
        (uv_l1, _, _), (uv_r1, _, _), _ = project_both(R1[0], t1[0])
        fd_l = np.einsum("ij,ij->i", (uv_l1 - uv_l) / h, n_l)
        fd_r = np.einsum("ij,ij->i", (uv_r1 - uv_r) / h, n_r)
        np.testing.assert_allclose(
            rows["left"][:, k], fd_l, rtol=1e-4, atol=1e-3 * np.abs(fd_l).max()
        )
        np.testing.assert_allclose(
            rows["right"][:, k], fd_r, rtol=1e-4, atol=1e-3 * np.abs(fd_r).max()
        )


def test_visibility_targets_lie_just_outside_the_geom() -> None:
    """EdgeModel.outward leaves the primitive: the round outline's tangent points, moved 1 mm
    along it, are outside the cylinder (a ray to them from either stereo camera grazes it)."""
    cyl = Primitive("c", "cylinder", np.array([0.048, 0.04, 0.0]), np.eye(4), 0)
    box = Primitive(
        "b",
        "box",
        np.array([0.015, 0.01, 0.006]),
        make_transform(np.eye(3), np.array([0.1, 0, 0])),
        1,
    )
    geo = HandGeometry((cyl, box), np.array([0, 1]), np.array([0]))
    model = edge_model(geo, np.array([0.6, 0.2, 0.7]), step_m=0.004)
    np.testing.assert_allclose(np.linalg.norm(model.outward, axis=1), 1.0)
    p = model.points_m + 0.001 * model.outward
    on_cyl = model.geom_id == 0
    assert np.all(np.hypot(p[on_cyl, 0], p[on_cyl, 1]) > 0.048 - 1e-9)
    q = np.abs(p[~on_cyl] - [0.1, 0, 0]) - box.size_m
    assert np.all(q.max(axis=1) > 0)  # each moved box edge point is outside the box


def test_grouped_irls_weights_each_kind_by_its_scale_and_drops_a_shifted_edge() -> None:
    """Two kinds of rows (noise 2 px and 0.05 px) and 20 edges of 10 rows each; one edge's
    precise rows all shifted by 0.15 px, inside each row's inlier band. Per-kind scales find
    the two noise levels and recover the step better than one shared scale, and the
    edge-level weights take the shifted edge out as a whole."""
    rng = np.random.default_rng(5)
    M = 400
    rows = rng.normal(size=(1, M, 6)) * np.array([300, 300, 300, 20, 20, 20])
    truth = np.array([0.001, -0.002, 0.003, 0.01, 0.0, -0.01])
    groups = np.repeat([0, 1], M // 2)
    noise = np.where(groups == 0, 2.0, 0.05) * rng.normal(size=M)
    edges = np.tile(np.repeat(np.arange(20), 10), 2)
    bad = (edges == 3) & (groups == 1)
    d = (rows[0] @ truth + noise + 0.15 * bad)[None]
    mask = np.ones((1, M), dtype=bool)
    floors = np.array([0.01, 0.01])
    shared, _, _, _ = irls_steps(rows, d, mask, None, 0.01, inner=6)
    grouped, _, scale, _ = irls_steps(rows, d, mask, groups, floors, inner=6)
    by_edge, w, _, _ = irls_steps(rows, d, mask, groups, floors, inner=6, edges=edges)
    err = [float(np.abs(x[0] - truth)[:3].max()) for x in (shared, grouped, by_edge)]
    assert scale[0, 0] > 10 * scale[0, 1], scale
    assert err[1] < 0.8 * err[0] and err[2] < 0.8 * err[0], err
    assert w[0, bad].max() < 0.05 < 0.5 < w[0, ~bad].mean(), (w[0, bad].max(), w[0, ~bad].mean())


def _three_primitives() -> HandGeometry:
    tilt = make_transform(_tilt([1, 2, 0], 30), np.array([0.05, -0.02, 0.01]))
    return HandGeometry(
        (
            Primitive("b", "box", np.array([0.02, 0.03, 0.01]), tilt, 0),
            Primitive(
                "c",
                "capsule",
                np.array([0.008, 0.02, 0.0]),
                make_transform(_tilt([0, 1, 0], 90), np.array([0.0, 0.05, 0.0])),
                1,
            ),
            Primitive(
                "y",
                "cylinder",
                np.array([0.03, 0.01, 0.0]),
                make_transform(np.eye(3), np.array([0.0, 0.0, -0.04])),
                2,
            ),
        ),
        np.array([0, 1, 2]),
        np.array([0]),
    )


def test_hand_sdf_distances_and_normals_match_finite_differences() -> None:
    """The signed distance of the union of a box, a capsule and a cylinder: its normals
    against central differences of the distance itself, and known distances."""
    geo = _three_primitives()
    rng = np.random.default_rng(7)
    p = rng.uniform(-0.08, 0.1, size=(400, 3))
    d, n = hand_sdf(geo, p)
    h = 1e-7
    fd = np.stack(
        [(hand_sdf(geo, p + h * e)[0] - hand_sdf(geo, p - h * e)[0]) / (2 * h) for e in np.eye(3)],
        axis=1,
    )
    smooth = np.abs(np.linalg.norm(fd, axis=1) - 1.0) < 1e-4  # off the distance field's kinks
    assert smooth.mean() > 0.9
    np.testing.assert_allclose(n[smooth], fd[smooth], atol=1e-5)
    # With each point's own primitive the answer is that primitive's, not the union's.
    own = np.full(len(p), 2)
    d2, _ = hand_sdf(geo, p, own)
    assert np.all(d2 >= d - 1e-12) and np.any(d2 > d + 1e-3)
    # 1 cm out from the cylinder's bottom cap, from its side, and 5 mm inside the capsule.
    q = np.array([[0.0, 0.0, -0.06], [0.04, 0.0, -0.04], [0.0, 0.05, 0.003]])
    np.testing.assert_allclose(hand_sdf(geo, q)[0], [0.01, 0.01, -0.005], atol=1e-12)


def test_depth_rows_predict_the_change_of_surface_distance() -> None:
    """A point's surface distance changes with a pose step (v, ω) by −row·(v, ω), the row the
    tracker builds from the surface normal exactly as for an edge (pose_rows)."""
    geo = _three_primitives()
    rng = np.random.default_rng(8)
    R0, t0 = _tilt([0.3, 1, 0.2], 40), np.array([0.02, -0.01, 0.9])
    X = rng.uniform(-0.06, 0.08, size=(60, 3)) @ R0.T + t0  # camera-frame points

    def dist(R: np.ndarray, t: np.ndarray) -> np.ndarray:
        return hand_sdf(geo, (X - t) @ R)[0]

    d0, n_h = hand_sdf(geo, (X - t0) @ R0)
    rows = pose_rows(n_h @ R0.T, X, np.tile(t0, (len(X), 1)))
    h = 1e-7
    for k in range(6):
        step = np.zeros((1, 6))
        step[0, k] = h
        R1, t1 = apply_steps(R0[None], t0[None], step, 1.0, 1.0)
        fd = (dist(R1[0], t1[0]) - d0) / h
        ok = np.abs(fd + rows[:, k]) < 1e-4 * (1 + np.abs(rows[:, k]))
        assert ok.mean() > 0.9, (k, ok.mean())  # all but points on a kink of the field


def test_depth_points_lie_on_the_hand(world: World) -> None:
    """The depth pixels the tracker picks at the FK prediction (1 cm / 3 deg off) are on the
    true hand's surface: not the table beside the fingers, not the arm behind the wrist."""
    _present(world, "near_left")
    frame = capture_frame(world, q_rad=_wrong_joints(world))
    assert frame.depth is not None and frame.depth.camera == "tof"
    tracker = HandTracker(world)
    prep = tracker.prepare(frame)
    assert not isinstance(prep, str), prep
    assert prep.depth is not None and prep.geometry is not None
    assert len(prep.depth) >= 100, len(prep.depth)
    T_true = np.diag([1.0, -1.0, -1.0, 1.0]) @ true_hand_in_camera(world)  # left optical frame
    p_h = (prep.depth.X_left - T_true[:3, 3]) @ T_true[:3, :3]
    d = np.abs(hand_sdf(prep.geometry, p_h)[0])
    assert np.median(d) < 0.001 and np.percentile(d, 95) < 0.003, (
        np.median(d),
        np.percentile(d, 95),
    )
    # Without a depth image the tracker uses edges alone (and says nothing is wrong).
    no_depth = capture_frame(world, q_rad=_wrong_joints(world), depth=False)
    prep2 = tracker.prepare(no_depth)
    assert not isinstance(prep2, str) and prep2.depth is None
