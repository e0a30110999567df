"""The simulated robots: specs, world, model, control, sensors, realism (imports no bartop package).

Public surface: `RobotSpec`/`SceneSpec` say what a robot and a scene are (`ARMS`, `BENCH`, `MANIP`);
`Fixture`/`FixtureSpec` a scene's articulated parts (`Stapler`);
`World` owns the simulation; `RobotState` is its published snapshot;
`RobotModel` is the pinocchio model built from the same MJCF; `Realism` presets; errors.
"""

import os

# MuJoCo picks its GL backend at import; EGL renders offscreen on CPU mesa with no display.
os.environ.setdefault("MUJOCO_GL", "egl")

from ._control import ArmLimits, ArmMode, Gains, JointLimits, RobotController, limit_torques
from ._errors import ConfigurationError, LimitError, PhysicsError, RobotError, UnknownNameError
from ._geometry import GeomSpec, scene_geoms
from ._gripper import BarrettHand, BeltGripper, Gripper, GripperState, ParallelGripper
from ._ik import IKResult, pose_error, solve_ik
from ._kinematics import RobotModel, robot_joint_limits
from ._neck import LookAtResult, look_at
from ._pacing import PACING_MODES, Pacer
from ._realism import IDEAL, PRESETS, REALISTIC, EpisodeErrors, Realism, realism_preset
from ._seeds import SEED_LIMIT, check_seed, derive_seed
from ._sensor_set import EncoderSample, Sensor, SensorSet, WrenchSample
from ._sensors import CameraSensor, ImageSample, Intrinsics, apply_depth_noise, depth_to_points
from ._spatial import (
    invert_transform,
    make_transform,
    matrix_to_quat_wxyz,
    quat_wxyz_to_matrix,
    rotation_angle_rad,
    rotation_log,
    yaw_matrix,
)
from ._spec import (
    BaseSpec,
    CameraSpec,
    ForceTorqueSpec,
    GripperSpec,
    JointGroup,
    ReachPoint,
    RobotSpec,
    SceneSpec,
    SupportSurface,
    TactileSpec,
)
from ._state import RobotState
from ._trajectory import JointTrajectory, TrajectorySample, rest_to_rest_time_s
from ._world import ObjectInfo, World
from .fixtures import DRIVE_FORCE_N, Fixture, FixtureSpec, Flashlight, Phone, Stapler
from .robots import APPLE, ARMS, ROBOTS, robot_spec
from .scenes import BENCH, BENCH_OBJECTS, MANIP, SCENES, BenchObject, scene_spec

__version__ = "0.1.0"

__all__ = [
    "APPLE",
    "ARMS",
    "BENCH",
    "BENCH_OBJECTS",
    "DRIVE_FORCE_N",
    "IDEAL",
    "MANIP",
    "PACING_MODES",
    "PRESETS",
    "REALISTIC",
    "ROBOTS",
    "SCENES",
    "SEED_LIMIT",
    "ArmLimits",
    "ArmMode",
    "BarrettHand",
    "BaseSpec",
    "BeltGripper",
    "BenchObject",
    "CameraSensor",
    "CameraSpec",
    "ConfigurationError",
    "EncoderSample",
    "EpisodeErrors",
    "Fixture",
    "FixtureSpec",
    "Flashlight",
    "ForceTorqueSpec",
    "Gains",
    "GeomSpec",
    "Gripper",
    "GripperSpec",
    "GripperState",
    "IKResult",
    "ImageSample",
    "Intrinsics",
    "JointGroup",
    "JointLimits",
    "JointTrajectory",
    "LimitError",
    "LookAtResult",
    "ObjectInfo",
    "Pacer",
    "ParallelGripper",
    "Phone",
    "PhysicsError",
    "ReachPoint",
    "Realism",
    "RobotController",
    "RobotError",
    "RobotModel",
    "RobotSpec",
    "RobotState",
    "SceneSpec",
    "Sensor",
    "SensorSet",
    "Stapler",
    "SupportSurface",
    "TactileSpec",
    "TrajectorySample",
    "UnknownNameError",
    "World",
    "WrenchSample",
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
    "rest_to_rest_time_s",
    "robot_joint_limits",
    "robot_spec",
    "rotation_angle_rad",
    "rotation_log",
    "scene_geoms",
    "scene_spec",
    "solve_ik",
    "yaw_matrix",
]
