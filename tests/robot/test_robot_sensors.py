"""Depth cameras: the table top from the depth cloud, calibration error, GL vs ray casting."""

from __future__ import annotations

import numpy as np
import pytest

from robot import ARMS, UnknownNameError, World, depth_to_points


def _table_points(world: World, pts: np.ndarray, band_m: float = 0.02) -> np.ndarray:
    """Points near the table-top height that are not on or next to an object."""
    top = world.table_height_m()
    keep = np.abs(pts[:, 2] - top) < band_m
    for obj in world.objects_info():
        radius = 0.5 * float(np.linalg.norm(obj.size_m[:2])) + 0.02
        keep &= np.linalg.norm(pts[:, :2] - obj.pos_m[:2], axis=1) > radius
    paper = world.body_pose("target_paper")[:3, 3]
    keep &= np.linalg.norm(pts[:, :2] - paper[:2], axis=1) > 0.2  # the sheet is 1 mm proud
    return pts[keep]


def test_ideal_depth_cloud_puts_table_top_within_1mm() -> None:
    w = World("bench", seed=0, realism="ideal", use_gl=False)
    table = _table_points(w, w.point_cloud("tof"))
    assert len(table) > 2000, "the depth camera should see a large part of the table"
    err = np.abs(table[:, 2] - w.table_height_m())
    assert np.median(err) < 1e-3 and np.percentile(err, 95) < 1e-3


def test_realistic_table_height_error_matches_calibration_error() -> None:
    for seed in (1, 2, 3):
        w = World("bench", seed=seed, realism="realistic", use_gl=False)
        T_true = w.T_world_camera("tof", believed=False)
        T_believed = w.T_world_camera("tof", believed=True)
        assert w.cameras is not None
        K = w.cameras.intrinsics("tof")
        clean = w.depth_image("tof", noisy=False)
        # Table pixels, chosen on the true (clean) cloud, then seen through the noisy sensor.
        true_pts = depth_to_points(clean, K, T_true)
        table = np.isin(np.arange(len(true_pts)), _table_index(w, true_pts))
        mask = np.zeros(clean.shape, dtype=bool)
        mask[np.nonzero(np.isfinite(clean))] = table
        noisy = w.depth_image("tof", noisy=True)
        seen_depth = np.where(mask, noisy, np.nan)
        seen = depth_to_points(seen_depth, K, T_believed)
        expected = depth_to_points(
            np.where(mask & np.isfinite(noisy), clean, np.nan), K, T_believed
        )
        height_err = np.median(seen[:, 2]) - w.table_height_m()
        predicted_err = np.median(expected[:, 2]) - w.table_height_m()
        # The measured table height is off by what the calibration error predicts ...
        assert abs(height_err - predicted_err) < 5e-4, (height_err, predicted_err)
        # ... and the error is really there: the believed camera is off by about a centimetre.
        offset = np.linalg.norm((T_believed @ np.linalg.inv(T_true))[:3, 3])
        assert 1e-4 < offset < 0.1


def _table_index(world: World, pts: np.ndarray) -> np.ndarray:
    top = world.table_height_m()
    keep = np.abs(pts[:, 2] - top) < 1e-3
    for obj in world.objects_info():
        radius = 0.5 * float(np.linalg.norm(obj.size_m[:2])) + 0.02
        keep &= np.linalg.norm(pts[:, :2] - obj.pos_m[:2], axis=1) > radius
    return np.nonzero(keep)[0]


def test_depth_noise_and_dropout_follow_the_preset() -> None:
    w = World("bench", seed=0, realism="realistic", use_gl=False)
    clean = w.depth_image("tof", noisy=False)
    noisy = w.depth_image("tof", noisy=True)
    both = np.isfinite(clean) & np.isfinite(noisy)
    dropped = np.isfinite(clean) & ~np.isfinite(noisy)
    assert 0.04 < dropped.mean() / np.isfinite(clean).mean() < 0.2
    assert np.std(noisy[both] - clean[both]) == pytest.approx(0.003, rel=0.15)


def test_gl_depth_agrees_with_ray_casting() -> None:
    gl = World("bench", seed=0, realism="ideal")
    if not gl.gl_available:
        pytest.skip("no offscreen GL on this machine; the ray-cast path is tested above")
    ray = World("bench", seed=0, realism="ideal", use_gl=False)
    a, b = gl.depth_image("tof", noisy=False), ray.depth_image("tof", noisy=False)
    both = np.isfinite(a) & np.isfinite(b)
    assert both.mean() > 0.5
    assert np.median(np.abs(a[both] - b[both])) < 1e-4
    rgb = gl.render_rgb("head_rgb")
    spec = ARMS.camera("head_rgb")
    assert rgb.shape == (spec.height, spec.width, 3) and rgb.std() > 5


def test_unknown_camera_lists_the_cameras() -> None:
    w = World("bench", seed=0, realism="ideal", use_gl=False)
    with pytest.raises(UnknownNameError, match="known: head_rgb, stereo_left"):
        w.depth_image("kinect")
