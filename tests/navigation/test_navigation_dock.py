"""Pallet detection under the realistic preset: the staging pose's view of the pallet is usable
when the camera's calibration tilts the floor it sees."""

from __future__ import annotations

import numpy as np

from robot import World
from robot.navigation import (
    detect_pallet,
    expected_pose,
    fork_camera_points,
    insertion_pose,
    pre_dock_pose,
    transform_points,
)

# A hall whose realistic camera error lifted the floor at 3.5 m into the pallet's height band:
# the fit was right, but scored 0.39 (under `usable`) before the floor was levelled.
TILTED_SEED = 864234665346756219


def _truth(world: World, body: str) -> np.ndarray:
    T = world.body_pose(body)
    return np.array([T[0, 3], T[1, 3], np.arctan2(T[1, 0], T[0, 0])])


def test_the_pallet_is_detected_from_the_staging_pose_through_a_tilted_camera() -> None:
    world = World("warehouse", seed=TILTED_SEED, realism="realistic", use_gl=False, safety=False)
    prior = expected_pose(world, "pallet_a")
    world.teleport_base([*pre_dock_pose(insertion_pose(prior), 3.0), 0.0])
    world.run_for(0.5)
    pts = fork_camera_points(world)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    pose = world.true_base_pose()
    cloud = np.column_stack([transform_points(pose, pts[:, :2]), pts[:, 2]])
    det = detect_pallet(cloud, prior, level_floor=True)
    assert det is not None and det.usable, det
    err = det.pose - _truth(world, "pallet_a")
    assert np.hypot(err[0], err[1]) < 0.03 and abs(err[2]) < np.radians(2.0), err
