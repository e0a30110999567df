"""`SafetyStatus`: the immutable snapshot of the safety layer the World publishes."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._control import ArmLimits
from .._spatial import FloatArray

SafetyState = Literal["clear", "warning", "protective_stop"]
SAFETY_STATES: tuple[str, ...] = ("clear", "warning", "protective_stop")


def _ro(a: FloatArray) -> FloatArray:
    out = np.array(a, dtype=float, copy=True)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class SafetyStatus:
    """What the safety layer decided at its last scan, and why.

    Fields are polygons in the base frame (N×2 [m]); `base_pose` (x, y, yaw) places them in
    the world. `speed_cap_m_s` is None when the drive is not limited (0 in a protective stop).
    `persons_world` are the returns (and camera tracks) not explained by the static map,
    treated as people: the arm's limit keys on the nearest of them. `seq` counts changes of
    state or of the arm's limit: a consumer publishes an event when it moves.
    """

    t_s: float
    state: SafetyState
    speed_cap_m_s: float | None
    arm: ArmLimits
    base_pose: FloatArray
    protective_field: FloatArray
    warning_field: FloatArray
    intrusions_world: FloatArray
    persons_world: FloatArray
    nearest_person_m: float | None
    reasons: tuple[str, ...]
    seq: int
    protective_stops: int
    stopped_since_s: float | None
    field_speed_m_s: float = 0.0
    # The vest camera's tracks the last scan used (N×5: id, x, y [m], vx, vy [m/s], world).
    tracks: FloatArray = field(default_factory=lambda: np.zeros((0, 5)))

    @staticmethod
    def build(**kw: Any) -> SafetyStatus:
        for k, v in list(kw.items()):
            if isinstance(v, np.ndarray):
                kw[k] = _ro(v)
        return SafetyStatus(**kw)

    @property
    def arm_limited(self) -> bool:
        return self.arm.active

    def to_dict(self) -> dict[str, Any]:
        """JSON-able (the `safety` event and the state's `safety` entry)."""
        return {
            "t": self.t_s,
            "state": self.state,
            "speed_cap_m_s": self.speed_cap_m_s,
            "arm": self.arm.to_dict(),
            "base_pose": self.base_pose.tolist(),
            "fields": {
                "protective": np.round(self.protective_field, 3).tolist(),
                "warning": np.round(self.warning_field, 3).tolist(),
            },
            "field_speed_m_s": self.field_speed_m_s,
            "intrusions": np.round(self.intrusions_world, 3).tolist(),
            "persons": np.round(self.persons_world, 3).tolist(),
            "tracks": [
                {
                    "id": int(r[0]),
                    "pos_xy_m": [round(float(r[1]), 3), round(float(r[2]), 3)],
                    "vel_xy_m_s": [round(float(r[3]), 3), round(float(r[4]), 3)],
                }
                for r in self.tracks
            ],
            "nearest_person_m": self.nearest_person_m,
            "reasons": list(self.reasons),
            "seq": self.seq,
            "protective_stops": self.protective_stops,
            "stopped_since_s": self.stopped_since_s,
        }
