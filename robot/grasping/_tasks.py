"""Tasks of the stack: each gives rows lower <= A qd <= upper over the arm's joint velocities.

A task is a function e(q) with a Jacobian J = de/dq (arm columns) and a target set
lo <= e <= hi (equal for an equality task, one side infinite for a one-sided one). The rows
come from the exponential-decay reference e_dot* = -lambda (e - bound) (APPLE eq. 2 and after):
lambda (lo - e) <= J qd <= lambda (hi - e). When e is inside [lo, hi] the rows admit qd = 0, so
inequality tasks only act at their boundary.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._kinematics import RobotModel
from .._spatial import FloatArray
from ._errors import GraspingError
from ._primitives import cross

# The stack of tasks is written for 7-DOF arms: ARM-S's WAM-like arm and APPLE's iiwa-like one.
N_ARM = 7
RowKind = Literal["equality", "lower", "upper", "double"]


def skew(v: FloatArray) -> FloatArray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class KinematicState:
    """Frame poses and arm Jacobians of one configuration, computed once per control step.

    One `computeJointJacobians` call serves every frame; each frame's 6×7 Jacobian
    [linear; angular] (world-aligned, about the frame origin) is extracted on first use.
    `q` is the robot's full joint vector (RobotModel order); only the arm's columns are
    decision variables.
    """

    def __init__(self, robot: RobotModel, q: FloatArray, data: pin.Data | None = None) -> None:
        q = np.asarray(q, dtype=float)
        if q.shape != (robot.nv,) or not np.all(np.isfinite(q)):
            raise GraspingError(
                f"expected {robot.nv} finite joint positions in the robot's order, got {q.tolist()}"
            )
        self.robot = robot
        self.q = q
        self.q_arm = q[robot.arm_idx]
        m = robot.model
        pin_idx = robot.pin_v_indices
        self._arm_cols = pin_idx[robot.arm_idx]
        q_pin = np.empty(robot.nv)
        q_pin[pin_idx] = q
        # A controller passes its own Data (createData costs ~40 us); a state is then valid
        # until the next state is built on the same Data.
        self._data = m.createData() if data is None else data
        pin.computeJointJacobians(m, self._data, q_pin)
        pin.updateFramePlacements(m, self._data)
        self._jac: dict[int, FloatArray] = {}
        self._pose: dict[int, tuple[FloatArray, FloatArray]] = {}

    def frame_id(self, frame: str) -> int:
        return self.robot.frame_id(frame)

    def pose(self, fid: int) -> tuple[FloatArray, FloatArray]:
        """(R_world_frame, p_world_frame [m])."""
        out = self._pose.get(fid)
        if out is None:
            M = self._data.oMf[fid]
            out = (M.rotation, M.translation)
            self._pose[fid] = out
        return out

    def jacobian(self, fid: int) -> FloatArray:
        """6×7 [linear; angular] arm Jacobian of the frame origin, world-aligned."""
        J = self._jac.get(fid)
        if J is None:
            full = pin.getFrameJacobian(
                self.robot.model, self._data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            )
            J = np.asarray(full)[:, self._arm_cols]
            self._jac[fid] = J
        return J

    def point_jacobians(self, fids: np.ndarray, points_w: FloatArray) -> FloatArray:
        """k×3×7 Jacobians of world points rigidly attached to frames `fids` (one per point)."""
        ufids, inv = np.unique(fids, return_inverse=True)
        J = np.empty((len(ufids), 6, N_ARM))
        o = np.empty((len(ufids), 3))
        for i, fid in enumerate(ufids.tolist()):
            J[i] = self.jacobian(fid)
            o[i] = self.pose(fid)[1]
        J, o = J[inv], o[inv]
        # v_p = v_o + w × (p - o), column by column.
        r = points_w - o
        return J[:, :3] + cross(J[:, 3:].transpose(0, 2, 1), r[:, None, :]).transpose(0, 2, 1)


@dataclass(frozen=True)
class Rows:
    """lower <= A qd <= upper (±inf where a side is free); `name` says which task made them."""

    A: FloatArray
    lower: FloatArray
    upper: FloatArray
    name: str = ""

    @property
    def m(self) -> int:
        return int(self.A.shape[0])

    def kinds(self) -> list[RowKind]:
        out: list[RowKind] = []
        for lo, hi in zip(self.lower, self.upper, strict=True):
            if lo == hi:
                out.append("equality")
            elif np.isinf(lo):
                out.append("upper")
            elif np.isinf(hi):
                out.append("lower")
            else:
                out.append("double")
        return out

    @staticmethod
    def stack(rows: list[Rows], n: int = N_ARM, name: str = "") -> Rows:
        rows = [r for r in rows if r.m]
        if not rows:
            return Rows(np.zeros((0, n)), np.zeros(0), np.zeros(0), name)
        return Rows(
            np.vstack([r.A for r in rows]),
            np.concatenate([r.lower for r in rows]),
            np.concatenate([r.upper for r in rows]),
            name,
        )


class Task(Protocol):
    """mink-style task: an error, its Jacobian and the rows they make for the QP."""

    name: str

    def error(self, kin: KinematicState) -> FloatArray: ...

    def jacobian(self, kin: KinematicState) -> FloatArray: ...

    def rows(self, kin: KinematicState) -> Rows: ...


def decay_rows(
    e: FloatArray, J: FloatArray, lo: FloatArray, hi: FloatArray, gain_1_s: float, name: str
) -> Rows:
    """Rows of e_dot* = -gain (e - bound): gain (lo - e) <= J qd <= gain (hi - e)."""
    return Rows(J, gain_1_s * (lo - e), gain_1_s * (hi - e), name)


def _check_gain(gain_1_s: float, what: str) -> float:
    g = float(gain_1_s)
    if not np.isfinite(g) or g <= 0:
        raise GraspingError(f"{what} gain must be a finite positive rate [1/s], got {gain_1_s!r}")
    return g


class JointLimitTask:
    """Joint position and speed limits as one box on qd per joint (the top, hard level).

    Position: qd moves q toward [q_lo + margin, q_hi - margin] no faster than the decay rate
    (mink's ConfigurationLimit gain / dt form) and never faster than the arm can brake from
    with a_max, v dt + v^2 / (2 a_max) <= d; speed: |qd| <= v_scale v_max. The box always
    contains qd = 0 or lies on the side moving back inside, so it is always feasible.
    `accel_rows` gives |qd - qd_prev| <= a_max dt separately, for a lower level.
    """

    name = "joint_limits"

    def __init__(
        self,
        q_lower: FloatArray,
        q_upper: FloatArray,
        v_max: FloatArray,
        a_max: FloatArray | None = None,
        margin_rad: float = 0.02,
        gain_1_s: float = 10.0,
        v_scale: float = 1.0,
    ) -> None:
        self.q_lower = np.asarray(q_lower, float) + margin_rad
        self.q_upper = np.asarray(q_upper, float) - margin_rad
        if np.any(self.q_lower > self.q_upper):
            raise GraspingError("joint limit margin leaves an empty range")
        self.v_max = np.asarray(v_max, float) * v_scale
        self.a_max = None if a_max is None else np.asarray(a_max, float)
        self.gain_1_s = _check_gain(gain_1_s, "joint limit")
        self.qd_prev = np.zeros(len(self.v_max))
        self.dt_s = 0.02

    def error(self, kin: KinematicState) -> FloatArray:
        return kin.q_arm.copy()

    def jacobian(self, kin: KinematicState) -> FloatArray:
        return np.eye(N_ARM)

    def rows(self, kin: KinematicState) -> Rows:
        q = kin.q_arm
        lo = np.maximum(self.gain_1_s * (self.q_lower - q), -self.v_max)
        hi = np.minimum(self.gain_1_s * (self.q_upper - q), self.v_max)
        # Outside the range the position bound alone could exceed v_max: v_max wins.
        lo = np.minimum(lo, self.v_max)
        hi = np.maximum(hi, -self.v_max)
        if self.a_max is not None:
            # Never faster toward a limit than lets the arm stop before it, counting this
            # step's own travel: v dt + v^2 / (2 a) <= d.
            a, dt = self.a_max, self.dt_s
            v_lo = a * (np.sqrt(dt * dt + 2.0 * np.maximum(q - self.q_lower, 0.0) / a) - dt)
            v_hi = a * (np.sqrt(dt * dt + 2.0 * np.maximum(self.q_upper - q, 0.0) / a) - dt)
            lo, hi = np.maximum(lo, -v_lo), np.minimum(hi, v_hi)
        lo = np.minimum(lo, hi)  # a box, never inverted: this level is always feasible
        return Rows(np.eye(N_ARM), lo, hi, self.name)

    def accel_rows(self) -> Rows:
        """|qd - qd_prev| <= a_max dt: smoothness of the reference (a level of its own, below
        the collision distances: safety before smoothness)."""
        if self.a_max is None:
            return Rows(np.zeros((0, N_ARM)), np.zeros(0), np.zeros(0), "smoothing")
        da = self.a_max * self.dt_s
        return Rows(np.eye(N_ARM), self.qd_prev - da, self.qd_prev + da, "smoothing")


class PostureTask:
    """Pull the arm toward a reference configuration (the regularising lowest level)."""

    name = "posture"

    def __init__(self, q_ref_arm: ArrayLike, gain_1_s: float = 1.0) -> None:
        q = np.asarray(q_ref_arm, float)
        if q.shape != (N_ARM,) or not np.all(np.isfinite(q)):
            raise GraspingError(
                f"posture reference must be {N_ARM} finite angles, got {q.tolist()}"
            )
        self.q_ref = q
        self.gain_1_s = _check_gain(gain_1_s, "posture")

    def error(self, kin: KinematicState) -> FloatArray:
        return kin.q_arm - self.q_ref

    def jacobian(self, kin: KinematicState) -> FloatArray:
        return np.eye(N_ARM)

    def rows(self, kin: KinematicState) -> Rows:
        z = np.zeros(N_ARM)
        return decay_rows(self.error(kin), np.eye(N_ARM), z, z, self.gain_1_s, self.name)


class FramePointTask:
    """Bring a frame's origin to a world point (3 equality rows)."""

    name = "frame_point"

    def __init__(self, target_m: ArrayLike, frame: str = "ee_site", gain_1_s: float = 5.0) -> None:
        t = np.asarray(target_m, float)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise GraspingError(f"target point must be 3 finite coordinates [m], got {t.tolist()}")
        self.target, self.frame = t, frame
        self.gain_1_s = _check_gain(gain_1_s, "point")

    def error(self, kin: KinematicState) -> FloatArray:
        _, p = kin.pose(kin.frame_id(self.frame))
        return p - self.target

    def jacobian(self, kin: KinematicState) -> FloatArray:
        return kin.jacobian(kin.frame_id(self.frame))[:3]

    def rows(self, kin: KinematicState) -> Rows:
        z = np.zeros(3)
        return decay_rows(self.error(kin), self.jacobian(kin), z, z, self.gain_1_s, self.name)


class FramePoseTask:
    """Bring a frame to a world pose (6 equality rows: position, then orientation).

    The orientation error is the axial vector of the skew part of R R*^T (zero at the target,
    equal to the rotation vector to first order); its exact Jacobian is
    1/2 (tr(M) I - M) J_w with M = R R*^T (from [w]M + M^T[w] = [(tr(M) I - M) w]x).
    """

    name = "frame_pose"

    def __init__(
        self, T_world_target: FloatArray, frame: str = "ee_site", gain_1_s: float = 5.0
    ) -> None:
        T = np.asarray(T_world_target, float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise GraspingError("target pose must be a finite 4×4 transform")
        self.T, self.frame = T, frame
        self.gain_1_s = _check_gain(gain_1_s, "pose")

    def error(self, kin: KinematicState) -> FloatArray:
        R, p = kin.pose(kin.frame_id(self.frame))
        M = R @ self.T[:3, :3].T
        w = 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
        return np.concatenate([p - self.T[:3, 3], w])

    def jacobian(self, kin: KinematicState) -> FloatArray:
        fid = kin.frame_id(self.frame)
        R, _ = kin.pose(fid)
        J = kin.jacobian(fid)
        M = R @ self.T[:3, :3].T
        Jr = 0.5 * (np.trace(M) * np.eye(3) - M) @ J[3:]
        return np.vstack([J[:3], Jr])

    def rows(self, kin: KinematicState) -> Rows:
        z = np.zeros(6)
        return decay_rows(self.error(kin), self.jacobian(kin), z, z, self.gain_1_s, self.name)
