"""Putting the hand in front of the cameras: for tests, the benchmark and classifier training.

A sampled tool pose over the table, reached by IK and a joint move, and the neck turned so the
left stereo camera looks at the hand — what a task does before tracking the hand.
"""

from __future__ import annotations

import numpy as np

from ..._ik import solve_ik
from ..._neck import look_at
from ..._spatial import (
    FloatArray,
    invert_transform,
    make_transform,
    rotation_about_axis,
    rotation_angle_rad,
)
from ..._world import World
from ._frame import STEREO_LEFT, believed_configuration, tool_site

# Where the hand works over the bench table (world frame, metres).
WORKSPACE_LO_M = np.array([0.32, -0.22, 0.86])
WORKSPACE_HI_M = np.array([0.58, 0.22, 1.08])


def sample_hand_pose(rng: np.random.Generator) -> FloatArray:
    """A palm-down-ish tool pose over the table: yaw ±90°, tilt up to 30°."""
    p = rng.uniform(WORKSPACE_LO_M, WORKSPACE_HI_M)
    R_down = np.diag([1.0, -1.0, -1.0])  # tool z (approach) pointing down
    yaw = rotation_about_axis(np.array([0.0, 0.0, 1.0]), rng.uniform(-np.pi / 2, np.pi / 2))
    axis = rng.normal(size=3)
    axis[2] = 0.0
    tilt = rotation_about_axis(axis, np.deg2rad(rng.uniform(0.0, 30.0)))
    return make_transform(tilt @ yaw @ R_down, p)


def present_hand(
    world: World, T_world_tool: FloatArray, camera: str = STEREO_LEFT, settle_s: float = 0.4
) -> bool:
    """Move the arm to T_world_tool (IK, joint trajectory) and aim `camera` at the hand.

    Returns False (arm not moved) when IK finds no solution."""
    q = believed_configuration(world)
    ik = solve_ik(world.robot, T_world_tool, q, rng=np.random.default_rng(0))
    if not ik.success:
        return False
    world.move_joints(ik.q_arm_rad)
    while not world.trajectory_done():
        world.run_for(0.1)
    q = believed_configuration(world)
    hand_m = world.robot.frame_pose(q)[:3, 3]
    world.set_neck(look_at(world.robot, q, hand_m, camera).q_neck)
    world.run_for(settle_s)
    return True


def true_hand_in_camera(
    world: World, camera: str = STEREO_LEFT, frame: str | None = None
) -> FloatArray:
    """Ground truth T_cam_hand (MuJoCo camera frame, true extrinsics): what tracking should find."""
    T_world_cam = world.T_world_camera(camera, believed=False)
    return invert_transform(T_world_cam) @ world.site_pose(
        tool_site(world) if frame is None else frame
    )


def pose_error_mm_deg(T_a: FloatArray, T_b: FloatArray) -> tuple[float, float]:
    """Distance between two poses' origins [mm] and the angle between their rotations [deg]."""
    d = float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3])) * 1e3
    return d, float(np.rad2deg(rotation_angle_rad(T_a[:3, :3].T @ T_b[:3, :3])))
