"""Grippers behind one protocol: open, close, grasp with a force, state.

A gripper maps its own commands to joint targets and a torque limit; the robot controller's
gripper servo (a torque-limited PD per joint) does the rest, so the torque limit is the grip
force. The BarrettHand-like hand is the first implementation, a two-finger parallel gripper the
second; the World builds the one its `RobotSpec` names.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ._errors import ConfigurationError, LimitError
from ._spatial import FloatArray
from ._spec import GripperSpec


class GripperCommands(Protocol):
    """What a gripper needs from its World: a way to command joint targets, and a reading."""

    def command_gripper(self, target: FloatArray, max_torque_scale: float) -> None: ...

    def gripper_joint_state(self) -> tuple[FloatArray, FloatArray]: ...


@dataclass(frozen=True)
class GripperState:
    q: FloatArray  # joint positions [rad | m], the spec's order
    tau: FloatArray  # joint torques [N·m | N]
    closure: float  # 0 fully open .. 1 fully closed, from the joint ranges


class Gripper(Protocol):
    spec: GripperSpec

    def open(self) -> None: ...

    def close(self, max_torque_scale: float = 1.0) -> None: ...

    def grasp(self, force_scale: float) -> None: ...

    def state(self) -> GripperState: ...


class _RangeGripper(ABC):
    """Shared by grippers whose 'closed' is the upper end of every closing joint's range."""

    def __init__(
        self, spec: GripperSpec, world: GripperCommands, lower: FloatArray, upper: FloatArray
    ) -> None:
        self.spec = spec
        self._world = world
        self._lower = np.asarray(lower, dtype=float)
        self._upper = np.asarray(upper, dtype=float)

    @abstractmethod
    def close(self, max_torque_scale: float = 1.0) -> None:
        """Each gripper says what closed means."""

    def grasp(self, force_scale: float) -> None:
        """Close with the servo's torque limited to `force_scale` of the maximum (0, 1]."""
        if not 0.0 < force_scale <= 1.0:
            raise LimitError(f"force_scale must be in (0, 1], got {force_scale}")
        self.close(force_scale)

    def state(self) -> GripperState:
        q, tau = self._world.gripper_joint_state()
        span = np.maximum(self._upper - self._lower, 1e-9)
        closure = float(np.clip(np.mean((q - self._lower) / span), 0.0, 1.0))
        return GripperState(q, tau, closure)


class BarrettHand(_RangeGripper):
    """Three fingers (proximal + distal link each, spread on fingers 1 and 2).

    The BarrettHand's TorqueSwitch drives the distal link at about a third of the proximal
    angle; `set_fingers` commands the proximal angles and the spread, the distal targets follow.
    """

    DISTAL_RATIO = 1.0 / 3.0
    PROX_CLOSED_RAD = 2.4

    def __init__(
        self, spec: GripperSpec, world: GripperCommands, lower: FloatArray, upper: FloatArray
    ) -> None:
        super().__init__(spec, world, lower, upper)
        names = spec.group.joints
        try:
            self._spread = np.array([names.index(f"hand_f{i}_spread") for i in (1, 2)])
            self._prox = np.array([names.index(f"hand_f{i}_prox") for i in (1, 2, 3)])
            self._dist = np.array([names.index(f"hand_f{i}_dist") for i in (1, 2, 3)])
        except ValueError as e:
            raise ConfigurationError(f"a barrett_hand gripper needs hand_f* joints: {e}") from e
        self._spread_rad = 0.0

    def targets(self, prox_rad: FloatArray, spread_rad: float) -> FloatArray:
        """Joint targets for proximal angles of fingers 1-3 and a spread angle."""
        prox = np.broadcast_to(np.asarray(prox_rad, dtype=float), (3,))
        target = np.zeros(len(self.spec.group.joints))
        target[self._prox] = prox
        target[self._dist] = prox * self.DISTAL_RATIO
        target[self._spread] = spread_rad
        return target

    def set_fingers(
        self, prox_rad: FloatArray, spread_rad: float = 0.0, max_torque_scale: float = 1.0
    ) -> None:
        self._world.command_gripper(self.targets(prox_rad, spread_rad), max_torque_scale)
        self._spread_rad = float(spread_rad)

    def open(self) -> None:
        self.set_fingers(np.zeros(3), self._spread_rad)

    def close(self, max_torque_scale: float = 1.0) -> None:
        self.set_fingers(np.full(3, self.PROX_CLOSED_RAD), self._spread_rad, max_torque_scale)


class ParallelGripper(_RangeGripper):
    """Two fingers on slide (or hinge) joints; closed is the upper end of each joint's range."""

    def open(self) -> None:
        self._world.command_gripper(self._lower.copy(), 1.0)

    def close(self, max_torque_scale: float = 1.0) -> None:
        self._world.command_gripper(self._upper.copy(), max_torque_scale)


def make_gripper(
    spec: GripperSpec, world: GripperCommands, lower: FloatArray, upper: FloatArray
) -> Gripper:
    """The gripper implementation a spec names."""
    if spec.kind == "barrett_hand":
        return BarrettHand(spec, world, lower, upper)
    if spec.kind == "parallel":
        return ParallelGripper(spec, world, lower, upper)
    raise ConfigurationError(
        f"no gripper implementation for kind {spec.kind!r}; known: barrett_hand, parallel"
    )
