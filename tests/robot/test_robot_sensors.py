"""Depth cameras: the table top from the depth cloud, calibration error, GL vs ray casting."""

from __future__ import annotations

import numpy as np
import pytest

from robot import CAMERAS, UnknownNameError, World, invert_transform


def _table_points(world: World, pts: np.ndarray, band_m: float = 0.02) -> np.ndarray:
    top = world.table_height_m()
    return pts[np.abs(pts[:, 2] - top) < band_m]


def test_ideal_depth_cloud_puts_table_top_within_1mm() -> None:
    w = World("bench", seed=0, realism="ideal", use_gl=False)
    table = _table_points(w, w.point_cloud("tof"))
    assert len(table) > 2000, "the depth camera should see a large part of the table"
    err = np.abs(table[:, 2] - w.table_height_m())
    assert np.median(err) < 1e-3 and np.percentile(err, 95) < 1e-3


def test_realistic_table_height_error_matches_calibration_error() -> None:
    for seed in (1, 2, 3):
        w = World("bench", seed=seed, realism="realistic", use_gl=False)
        T_err_world = w.T_world_camera("tof", believed=True) @ invert_transform(
            w.T_world_camera("tof", believed=False)
        )
        true_pts = _table_points(w, w.point_cloud("tof", noisy=False, believed=False), 0.002)
        predicted = true_pts @ T_err_world[:3, :3].T + T_err_world[:3, 3]
        seen = w.point_cloud("tof", noisy=True, believed=True)
        seen = seen[np.abs(seen[:, 2] - np.median(predicted[:, 2])) < 0.015]
        assert abs(np.median(seen[:, 2]) - np.median(predicted[:, 2])) < 1.5e-3
        # The error is really there: the believed camera is off by a centimetre-scale amount.
        assert 1e-4 < np.linalg.norm(T_err_world[:3, 3]) < 0.1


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
    spec = CAMERAS["head_rgb"]
    assert rgb.shape == (spec.height, spec.width, 3) and rgb.std() > 5


def test_unknown_camera_lists_the_cameras() -> None:
    w = World("bench", seed=0, realism="ideal", use_gl=False)
    with pytest.raises(UnknownNameError, match="known: head_rgb, stereo_left"):
        w.depth_image("kinect")
