"""Numerical inverse kinematics of the arm: damped least squares with multi-start seeding."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._errors import LimitError
from ._kinematics import RobotModel
from ._spatial import FloatArray, rotation_log


@dataclass(frozen=True)
class IKResult:
    """An arm configuration for a target pose and how well it reaches it."""

    q_arm_rad: FloatArray
    success: bool
    pos_err_m: float
    rot_err_rad: float
    iterations: int


def pose_error(T_current: FloatArray, T_target: FloatArray) -> FloatArray:
    """6-vector [position error [m]; world-frame rotation vector [rad]] from current to target."""
    e = np.empty(6)
    e[:3] = T_target[:3, 3] - T_current[:3, 3]
    e[3:] = rotation_log(T_target[:3, :3] @ T_current[:3, :3].T)
    return e


def solve_ik(
    model: RobotModel,
    T_world_target: FloatArray,
    q_seed: FloatArray,
    frame: str | None = None,
    *,
    pos_tol_m: float = 1e-4,
    rot_tol_rad: float = 1e-3,
    max_iterations: int = 150,
    damping: float = 0.05,
    restarts: int = 8,
    rng: np.random.Generator | None = None,
) -> IKResult:
    """Arm joints reaching T_world_target with `frame`; other joints stay as in q_seed.

    Damped least squares (J^T (J J^T + λ² I)^-1 e) with joint-limit clamping, from the seed
    first and then from random configurations: one seed solves about 80 % of reachable poses,
    a few restarts nearly all. Returns the best attempt with success False when none converged.
    """
    T_target = np.asarray(T_world_target, dtype=float)
    if T_target.shape != (4, 4) or not np.all(np.isfinite(T_target)):
        raise LimitError("IK target must be a finite 4×4 transform")
    q_full = np.asarray(q_seed, dtype=float).copy()
    arm = model.arm_idx
    lo, hi = model.q_lower[arm], model.q_upper[arm]
    rng = rng or np.random.default_rng(0)
    best: IKResult | None = None
    for attempt in range(restarts + 1):
        if attempt > 0:
            q_full[arm] = rng.uniform(lo, hi)
        q_full[arm] = np.clip(q_full[arm], lo, hi)
        result = _dls(
            model, T_target, q_full, frame, pos_tol_m, rot_tol_rad, max_iterations, damping
        )
        if best is None or (
            result.pos_err_m + 0.1 * result.rot_err_rad < best.pos_err_m + 0.1 * best.rot_err_rad
        ):
            best = result
        if result.success:
            return result
    assert best is not None
    return best


def _dls(
    model: RobotModel,
    T_target: FloatArray,
    q_full: FloatArray,
    frame: str | None,
    pos_tol: float,
    rot_tol: float,
    max_iterations: int,
    damping: float,
) -> IKResult:
    arm = model.arm_idx
    lo, hi = model.q_lower[arm], model.q_upper[arm]
    q = q_full.copy()
    e = pose_error(model.frame_pose(q, frame), T_target)
    for it in range(1, max_iterations + 1):
        J = model.frame_jacobian(q, frame)[:, arm]
        # Shrink the step when far away: DLS is a local method and overshoots big errors.
        scale = min(1.0, 0.3 / max(float(np.linalg.norm(e[:3])), 1e-9))
        dq = J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(6), e * scale)
        q[arm] = np.clip(q[arm] + dq, lo, hi)
        e = pose_error(model.frame_pose(q, frame), T_target)
        if np.linalg.norm(e[:3]) < pos_tol and np.linalg.norm(e[3:]) < rot_tol:
            return IKResult(
                q[arm].copy(), True, float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:])), it
            )
    return IKResult(
        q[arm].copy(),
        False,
        float(np.linalg.norm(e[:3])),
        float(np.linalg.norm(e[3:])),
        max_iterations,
    )
