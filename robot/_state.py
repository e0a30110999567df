"""The immutable robot state snapshot the World publishes (latest wins) for everyone to read."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._spatial import FloatArray, make_transform, quat_wxyz_to_matrix


def _frozen(a: FloatArray) -> FloatArray:
    out = np.array(a, dtype=float, copy=True)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class RobotState:
    """What the robot believes about itself at sim time t_s (measured, so with encoder errors).

    Joint vectors follow the robot spec's groups (`joint_names` by role: arm, gripper, neck,
    base); a robot without a group has an empty vector there. F/T is in the sensor frame: the
    force and torque the hand exerts on the wrist (zeros without a sensor). Tactile pads hold
    one force per cell [N].
    """

    t_s: float
    q_arm_rad: FloatArray
    dq_arm_rad_s: FloatArray
    tau_arm_Nm: FloatArray
    q_hand_rad: FloatArray
    tau_hand_Nm: FloatArray
    q_neck: FloatArray
    ft_force_N: FloatArray
    ft_torque_Nm: FloatArray
    tactile_N: dict[str, FloatArray]
    ee_pos_m: FloatArray
    ee_quat_wxyz: FloatArray
    arm_mode: str
    estop: bool
    q_arm_des_rad: FloatArray
    q_base: FloatArray = field(default_factory=lambda: _frozen(np.zeros(0)))
    robot: str = ""
    joint_names: dict[str, tuple[str, ...]] = field(default_factory=dict)
    # The gripper's own actuators (APPLE's grip motor and belt drives) by name: force as a
    # fraction of full scale, signed (the motor current sensor); empty for servo-driven hands.
    gripper_currents: dict[str, float] = field(default_factory=dict)
    # The safety layer's status (robot.safety.SafetyStatus.to_dict()); None without one.
    safety: dict[str, Any] | None = None

    @staticmethod
    def build(**kw: Any) -> RobotState:
        """Copy every array and make it read-only so a snapshot can't change after publishing."""
        for k, v in list(kw.items()):
            if isinstance(v, np.ndarray):
                kw[k] = _frozen(v)
            elif k == "tactile_N":
                kw[k] = {p: _frozen(cells) for p, cells in v.items()}
        return RobotState(**kw)

    @property
    def q_rad(self) -> FloatArray:
        """Every measured joint position in the robot's order (arm, gripper, neck, base)."""
        return np.concatenate([self.q_arm_rad, self.q_hand_rad, self.q_neck, self.q_base])

    @property
    def T_world_ee(self) -> FloatArray:
        return make_transform(quat_wxyz_to_matrix(self.ee_quat_wxyz), self.ee_pos_m)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (the REST /api/robot body and the `state` event)."""
        names = self.joint_names
        return {
            "t": self.t_s,
            "robot": self.robot,
            "arm": {
                "names": list(names.get("arm", ())),
                "q": self.q_arm_rad.tolist(),
                "dq": self.dq_arm_rad_s.tolist(),
                "tau": self.tau_arm_Nm.tolist(),
                "q_des": self.q_arm_des_rad.tolist(),
                "mode": self.arm_mode,
            },
            "hand": {
                "names": list(names.get("gripper", ())),
                "q": self.q_hand_rad.tolist(),
                "tau": self.tau_hand_Nm.tolist(),
            },
            "neck": {"names": list(names.get("neck", ())), "q": self.q_neck.tolist()},
            "base": {"names": list(names.get("base", ())), "q": self.q_base.tolist()},
            "ft": {"force": self.ft_force_N.tolist(), "torque": self.ft_torque_Nm.tolist()},
            "tactile": {p: cells.tolist() for p, cells in self.tactile_N.items()},
            "ee": {"pos": self.ee_pos_m.tolist(), "quat_wxyz": self.ee_quat_wxyz.tolist()},
            "estop": self.estop,
            "gripper_currents": dict(self.gripper_currents),
            "safety": self.safety,
        }
