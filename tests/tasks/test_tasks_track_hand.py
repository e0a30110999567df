"""The track_hand task: the seen hand matches the truth in the camera frame (realistic preset,
encoder and calibration errors on); a hand out of view fails `not_visible`."""

from __future__ import annotations

import numpy as np
import pytest

from robot import World, invert_transform, make_transform, yaw_matrix
from robot.perception.hands import STEREO_LEFT, pose_error_mm_deg, present_hand, true_hand_in_camera
from tasks import execute_in_world

R_DOWN = np.diag([1.0, -1.0, -1.0])
CENTRE = make_transform(yaw_matrix(0.4) @ R_DOWN, np.array([0.45, 0.1, 0.95]))


@pytest.fixture
def world() -> World:
    w = World("bench", seed=1, realism="realistic", objects=["rock"])
    if not w.gl_available:
        pytest.skip("hand tracking needs RGB images: no offscreen GL on this machine")
    return w


def test_the_task_sees_the_hand_where_it_is(world: World) -> None:
    assert present_hand(world, CENTRE)
    out = execute_in_world(world, "track_hand", {}, max_sim_s=10.0)
    assert out.success, (out.failure_reason, out.result)
    T_world_hand = np.array(out.result["T_world_hand"])
    T_cam_seen = invert_transform(world.T_world_camera(STEREO_LEFT, believed=True)) @ T_world_hand
    err_mm, err_deg = pose_error_mm_deg(T_cam_seen, true_hand_in_camera(world))
    assert err_mm < 3.0 and err_deg < 1.5, (err_mm, err_deg)
    # Encoder offsets and the head camera's calibration put FK several millimetres off.
    assert out.result["fk_offset_mm"] > 1.0
    assert np.array(out.result["T_fk_to_seen"]).shape == (4, 4)


def test_a_hand_out_of_view_is_not_visible(world: World) -> None:
    assert present_hand(world, CENTRE)
    world.set_neck([1.2, 0.0, 0.0, 0.0])  # look far to the left: the hand leaves the images
    world.run_for(1.0)
    out = execute_in_world(world, "track_hand", {}, max_sim_s=10.0)
    assert not out.success and out.failure_reason == "not_visible", out.result
    assert "T_world_hand" not in out.result
