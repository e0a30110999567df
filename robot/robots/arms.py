"""ARM-S: a Barrett-WAM-like 7-DOF arm, a BarrettHand-like hand, a wrist F/T sensor and a neck.

The kinematics, limits and sensors live in `assets/arms_robot.xml`; this value names them.
"""

from __future__ import annotations

from .._assets import ASSETS_DIR
from .._spec import (
    CameraSpec,
    ForceTorqueSpec,
    GripperSpec,
    JointGroup,
    RobotSpec,
    TactileSpec,
)

_HAND_JOINTS = (
    "hand_f1_spread",
    "hand_f1_prox",
    "hand_f1_dist",
    "hand_f2_spread",
    "hand_f2_prox",
    "hand_f2_dist",
    "hand_f3_prox",
    "hand_f3_dist",
)

ARMS = RobotSpec(
    name="arms",
    mjcf=ASSETS_DIR / "arms_robot.xml",
    description="ARM-S: 7-DOF WAM-like arm, 3-finger hand, F/T, tactile pads, 4-axis neck",
    arm=JointGroup(
        joints=tuple(f"wam_j{i}" for i in range(1, 8)),
        v_max=(2.0, 2.0, 2.5, 2.5, 3.0, 3.0, 3.0),
        a_max=(4.0, 4.0, 6.0, 6.0, 8.0, 8.0, 8.0),
    ),
    gripper=GripperSpec(
        kind="barrett_hand",
        group=JointGroup(_HAND_JOINTS, v_max=(4.0,) * 8, a_max=(8.0,) * 8),
    ),
    neck=JointGroup(
        joints=("neck_pan", "neck_tilt", "neck_forward", "neck_tilt2"),
        v_max=(2.0, 2.0, 0.3, 2.0),
        a_max=(8.0,) * 4,
    ),
    ee_site="ee_site",
    grasp_site="grasp_site",
    ft=ForceTorqueSpec(force="ft_force", torque="ft_torque", site="ft_site"),
    tactile=TactileSpec(pads=("palm", "f1", "f2", "f3"), cells=24),
    # The head's cameras at the resolutions the console shows (the ToF matches an SR4000).
    cameras=(
        CameraSpec("head_rgb", 640, 480, "rgb"),
        CameraSpec("stereo_left", 320, 240, "rgb"),
        CameraSpec("stereo_right", 320, 240, "rgb"),
        CameraSpec("tof", 176, 144, "depth"),
    ),
    microphones=("mic_left", "mic_right"),
)
