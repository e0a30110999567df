"""The first catalog tasks in the realistic preset (encoder offsets, calibration error)."""

from __future__ import annotations

import numpy as np
import pytest

from robot import World
from tasks import execute_in_world

POINT = np.array([0.6, -0.2, 0.75])


@pytest.mark.parametrize("seed", [1, 2])
def test_look_at_centres_the_point_with_realistic_errors(seed: int) -> None:
    world = World("bench", seed=seed, realism="realistic", use_gl=False)
    out = execute_in_world(world, "look_at", {"point": POINT.tolist()})
    assert out.success, out.failure_reason
    T = world.T_world_camera("tof", believed=False)
    ray = T[:3, :3].T @ (POINT - T[:3, 3])
    off_axis_deg = np.rad2deg(np.arccos(-ray[2] / np.linalg.norm(ray)))
    # The neck's own error plus the camera's extrinsic error (~0.5°): well inside the view.
    assert off_axis_deg < 2.0, off_axis_deg


def test_move_to_pose_with_realistic_errors() -> None:
    world = World("bench", seed=1, realism="realistic", use_gl=False)
    out = execute_in_world(world, "move_to_pose", {"position": [0.5, 0.1, 0.95]})
    assert out.success, out.failure_reason
    assert np.linalg.norm(world.true_ee_pose()[:3, 3] - [0.5, 0.1, 0.95]) < 0.01
