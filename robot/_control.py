"""Low-level control: computed torque (paper eq. 6), joint impedance, hand and neck servos.

One `RobotController.compute()` call per control period turns the latest measured joint state
into actuator torques for the whole robot. Limits are enforced last, in `limit_torques`, so no
mode or caller can exceed them.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from ._assets import ARM_JOINTS, HAND_JOINTS, NECK_JOINTS, ROBOT_JOINTS
from ._errors import LimitError
from ._kinematics import RobotModel
from ._spatial import FloatArray
from ._trajectory import JointTrajectory

N_ARM, N_HAND, N_NECK = len(ARM_JOINTS), len(HAND_JOINTS), len(NECK_JOINTS)
ARM = slice(0, N_ARM)
HAND = slice(N_ARM, N_ARM + N_HAND)
NECK = slice(N_ARM + N_HAND, N_ARM + N_HAND + N_NECK)
# Within the hand block: spread joints, proximal joints, distal joints (finger order 1, 2, 3).
_HAND_SPREAD = np.array([HAND_JOINTS.index(j) for j in ("hand_f1_spread", "hand_f2_spread")])
_HAND_PROX = np.array([HAND_JOINTS.index(f"hand_f{i}_prox") for i in (1, 2, 3)])
_HAND_DIST = np.array([HAND_JOINTS.index(f"hand_f{i}_dist") for i in (1, 2, 3)])
# The BarrettHand's TorqueSwitch drives the distal link at about a third of the proximal angle.
DISTAL_RATIO = 1.0 / 3.0


class ArmMode(Enum):
    HOLD = "hold"  # stiff computed-torque hold of q_hold
    IMPEDANCE = "impedance"  # compliant joint spring about q_hold
    TRACK = "track"  # computed-torque tracking of a JointTrajectory
    VELOCITY = "velocity"  # computed-torque tracking of an integrated velocity command
    BRAKE = "brake"  # e-stop: decelerate to rest, then hold where it stopped


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits in ROBOT_JOINTS order: position [rad|m], speed [/s], effort [N·m|N]."""

    q_lower: FloatArray
    q_upper: FloatArray
    v_max: FloatArray
    a_max: FloatArray
    tau_max: FloatArray

    def check_positions(self, names: tuple[str, ...], q: FloatArray) -> None:
        """LimitError naming each joint target outside its range."""
        idx = [ROBOT_JOINTS.index(n) for n in names]
        lo, hi = self.q_lower[idx], self.q_upper[idx]
        q = np.asarray(q, dtype=float)
        if q.shape != (len(names),) or not np.all(np.isfinite(q)):
            raise LimitError(f"expected {len(names)} finite joint values, got {q.tolist()}")
        bad = [
            f"{n}={v:.4f} not in [{a:.4f}, {b:.4f}]"
            for n, v, a, b in zip(names, q, lo, hi, strict=True)
            if not a <= v <= b
        ]
        if bad:
            raise LimitError("joint target outside limits: " + "; ".join(bad))


@dataclass
class Gains:
    """Servo gains; arm/neck gains are accelerations per error (computed torque)."""

    arm_omega_rad_s: float = 40.0
    arm_zeta: float = 1.0
    neck_omega_rad_s: float = 25.0
    hand_kp_Nm_rad: float = 6.0
    hand_kd_Nms_rad: float = 0.15
    brake_rate_1_s: float = 150.0  # e-stop deceleration gain a = -rate * v (τ ≈ 7 ms)
    brake_stopped_rad_s: float = 0.01  # below this joint speed the brake latches a hold
    # VELOCITY mode ramps each new velocity command in over a fraction of the interval between
    # commands (1.0: a first-order hold, which lags the command by half an interval more than
    # a step; 0.65 measured the best trade of lag against acceleration on bench/hqp.py).
    # velocity_ramp_s is the interval assumed for the first command; no ramp is longer than
    # velocity_ramp_max_s.
    velocity_ramp_frac: float = 0.65
    velocity_ramp_s: float = 0.02
    velocity_ramp_max_s: float = 0.05
    # ... and the ramp's feedforward is cut so that arm torques stay within this fraction of
    # the limits (a command stepping faster than the arm can follow is then reached later).
    velocity_tau_frac: float = 0.9


def limit_torques(
    tau: FloatArray,
    v: FloatArray,
    bias: FloatArray | None,
    lim: JointLimits,
    kv_brake: float = 20.0,
) -> FloatArray:
    """Clamp torques to the actuators' effort limits and refuse to accelerate past speed limits.

    A joint already over its speed limit gets at most the torque that decelerates it
    (bias minus a damping term), whatever was asked. `bias` may be None when no joint is
    over its limit (the caller skips computing it on the common path).
    """
    over = np.abs(v) > lim.v_max
    if np.any(over) and bias is not None:
        brake = bias - kv_brake * (v - np.clip(v, -lim.v_max, lim.v_max))
        tau = np.where(over & (v > 0), np.minimum(tau, brake), tau)
        tau = np.where(over & (v < 0), np.maximum(tau, brake), tau)
    return np.clip(tau, -lim.tau_max, lim.tau_max)


class RobotController:
    """Turns commands (hold, track, velocity, brake, hand, neck) into joint torques."""

    def __init__(
        self,
        model: RobotModel,
        limits: JointLimits,
        damping: FloatArray,
        gains: Gains | None = None,
    ) -> None:
        self.model = model
        self.limits = limits
        self.gains = gains or Gains()
        self._damping = np.asarray(damping, dtype=float)
        n = len(ROBOT_JOINTS)
        self._a_cmd = np.zeros(n)
        self.mode = ArmMode.HOLD
        self.q_hold = np.zeros(N_ARM)
        self._impedance_k = np.zeros(N_ARM)
        self._impedance_d = np.zeros(N_ARM)
        self._traj: JointTrajectory | None = None
        self._traj_t0 = 0.0
        self._qd_cmd = np.zeros(N_ARM)  # the latest velocity command (clipped to v_max)
        # The arm's reference velocity, every mode (TRACK: the trajectory's; at rest: 0), and in
        # VELOCITY mode its ramp toward _qd_cmd: the acceleration applied over the last period,
        # when the ramp ends, when it began.
        self._qd_ref = np.zeros(N_ARM)
        self._ref_a = np.zeros(N_ARM)
        self._ramp_end_t = 0.0
        self._ramp_t0: float | None = None
        self._ramp_pending = False
        self._stiffness_scale: FloatArray | None = None  # VELOCITY-mode compliance (7×7)
        self._last_t = 0.0
        self.hand_target = np.zeros(N_HAND)
        self.hand_tau_max = limits.tau_max[HAND].copy()
        self.neck_target = np.zeros(N_NECK)
        self.q_des = np.zeros(N_ARM)  # the arm's current reference, for tracking-error telemetry
        self._brake_q: FloatArray | None = None

    # -- arm commands ---------------------------------------------------------------------
    def hold_arm(
        self,
        q_arm: FloatArray,
        stiffness_Nm_rad: FloatArray | None = None,
        damping_Nms_rad: FloatArray | None = None,
    ) -> None:
        """Hold q_arm stiffly (computed torque) or, with a stiffness, as a joint spring."""
        self.limits.check_positions(ARM_JOINTS, q_arm)
        self.q_hold = np.asarray(q_arm, dtype=float).copy()
        self._traj = None
        if stiffness_Nm_rad is None:
            self.mode = ArmMode.HOLD
            return
        k = np.broadcast_to(np.asarray(stiffness_Nm_rad, dtype=float), (N_ARM,)).copy()
        if np.any(k < 0) or not np.all(np.isfinite(k)):
            raise LimitError(f"stiffness must be finite and >= 0, got {k.tolist()}")
        d = (
            2.0 * np.sqrt(k) * 0.5
            if damping_Nms_rad is None
            else np.broadcast_to(np.asarray(damping_Nms_rad, dtype=float), (N_ARM,)).copy()
        )
        self._impedance_k, self._impedance_d = k, d
        self.mode = ArmMode.IMPEDANCE

    def track(self, trajectory: JointTrajectory, t_now_s: float) -> None:
        """Follow a joint trajectory starting now; holds its last point afterwards."""
        if trajectory.n_joints != N_ARM:
            raise LimitError(f"arm trajectory must have {N_ARM} joints, got {trajectory.n_joints}")
        for wp in trajectory.waypoints:
            self.limits.check_positions(ARM_JOINTS, wp)
        self._traj, self._traj_t0 = trajectory, t_now_s
        self.mode = ArmMode.TRACK

    def trajectory_done(self, t_now_s: float) -> bool:
        return self._traj is None or t_now_s - self._traj_t0 >= self._traj.duration_s

    def set_arm_velocity(
        self,
        qd_arm: FloatArray,
        q_now: FloatArray | None = None,
        stiffness_scale: FloatArray | None = None,
    ) -> None:
        """Servo the arm to a joint velocity [rad/s] (resolved-rate control feeds this).

        The reference velocity does not jump to `qd_arm` (the servo's damping would turn the
        step into a torque spike): from the next control period it ramps there linearly over
        `Gains.velocity_ramp_frac` of the interval between the caller's commands (measured; the
        first one after entering this mode assumes `Gains.velocity_ramp_s`), the reference
        position is the ramp's integral, and the ramp's acceleration is fed forward through the
        inverse dynamics. Where that acceleration would take an arm torque past
        `Gains.velocity_tau_frac` of its limit it is cut, and the reference gets there later.

        `stiffness_scale` (optional, 7×7 symmetric with eigenvalues in [0, 1]) scales the
        tracking feedback: I - (1 - s) P softens the joint direction P projects on, which is how
        a low Cartesian wrist impedance along one direction is obtained. None keeps it stiff.
        """
        qd = np.asarray(qd_arm, dtype=float)
        if qd.shape != (N_ARM,) or not np.all(np.isfinite(qd)):
            raise LimitError(f"expected {N_ARM} finite joint velocities, got {qd.tolist()}")
        if stiffness_scale is not None:
            S = np.asarray(stiffness_scale, dtype=float)
            if S.shape != (N_ARM, N_ARM) or not np.all(np.isfinite(S)):
                raise LimitError(f"stiffness_scale must be a finite {N_ARM}×{N_ARM} matrix")
            ev = np.linalg.eigvalsh(0.5 * (S + S.T))
            if ev.min() < -1e-9 or ev.max() > 1.0 + 1e-9:
                raise LimitError(
                    "stiffness_scale eigenvalues must lie in [0, 1], "
                    f"got [{ev.min():.3g}, {ev.max():.3g}]"
                )
            self._stiffness_scale = 0.5 * (S + S.T)
        else:
            self._stiffness_scale = None
        if self.mode is not ArmMode.VELOCITY:
            # Start from here and from the previous mode's reference velocity (_qd_ref).
            self.q_des = (self.q_hold if q_now is None else np.asarray(q_now)).copy()
            self._ref_a = np.zeros(N_ARM)
            self._ramp_t0 = None
        v_lim = self.limits.v_max[ARM]
        self._qd_cmd = np.clip(qd, -v_lim, v_lim)
        self._ramp_pending = True
        self.mode = ArmMode.VELOCITY

    def brake(self) -> None:
        """E-stop: decelerate every joint to rest, then hold where it stopped."""
        self.mode = ArmMode.BRAKE
        self._brake_q = None
        self._traj = None

    # -- hand and neck ----------------------------------------------------------------------
    def set_hand(
        self, prox_rad: FloatArray, spread_rad: float, max_torque_scale: float = 1.0
    ) -> None:
        """Proximal angles of fingers 1-3, the spread angle, and a grip-torque scale in (0, 1]."""
        prox = np.asarray(prox_rad, dtype=float)
        target = np.zeros(N_HAND)
        target[_HAND_PROX] = prox
        target[_HAND_DIST] = prox * DISTAL_RATIO
        target[_HAND_SPREAD] = spread_rad
        self.limits.check_positions(HAND_JOINTS, target)
        if not 0.0 < max_torque_scale <= 1.0:
            raise LimitError(f"max_torque_scale must be in (0, 1], got {max_torque_scale}")
        self.hand_target = target
        self.hand_tau_max = self.limits.tau_max[HAND] * max_torque_scale

    def set_neck(self, q_neck: FloatArray) -> None:
        self.limits.check_positions(NECK_JOINTS, q_neck)
        self.neck_target = np.asarray(q_neck, dtype=float).copy()

    # -- the control law ----------------------------------------------------------------------
    def _advance_velocity_reference(self, t_s: float, dt: float) -> tuple[FloatArray, FloatArray]:
        """Integrate the VELOCITY-mode reference to t_s; its acceleration for the next period.

        The reference moved with the acceleration actually applied over the last period
        (`_ref_a`, possibly cut by the torque budget in `compute`); it now aims to reach the
        command by the end of its ramp, or within one period once the ramp is over. Returns the
        reference velocity to servo to and the acceleration to feed forward (both zero for a
        joint whose reference sits at a limit).
        """
        g = self.gains
        q_des = self.q_des + self._qd_ref * dt + 0.5 * self._ref_a * dt * dt
        qd_ref = self._qd_ref + self._ref_a * dt
        if self._ramp_pending:
            # A new command: ramp to it over a fraction of the interval since the last one.
            period = g.velocity_ramp_s if self._ramp_t0 is None else t_s - self._ramp_t0
            period = g.velocity_ramp_frac * period
            self._ramp_end_t = t_s + min(max(period, dt), g.velocity_ramp_max_s)
            self._ramp_t0 = t_s
            self._ramp_pending = False
        h = dt if dt > 0 else 1e-3  # the next period is about as long as this one
        a_ref = (self._qd_cmd - qd_ref) / max(self._ramp_end_t - t_s, h)
        lo, hi = self.limits.q_lower[ARM], self.limits.q_upper[ARM]
        self.q_des = np.clip(q_des, lo, hi)
        self._qd_ref = qd_ref
        at_limit = ((self.q_des <= lo) & (qd_ref < 0)) | ((self.q_des >= hi) & (qd_ref > 0))
        if np.any(at_limit):
            qd_ref = np.where(at_limit, 0.0, qd_ref)
            a_ref = np.where(at_limit, 0.0, a_ref)
        return qd_ref, a_ref

    def _torque_budget_scale(self, tau: FloatArray, tau_fb: FloatArray) -> float:
        """Largest s in [0, 1] keeping tau_fb + s (tau - tau_fb) within the arm's torque budget
        (a joint the feedback alone already takes past it may not be pushed further)."""
        d = (tau - tau_fb)[ARM]
        fb = tau_fb[ARM]
        budget = np.maximum(self.gains.velocity_tau_frac * self.limits.tau_max[ARM], np.abs(fb))
        moving = np.abs(d) > 1e-12
        if not np.any(moving):
            return 1.0
        s_j = (budget[moving] - np.sign(d[moving]) * fb[moving]) / np.abs(d[moving])
        return float(np.clip(s_j.min(), 0.0, 1.0))

    def compute(self, t_s: float, q: FloatArray, v: FloatArray) -> FloatArray:
        """Torques for all robot joints from the measured state (ROBOT_JOINTS order)."""
        dt = max(t_s - self._last_t, 0.0)
        self._last_t = t_s
        g = self.gains
        a = self._a_cmd
        a[:] = 0.0
        q_arm, v_arm = q[ARM], v[ARM]
        kp, kd = g.arm_omega_rad_s**2, 2.0 * g.arm_zeta * g.arm_omega_rad_s
        tau_extra = np.zeros_like(q)
        a_ff: FloatArray | None = None
        if self.mode is ArmMode.TRACK and self._traj is not None:
            s = self._traj.sample(t_s - self._traj_t0)
            self.q_des = s.q
            self._qd_ref = s.qd
            a[ARM] = s.qdd + kp * (s.q - q_arm) + kd * (s.qd - v_arm)
            if t_s - self._traj_t0 >= self._traj.duration_s:
                self.q_hold = s.q.copy()
        elif self.mode is ArmMode.VELOCITY:
            qd_ref, a_ff = self._advance_velocity_reference(t_s, dt)
            fb = kp * (self.q_des - q_arm) + kd * (qd_ref - v_arm)
            S = self._stiffness_scale
            # The feedforward is the reference's own acceleration: not scaled by the compliance
            # (it adds no stiffness), so a soft direction still follows the reference in free space.
            a[ARM] = (fb if S is None else S @ fb) + a_ff
            self.q_hold = self.q_des.copy()
        elif self.mode is ArmMode.BRAKE:
            # Decelerate first; once at rest, hold that pose stiffly so it can't sag.
            if self._brake_q is None and np.abs(v_arm).max() < g.brake_stopped_rad_s:
                self._brake_q = q_arm.copy()
            if self._brake_q is None:
                a[ARM] = -g.brake_rate_1_s * v_arm
                self.q_hold = q_arm.copy()
            else:
                a[ARM] = kp * (self._brake_q - q_arm) - kd * v_arm
                self.q_hold = self._brake_q.copy()
            a[NECK] = -g.brake_rate_1_s * v[NECK]
            self.q_des = self.q_hold
        elif self.mode is ArmMode.IMPEDANCE:
            tau_extra[ARM] = self._impedance_k * (self.q_hold - q_arm) - self._impedance_d * v_arm
            self.q_des = self.q_hold
        else:  # HOLD
            a[ARM] = kp * (self.q_hold - q_arm) - kd * v_arm
            self.q_des = self.q_hold
        if self.mode is not ArmMode.BRAKE:
            kpn, kdn = g.neck_omega_rad_s**2, 2.0 * g.neck_omega_rad_s
            a[NECK] = kpn * (self.neck_target - q[NECK]) - kdn * v[NECK]
        if a_ff is None and not (self.mode is ArmMode.TRACK and self._traj is not None):
            self._qd_ref = np.zeros(N_ARM)  # at rest: a later VELOCITY command ramps from 0
        # Computed torque (eq. 6): one RNEA gives M a + C v + g for the whole robot.
        tau = self.model.rnea(q, v, a) + self._damping * v + tau_extra
        if a_ff is not None:
            lim = g.velocity_tau_frac * self.limits.tau_max[ARM]
            scale = 1.0
            if np.any(np.abs(tau[ARM]) > lim) and np.any(a_ff):
                a[ARM] -= a_ff
                tau_fb = self.model.rnea(q, v, a) + self._damping * v + tau_extra
                scale = self._torque_budget_scale(tau, tau_fb)
                tau = tau_fb + scale * (tau - tau_fb)
            self._ref_a = scale * a_ff  # what the reference integrates over the next period
        # The hand is a torque-limited PD servo: the torque limit is the grip force.
        tau_hand = g.hand_kp_Nm_rad * (self.hand_target - q[HAND]) - g.hand_kd_Nms_rad * v[HAND]
        tau[HAND] += np.clip(tau_hand, -self.hand_tau_max, self.hand_tau_max)
        over = np.abs(v) > self.limits.v_max
        bias = self.model.bias(q, v) if np.any(over) else None
        return limit_torques(tau, v, bias, self.limits)
