"""Robots and scenes as values: `RobotSpec` says what a robot is, `SceneSpec` where it works.

Nothing in robot/ assumes one particular robot at import time: the World, the pinocchio model,
the controller, the camera rig and the collision models are built from these values. Joint
vectors of a robot are ordered arm, gripper, neck, base (the groups a spec leaves empty take no
room), so the ARM-S vectors are exactly what they were before robots became values.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Literal, TypeVar

import numpy as np

from ._errors import ConfigurationError, UnknownNameError
from .fixtures._protocol import FixtureSpec

CameraKind = Literal["rgb", "depth"]
V = TypeVar("V")
GripperKind = Literal["barrett_hand", "parallel", "belt"]
BaseKind = Literal["planar", "free"]


@dataclass(frozen=True)
class JointGroup:
    """Joints commanded together, with their speed [rad/s | m/s] and acceleration limits."""

    joints: tuple[str, ...]
    v_max: tuple[float, ...]
    a_max: tuple[float, ...]

    def __post_init__(self) -> None:
        n = len(self.joints)
        if len(self.v_max) != n or len(self.a_max) != n:
            raise ConfigurationError(
                f"joint group {self.joints}: expected {n} speed and acceleration limits, "
                f"got {len(self.v_max)} and {len(self.a_max)}"
            )

    def __len__(self) -> int:
        return len(self.joints)


@dataclass(frozen=True)
class CameraSpec:
    name: str
    width: int
    height: int
    kind: CameraKind
    # "work": looks at the work surface (the arm's cameras); "navigation": a base camera
    # looking along the forks or the floor (it need not see the work surface).
    role: str = "work"


@dataclass(frozen=True)
class GripperSpec:
    """A gripper's joints (a `JointGroup`) and what kind it is (which `Gripper` drives it).

    With `actuators` empty, every gripper joint has its own joint actuator and the controller's
    torque-limited servo drives it (the BarrettHand-like hand). Otherwise these MJCF actuators
    drive the gripper (a tendon motor through a current limit, belt motors) and its joints are
    passive: the `Gripper` sets the actuators' controls itself.
    """

    kind: GripperKind
    group: JointGroup
    actuators: tuple[str, ...] = ()


@dataclass(frozen=True)
class BaseSpec:
    """A mobile base: `planar` is x, y, yaw joints (slide, slide, hinge); `free` a free joint."""

    kind: BaseKind
    group: JointGroup


@dataclass(frozen=True)
class ForceTorqueSpec:
    """MuJoCo force and torque sensor names of a wrist F/T sensor, and its site."""

    force: str
    torque: str
    site: str


@dataclass(frozen=True)
class TactileSpec:
    """Pressure pads of `cells` touch sensors each, named `tactile_<pad>_<cell:02d>`."""

    pads: tuple[str, ...]
    cells: int

    def sensor_names(self, pad: str) -> tuple[str, ...]:
        return tuple(f"tactile_{pad}_{i:02d}" for i in range(self.cells))


@dataclass(frozen=True)
class RobotSpec:
    """What a robot is: its MJCF, joint groups, frames, sensors and home pose."""

    name: str
    mjcf: Path
    arm: JointGroup
    ee_site: str
    gripper: GripperSpec | None = None
    neck: JointGroup | None = None
    base: BaseSpec | None = None
    grasp_site: str | None = None
    ft: ForceTorqueSpec | None = None
    tactile: TactileSpec | None = None
    cameras: tuple[CameraSpec, ...] = ()
    microphones: tuple[str, ...] = ()  # site names
    home_key: str = "home"
    description: str = ""

    # -- joint layout (arm, gripper, neck, base) ---------------------------------------------
    @cached_property
    def groups(self) -> dict[str, JointGroup]:
        """The non-empty joint groups by role, in vector order."""
        out = {"arm": self.arm}
        if self.gripper is not None:
            out["gripper"] = self.gripper.group
        if self.neck is not None:
            out["neck"] = self.neck
        if self.base is not None:
            out["base"] = self.base.group
        return out

    @cached_property
    def joints(self) -> tuple[str, ...]:
        return tuple(j for g in self.groups.values() for j in g.joints)

    @cached_property
    def slices(self) -> dict[str, slice]:
        """Where each role's joints sit in the robot's joint vectors (empty roles: empty)."""
        out, i = {}, 0
        for role in ("arm", "gripper", "neck", "base"):
            g = self.groups.get(role)
            n = 0 if g is None else len(g)
            out[role] = slice(i, i + n)
            i += n
        return out

    @property
    def arm_slice(self) -> slice:
        return self.slices["arm"]

    @property
    def gripper_slice(self) -> slice:
        return self.slices["gripper"]

    @property
    def neck_slice(self) -> slice:
        return self.slices["neck"]

    @property
    def base_slice(self) -> slice:
        return self.slices["base"]

    @cached_property
    def v_max(self) -> np.ndarray:
        return np.array([v for g in self.groups.values() for v in g.v_max], dtype=float)

    @cached_property
    def a_max(self) -> np.ndarray:
        return np.array([a for g in self.groups.values() for a in g.a_max], dtype=float)

    @property
    def has_hand(self) -> bool:
        return self.gripper is not None

    def camera(self, name: str) -> CameraSpec:
        for c in self.cameras:
            if c.name == name:
                return c
        raise UnknownNameError("camera", name, [c.name for c in self.cameras])

    @property
    def camera_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.cameras)


@dataclass(frozen=True)
class ReachPoint:
    """Where on an object the arm must reach (a handle), and from how far.

    `point_obj_m`: (x, y) in the object's frame; `reach_m`: the largest horizontal distance
    from the shoulder it may be placed at (None: the scene's `reach_m`); smaller for a grasp
    high above the table, which the arm reaches less far out.

    `facing_rad`: None lets layouts turn the object any way (yaw uniform in [-pi, pi)); a range
    (lo, hi) lays it as a person sets a tool down for the robot: the object's x axis at lo..hi
    [rad] (counter-clockwise) from the bearing of the object from the arm's shoulder, drawn
    uniformly from the same seeded draw, so every other object's pose is unchanged.

    `clear_obj_m`: None, or a box (x_lo, x_hi, y_lo, y_hi) [m] in the object's frame that the
    layout keeps as free as the object itself (no other object, no fixture's keep-out in it):
    the room the hand needs to come in, e.g. behind a tool's grip. It joins the object's
    footprint for the layout only.
    """

    object: str
    point_obj_m: tuple[float, float] = (0.0, 0.0)
    reach_m: float | None = None
    facing_rad: tuple[float, float] | None = None
    clear_obj_m: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.clear_obj_m is not None:
            x_lo, x_hi, y_lo, y_hi = self.clear_obj_m
            if not (all(np.isfinite(v) for v in self.clear_obj_m) and x_lo < x_hi and y_lo < y_hi):
                raise ConfigurationError(
                    f"ReachPoint {self.object!r}: clear_obj_m must be finite (x_lo, x_hi, "
                    f"y_lo, y_hi) with x_lo < x_hi and y_lo < y_hi, got {self.clear_obj_m}"
                )
        if self.facing_rad is not None:
            lo, hi = self.facing_rad
            if not (-np.pi <= lo <= hi <= np.pi):
                raise ConfigurationError(
                    f"ReachPoint {self.object!r}: facing_rad must be (lo, hi) with "
                    f"-pi <= lo <= hi <= pi, got {self.facing_rad}"
                )


@dataclass(frozen=True)
class Zone:
    """A named floor area (navigation goals): centre pose (x [m], y [m], yaw [rad]) and half
    extents [m] along its own x and y."""

    name: str
    pose: tuple[float, float, float]
    half_xy_m: tuple[float, float] = (0.5, 0.5)


@dataclass(frozen=True)
class FloorObject:
    """An object standing on the floor whose pose is uncertain per episode: uniform offsets
    of up to `spread_xy_m` per axis and `spread_yaw_rad` about its nominal (MJCF) pose."""

    name: str
    spread_xy_m: float = 0.0
    spread_yaw_rad: float = 0.0


@dataclass(frozen=True)
class SceneSpec:
    """Where a robot works: the scene MJCF (no robot in it), the robot it hosts and where.

    `surfaces` are the names of box geoms things rest on (the first is the main work surface);
    `objects` the free bodies a task may move, in file order; `fixtures` articulated or fixed
    bodies tasks use (e.g. the target sheet, the stapler): see `FixtureSpec`.
    """

    name: str
    mjcf: Path
    robot: RobotSpec
    surfaces: tuple[str, ...] = ()
    objects: tuple[str, ...] = ()
    fixtures: tuple[FixtureSpec, ...] = ()
    robot_mount_pos_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    robot_mount_quat_wxyz: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    description: str = ""
    # Horizontal reach [m] from the arm's shoulder within which objects are placed.
    reach_m: float = field(default=0.80)
    # False keeps every object where the MJCF puts it (a test rig, a staged cluster).
    randomize_layout: bool = True
    # Objects whose grasp is not at the footprint centre, or sits high: layouts keep their
    # reach point, not the centre, within reach.
    reach_points: tuple[ReachPoint, ...] = ()
    # Named floor zones (navigation goals) and floor objects placed per seed (pallets).
    zones: tuple[Zone, ...] = ()
    floor_objects: tuple[FloorObject, ...] = ()

    def fixture(self, name: str) -> FixtureSpec:
        for f in self.fixtures:
            if f.name == name:
                return f
        raise UnknownNameError(f"fixture of scene {self.name!r}", name, self.fixture_names)

    @property
    def fixture_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fixtures)


def by_name(kind: str, value: object, table: Mapping[str, V], value_type: type[V]) -> V:
    """A value of `table` by name (or the value itself), else an UnknownNameError listing the
    names: how robots and scenes are looked up."""
    if isinstance(value, value_type):
        return value
    if not isinstance(value, str) or value not in table:
        raise UnknownNameError(kind, value, table)
    return table[value]


@dataclass(frozen=True)
class SupportSurface:
    """A box surface things rest on, in world coordinates [m] (axis-aligned boxes only)."""

    name: str
    center_xy_m: tuple[float, float]
    half_xy_m: tuple[float, float]
    top_z_m: float

    def contains_xy(self, xy: np.ndarray | tuple[float, float], margin_m: float = 0.0) -> bool:
        """Whether a point lies on the surface, at least `margin_m` from every edge."""
        d = np.abs(np.asarray(xy, dtype=float) - np.asarray(self.center_xy_m))
        return bool(np.all(d <= np.asarray(self.half_xy_m) - margin_m))
