"""APPLE's robot: a forklift AGV with a 7-DOF iiwa-like torque-controlled arm and a belt gripper.

The kinematics, limits and the gripper's mechanics live in `assets/apple_robot.xml`.
"""

from __future__ import annotations

from .._assets import ASSETS_DIR
from .._spec import BaseSpec, CameraSpec, GripperSpec, JointGroup, RobotSpec

_DEG = 3.141592653589793 / 180.0
_ROLLERS = tuple(
    f"belt_f{f}_{ph}_r{k}" for f in (1, 2) for ph in ("prox", "dist") for k in range(4)
)
_FINGERS = ("belt_f1_prox", "belt_f1_dist", "belt_f2_prox", "belt_f2_dist")

APPLE = RobotSpec(
    name="apple",
    mjcf=ASSETS_DIR / "apple_robot.xml",
    description="APPLE: forklift AGV, 7-DOF iiwa-like arm, underactuated belt gripper",
    arm=JointGroup(
        joints=tuple(f"iiwa_j{i}" for i in range(1, 8)),
        # LBR iiwa 14 R820 rated joint speeds: 85, 85, 100, 75, 130, 135, 135 deg/s.
        v_max=tuple(v * _DEG for v in (85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0)),
        a_max=(4.0, 4.0, 5.0, 5.0, 8.0, 8.0, 8.0),
    ),
    gripper=GripperSpec(
        kind="belt",
        group=JointGroup(_FINGERS + _ROLLERS, v_max=(4.0,) * 4 + (60.0,) * 16, a_max=(20.0,) * 20),
        actuators=(
            "belt_grip_motor",
            "belt_f1_prox_belt",
            "belt_f1_dist_belt",
            "belt_f2_prox_belt",
            "belt_f2_dist_belt",
        ),
    ),
    base=BaseSpec(
        kind="planar",
        # x, y, yaw of the AGV, then the fork lift; navigation drives these (here they hold).
        group=JointGroup(
            ("base_x", "base_y", "base_yaw", "fork_lift"),
            v_max=(1.5, 1.5, 1.0, 0.2),
            a_max=(1.0, 1.0, 1.0, 0.5),
        ),
    ),
    ee_site="ee_site",
    # fork_depth: the mast camera looking along the forks (pallet detection, navigation).
    cameras=(
        CameraSpec("palm_depth", 160, 120, "depth"),
        CameraSpec("fork_depth", 160, 120, "depth", role="navigation"),
        # safety_cam: the human detection camera (robot.perception.people renders its
        # active-NIR frames itself; as a depth camera it also serves plain depth).
        CameraSpec("safety_cam", 320, 160, "depth", role="safety"),
    ),
)
