"""The simulated ARM-S robot: model, world, control, sensors, realism (imports no bartop package).

Public surface: `World` owns the simulation; `RobotState` is its published snapshot;
`RobotModel` is the pinocchio model built from the same MJCF; `Realism` presets; errors.
"""

import os

# MuJoCo picks its GL backend at import; EGL renders offscreen on CPU mesa with no display.
os.environ.setdefault("MUJOCO_GL", "egl")

from ._assets import (
    ARM_JOINTS,
    BENCH_OBJECTS,
    EE_SITE,
    GRASP_SITE,
    HAND_JOINTS,
    NECK_JOINTS,
    ROBOT_JOINTS,
    ROBOT_XML,
    SCENES,
    TACTILE_PADS,
    BenchObject,
    scene_path,
)
from ._control import ArmMode, Gains, JointLimits, RobotController, limit_torques
from ._errors import ConfigurationError, LimitError, RobotError, UnknownNameError
from ._geometry import GeomSpec, scene_geoms
from ._ik import IKResult, pose_error, solve_ik
from ._kinematics import RobotModel, robot_joint_limits
from ._neck import LookAtResult, look_at
from ._pacing import PACING_MODES, Pacer
from ._realism import IDEAL, PRESETS, REALISTIC, EpisodeErrors, Realism, realism_preset
from ._seeds import SEED_LIMIT, check_seed, derive_seed
from ._sensors import CAMERAS, CameraSpec, Intrinsics, apply_depth_noise, depth_to_points
from ._spatial import (
    invert_transform,
    make_transform,
    matrix_to_quat_wxyz,
    quat_wxyz_to_matrix,
    rotation_angle_rad,
    rotation_log,
    yaw_matrix,
)
from ._state import RobotState
from ._trajectory import JointTrajectory, TrajectorySample
from ._world import ObjectInfo, World

__version__ = "0.1.0"

__all__ = [
    "ARM_JOINTS",
    "BENCH_OBJECTS",
    "CAMERAS",
    "EE_SITE",
    "GRASP_SITE",
    "HAND_JOINTS",
    "IDEAL",
    "NECK_JOINTS",
    "PACING_MODES",
    "PRESETS",
    "REALISTIC",
    "ROBOT_JOINTS",
    "ROBOT_XML",
    "SCENES",
    "SEED_LIMIT",
    "TACTILE_PADS",
    "ArmMode",
    "BenchObject",
    "CameraSpec",
    "ConfigurationError",
    "EpisodeErrors",
    "Gains",
    "GeomSpec",
    "IKResult",
    "Intrinsics",
    "JointLimits",
    "JointTrajectory",
    "LimitError",
    "LookAtResult",
    "ObjectInfo",
    "Pacer",
    "Realism",
    "RobotController",
    "RobotError",
    "RobotModel",
    "RobotState",
    "TrajectorySample",
    "UnknownNameError",
    "World",
    "apply_depth_noise",
    "check_seed",
    "depth_to_points",
    "derive_seed",
    "invert_transform",
    "limit_torques",
    "look_at",
    "make_transform",
    "matrix_to_quat_wxyz",
    "pose_error",
    "quat_wxyz_to_matrix",
    "realism_preset",
    "robot_joint_limits",
    "rotation_angle_rad",
    "rotation_log",
    "scene_geoms",
    "scene_path",
    "solve_ik",
    "yaw_matrix",
]
