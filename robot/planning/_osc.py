"""Resolved-rate operational-space control (paper eq. 5) and the servo / guarded-move loops on it.

qd = J⁺ xd + λ (I − J⁺ J) ∇H(q), with a damped pseudo-inverse and H a joint-limit utility.
Each controller is a small object whose `step(state)` returns arm joint velocities; a leaf
skill calls it every tick and hands the result to the computed-torque velocity servo (eq. 6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._ik import pose_error
from .._spatial import FloatArray
from .._state import RobotState
from ._chain import ArmChain
from ._errors import PlanningError


def joint_limit_utility(q: FloatArray, lo: FloatArray, hi: FloatArray) -> tuple[float, FloatArray]:
    """H(q) = −½ Σ ((q − mid) / range)², highest mid-range; and its gradient ∇H."""
    mid, rng = (lo + hi) / 2, hi - lo
    z = (np.asarray(q) - mid) / rng
    return -0.5 * float(z @ z), -z / rng


def damped_pinv(J: FloatArray, damping: float) -> FloatArray:
    """J⁺ = Jᵀ (J Jᵀ + δ² I)⁻¹ (well-behaved near singularities)."""
    return J.T @ np.linalg.inv(J @ J.T + damping**2 * np.eye(J.shape[0]))


@dataclass
class ResolvedRate:
    """Eq. 5 for the tool frame: 6-D [linear; angular] world-frame tool velocity → joints."""

    chain: ArmChain
    null_gain: float = 1.0  # λ
    damping: float = 0.02
    v_max_rad_s: float = 1.5

    def joint_velocity(self, q_arm: FloatArray, xd: FloatArray) -> FloatArray:
        q = np.asarray(q_arm, dtype=float)
        xd = np.asarray(xd, dtype=float)
        if (
            q.shape != (self.chain.n,)
            or xd.shape != (6,)
            or not (np.all(np.isfinite(q)) and np.all(np.isfinite(xd)))
        ):
            raise PlanningError(
                "resolved-rate control needs 7 finite joints and a finite 6-D twist"
            )
        _, J = self.chain.ee_jacobian(q)
        J = J[0]
        Jp = damped_pinv(J, self.damping)
        _, gH = joint_limit_utility(q, self.chain.q_lower, self.chain.q_upper)
        qd = Jp @ xd + self.null_gain * (np.eye(J.shape[1]) - Jp @ J) @ gH
        big = np.max(np.abs(qd))
        return qd * (self.v_max_rad_s / big) if big > self.v_max_rad_s else qd


@dataclass
class PoseServo:
    """Position servoing of the tool to a pose: xd = −K (x − x_d), until close (or contact)."""

    rr: ResolvedRate
    T_world_goal: FloatArray
    k_pos_1_s: float = 2.0
    k_rot_1_s: float = 2.0
    v_max_m_s: float = 0.15
    w_max_rad_s: float = 0.6
    pos_tol_m: float = 2e-3
    rot_tol_rad: float = 0.01
    done: bool = False

    def __post_init__(self) -> None:
        T = np.asarray(self.T_world_goal, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise PlanningError("the servo goal must be a finite 4×4 pose")

    def step(self, state: RobotState) -> FloatArray:
        q = np.asarray(state.q_arm_rad, dtype=float)
        T = self.rr.chain.ee_pose(q)[0]
        e = pose_error(T, self.T_world_goal)
        if np.linalg.norm(e[:3]) < self.pos_tol_m and np.linalg.norm(e[3:]) < self.rot_tol_rad:
            self.done = True
            return np.zeros(self.rr.chain.n)
        v = self.k_pos_1_s * e[:3]
        w = self.k_rot_1_s * e[3:]
        v *= min(1.0, self.v_max_m_s / max(float(np.linalg.norm(v)), 1e-12))
        w *= min(1.0, self.w_max_rad_s / max(float(np.linalg.norm(w)), 1e-12))
        return self.rr.joint_velocity(q, np.concatenate([v, w]))


@dataclass
class GuardedMove:
    """Move the tool along a world direction until the F/T force changes by `max_force_N`.

    The orientation is held where it was at the first step. The force baseline is the first
    reading, so the hand's own weight does not count.
    """

    rr: ResolvedRate
    direction: FloatArray
    max_force_N: float
    speed_m_s: float = 0.02
    max_distance_m: float = 0.5
    k_rot_1_s: float = 2.0
    stopped: bool = False
    contact: bool = False
    _f0: FloatArray | None = None
    _T0: FloatArray | None = None
    travelled_m: float = 0.0
    force_change_N: float = 0.0

    def __post_init__(self) -> None:
        d = np.asarray(self.direction, dtype=float)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) < 1e-9:
            raise PlanningError(f"direction must be a finite non-zero 3-vector, got {d.tolist()}")
        self.direction = d / np.linalg.norm(d)
        for name in ("max_force_N", "speed_m_s", "max_distance_m"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise PlanningError(f"{name} must be finite and > 0, got {v}")

    def step(self, state: RobotState) -> FloatArray:
        q = np.asarray(state.q_arm_rad, dtype=float)
        f = np.asarray(state.ft_force_N, dtype=float)
        T = self.rr.chain.ee_pose(q)[0]
        if self._f0 is None:
            self._f0, self._T0 = f.copy(), T.copy()
        assert self._T0 is not None
        self.travelled_m = float((T[:3, 3] - self._T0[:3, 3]) @ self.direction)
        self.force_change_N = float(np.linalg.norm(f - self._f0))
        if self.force_change_N > self.max_force_N:
            self.stopped = self.contact = True
        elif self.travelled_m >= self.max_distance_m:
            self.stopped = True
        if self.stopped:
            return np.zeros(self.rr.chain.n)
        w = self.k_rot_1_s * pose_error(T, self._T0)[3:]
        return self.rr.joint_velocity(q, np.concatenate([self.speed_m_s * self.direction, w]))
