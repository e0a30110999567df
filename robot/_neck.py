"""Neck pan/tilt inverse kinematics: aim a head camera's optical axis at a world point."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._errors import LimitError
from ._kinematics import RobotModel
from ._spatial import FloatArray

PAN_JOINT, TILT_JOINT = "neck_pan", "neck_tilt"  # the joints look_at aims with


@dataclass(frozen=True)
class LookAtResult:
    q_neck: FloatArray  # all four neck joints (forward and second tilt kept from the seed)
    success: bool
    off_axis_rad: float  # angle between the optical axis and the ray to the target


def off_axis_error(
    model: RobotModel, q: FloatArray, target_world_m: FloatArray, camera: str
) -> FloatArray:
    """Target direction in the camera frame, as the (x, y) of the unit ray: zero when centred.

    MuJoCo cameras look along their −z axis, so a centred target has ray (0, 0, −1).
    """
    T = model.frame_pose(q, camera)
    d_cam = T[:3, :3].T @ (target_world_m - T[:3, 3])
    n = np.linalg.norm(d_cam)
    if n < 1e-6:
        raise LimitError("look-at target coincides with the camera centre")
    return d_cam[:2] / n


def look_at(
    model: RobotModel,
    q_seed: FloatArray,
    target_world_m: FloatArray,
    camera: str = "tof",
    tol_rad: float = 1e-4,
    max_iterations: int = 50,
) -> LookAtResult:
    """Pan and tilt that centre target_world_m in `camera` (Gauss-Newton, numeric Jacobian)."""
    target = np.asarray(target_world_m, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise LimitError(f"look-at target must be 3 finite coordinates, got {target.tolist()}")
    lo, hi = model.q_lower, model.q_upper
    # Measured joints can sit a hair outside their range (encoder noise): start inside it.
    q = np.clip(np.asarray(q_seed, dtype=float), lo, hi)
    names = model.joint_names
    if model.spec.neck is None:
        raise LimitError(f"robot {model.spec.name!r} has no neck to aim")
    joints = (names.index(PAN_JOINT), names.index(TILT_JOINT))
    eps = 1e-6
    e = off_axis_error(model, q, target, camera)
    for _ in range(max_iterations):
        if np.linalg.norm(e) < tol_rad:
            break
        J = np.empty((2, 2))
        for k, j in enumerate(joints):
            qp = q.copy()
            qp[j] += eps
            J[:, k] = (off_axis_error(model, qp, target, camera) - e) / eps
        step = np.linalg.lstsq(J, -e, rcond=None)[0]
        step = np.clip(step, -0.5, 0.5)
        for k, j in enumerate(joints):
            q[j] = np.clip(q[j] + step[k], lo[j], hi[j])
        e = off_axis_error(model, q, target, camera)
    off = float(np.arcsin(min(float(np.linalg.norm(e)), 1.0)))
    # The ray must point forward (−z), not away: (0, 0, +1) also has zero x and y.
    T = model.frame_pose(q, camera)
    forward = float((T[:3, :3].T @ (target - T[:3, 3]))[2]) < 0
    return LookAtResult(q[model.spec.neck_slice].copy(), bool(forward and off < 1e-3), off)
