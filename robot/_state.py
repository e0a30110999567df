"""The immutable robot state snapshot the World publishes (latest wins) for everyone to read."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._assets import ARM_JOINTS, HAND_JOINTS, NECK_JOINTS, TACTILE_PADS
from ._spatial import FloatArray, make_transform, quat_wxyz_to_matrix


def _frozen(a: FloatArray) -> FloatArray:
    out = np.array(a, dtype=float, copy=True)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class RobotState:
    """What the robot believes about itself at sim time t_s (measured, so with encoder errors).

    Joint vectors follow ARM_JOINTS / HAND_JOINTS / NECK_JOINTS. F/T is in the sensor frame:
    the force and torque the hand exerts on the wrist. Tactile pads are 24 cells each [N].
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
    q_arm_des_rad: FloatArray = field(default_factory=lambda: _frozen(np.zeros(len(ARM_JOINTS))))

    @staticmethod
    def build(**kw: Any) -> RobotState:
        """Copy every array and make it read-only so a snapshot can't change after publishing."""
        for k, v in list(kw.items()):
            if isinstance(v, np.ndarray):
                kw[k] = _frozen(v)
            elif k == "tactile_N":
                kw[k] = {p: _frozen(v[p]) for p in TACTILE_PADS}
        return RobotState(**kw)

    @property
    def T_world_ee(self) -> FloatArray:
        return make_transform(quat_wxyz_to_matrix(self.ee_quat_wxyz), self.ee_pos_m)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (the REST /api/robot body and the `state` event)."""
        return {
            "t": self.t_s,
            "arm": {
                "names": list(ARM_JOINTS),
                "q": self.q_arm_rad.tolist(),
                "dq": self.dq_arm_rad_s.tolist(),
                "tau": self.tau_arm_Nm.tolist(),
                "q_des": self.q_arm_des_rad.tolist(),
                "mode": self.arm_mode,
            },
            "hand": {
                "names": list(HAND_JOINTS),
                "q": self.q_hand_rad.tolist(),
                "tau": self.tau_hand_Nm.tolist(),
            },
            "neck": {"names": list(NECK_JOINTS), "q": self.q_neck.tolist()},
            "ft": {"force": self.ft_force_N.tolist(), "torque": self.ft_torque_Nm.tolist()},
            "tactile": {p: self.tactile_N[p].tolist() for p in TACTILE_PADS},
            "ee": {"pos": self.ee_pos_m.tolist(), "quat_wxyz": self.ee_quat_wxyz.tolist()},
            "estop": self.estop,
        }
