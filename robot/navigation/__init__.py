"""APPLE's forklift navigation: kinematic model, lattice planner, trajectory optimiser, MPC.

Public surface: `ForkliftParams`/`FORKLIFT` and the bicycle model (`limit_command`,
`integrate_pose`); `OccupancyGrid`, `grid_from_boxes`, `Footprint`; `LatticePlanner` (A* over
forward and reverse primitives; `NoPathError` is `no_path`); `optimise_path` and `Reference`;
`plan_reference` (both in one call); `TrackingMpc`; `NavStatus` (what a `Navigator` plans and
tracks, published for the console). Errors are `NavigationError`s.
"""

from ._drive import FORK_LIFT_RANGE_M, ForkliftDrive, OdometrySample, OdometrySensor, SlipModel
from ._errors import NavigationError, NoPathError, StartBlockedError
from ._grid import Footprint, OccupancyGrid, cspace_obstacles, footprint_rectangles, grid_from_boxes
from ._lattice import LatticeConfig, LatticePath, LatticePlanner, Primitive, motion_primitives
from ._lidar import LidarScan, LidarSensor
from ._localisation import (
    Localiser,
    MatchResult,
    compose,
    correlative_search,
    match_scan,
    relative,
    transform_points,
)
from ._map import pallet_footprint, static_boxes, static_map
from ._mpc import MpcCommand, MpcConfig, TrackingMpc
from ._navigator import (
    PRE_DOCK_TRIES,
    DockOutcome,
    Navigator,
    NavStats,
    PalletApproach,
    approach,
    expected_pose,
    insert_forks,
    lift,
    pre_dock_pose,
)
from ._pallet import (
    PALLET_DEPTH_M,
    PALLET_HEIGHT_M,
    PALLET_LENGTH_M,
    PalletDetection,
    detect_lifted_pallet,
    detect_pallet,
    fork_camera_points,
    insertion_pose,
    pallet_sdf,
)
from ._planner import PlannedPath, plan_reference
from ._smoothing import (
    Reference,
    SmoothingConfig,
    blend_ends,
    optimise_path,
    speed_profile,
    straight_reference,
)
from ._status import NavStatus, TrackingSample
from ._vehicle import (
    FORKLIFT,
    DriveState,
    ForkliftParams,
    check_pose,
    integrate_pose,
    limit_command,
    wrap_angle,
)

__all__ = [
    "FORKLIFT",
    "FORK_LIFT_RANGE_M",
    "PALLET_DEPTH_M",
    "PALLET_HEIGHT_M",
    "PALLET_LENGTH_M",
    "PRE_DOCK_TRIES",
    "DockOutcome",
    "DriveState",
    "Footprint",
    "ForkliftDrive",
    "ForkliftParams",
    "LatticeConfig",
    "LatticePath",
    "LatticePlanner",
    "LidarScan",
    "LidarSensor",
    "Localiser",
    "MatchResult",
    "MpcCommand",
    "MpcConfig",
    "NavStats",
    "NavStatus",
    "NavigationError",
    "Navigator",
    "NoPathError",
    "OccupancyGrid",
    "OdometrySample",
    "OdometrySensor",
    "PalletApproach",
    "PalletDetection",
    "PlannedPath",
    "Primitive",
    "Reference",
    "SlipModel",
    "SmoothingConfig",
    "StartBlockedError",
    "TrackingMpc",
    "TrackingSample",
    "approach",
    "blend_ends",
    "check_pose",
    "compose",
    "correlative_search",
    "cspace_obstacles",
    "detect_lifted_pallet",
    "detect_pallet",
    "expected_pose",
    "footprint_rectangles",
    "fork_camera_points",
    "grid_from_boxes",
    "insert_forks",
    "insertion_pose",
    "integrate_pose",
    "lift",
    "limit_command",
    "match_scan",
    "motion_primitives",
    "optimise_path",
    "pallet_footprint",
    "pallet_sdf",
    "plan_reference",
    "pre_dock_pose",
    "relative",
    "speed_profile",
    "static_boxes",
    "static_map",
    "straight_reference",
    "transform_points",
    "wrap_angle",
]
