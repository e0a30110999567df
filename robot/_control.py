"""Low-level control: computed torque (paper eq. 6), joint impedance, hand and neck servos.

One `RobotController.compute()` call per control period turns the latest measured joint state
into actuator torques for the whole robot. Limits are enforced last, in `limit_torques`, so no
mode or caller can exceed them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import Enum

import numpy as np

from ._errors import LimitError
from ._kinematics import RobotModel
from ._spatial import FloatArray
from ._trajectory import JointTrajectory


class ArmMode(Enum):
    HOLD = "hold"  # stiff computed-torque hold of q_hold
    IMPEDANCE = "impedance"  # compliant joint spring about q_hold
    TRACK = "track"  # computed-torque tracking of a JointTrajectory
    VELOCITY = "velocity"  # computed-torque tracking of an integrated velocity command
    BRAKE = "brake"  # e-stop: decelerate to rest, then hold where it stopped


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits in the robot's joint order (`names`): position [rad|m], speed [/s],
    acceleration [/s²], effort [N·m|N]."""

    names: tuple[str, ...]
    q_lower: FloatArray
    q_upper: FloatArray
    v_max: FloatArray
    a_max: FloatArray
    tau_max: FloatArray

    def check_positions(self, names: tuple[str, ...], q: FloatArray) -> None:
        """LimitError naming each joint target outside its range."""
        idx = [self.names.index(n) for n in names]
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


@dataclass(frozen=True)
class ArmLimits:
    """Limits a safety function imposes on the arm in the controller's lowest layer (a person
    near the robot): joint speed limits scaled by `joint_speed_scale` (trajectories are slowed
    in time, velocity commands scaled, and the torque clamp refuses speeds beyond the scaled
    limits), the tool's speed capped at `tcp_speed_max_m_s`, and the effort beyond gravity and
    velocity terms capped so the tool pushes with at most `tcp_force_max_N`. None: no limit."""

    joint_speed_scale: float = 1.0
    tcp_speed_max_m_s: float | None = None
    tcp_force_max_N: float | None = None

    @property
    def active(self) -> bool:
        return (
            self.joint_speed_scale < 1.0
            or self.tcp_speed_max_m_s is not None
            or self.tcp_force_max_N is not None
        )

    def to_dict(self) -> dict[str, float | bool | None]:
        return {
            "limited": self.active,
            "joint_speed_scale": self.joint_speed_scale,
            "tcp_speed_max_m_s": self.tcp_speed_max_m_s,
            "tcp_force_max_N": self.tcp_force_max_N,
        }


NO_ARM_LIMITS = ArmLimits()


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
        spec = model.spec
        self._arm, self._hand, self._neck, self._base = (
            spec.arm_slice,
            spec.gripper_slice,
            spec.neck_slice,
            spec.base_slice,
        )
        self._n_arm = len(spec.arm)
        self._arm_names = spec.arm.joints
        self._hand_names = spec.gripper.group.joints if spec.gripper is not None else ()
        self._neck_names = spec.neck.joints if spec.neck is not None else ()
        n = model.nv
        self._a_cmd = np.zeros(n)
        self.mode = ArmMode.HOLD
        self.q_hold = np.zeros(self._n_arm)
        self._impedance_k = np.zeros(self._n_arm)
        self._impedance_d = np.zeros(self._n_arm)
        self._traj: JointTrajectory | None = None
        self._traj_t0 = 0.0
        self._qd_cmd = np.zeros(self._n_arm)  # the latest velocity command (clipped to v_max)
        # The arm's reference velocity, every mode (TRACK: the trajectory's; at rest: 0), and in
        # VELOCITY mode its ramp toward _qd_cmd: the acceleration applied over the last period,
        # when the ramp ends, when it began.
        self._qd_ref = np.zeros(self._n_arm)
        self._ref_a = np.zeros(self._n_arm)
        self._ramp_end_t = 0.0
        self._ramp_t0: float | None = None
        self._ramp_pending = False
        self._stiffness_scale: FloatArray | None = None  # VELOCITY-mode compliance (7×7)
        self._last_t = 0.0
        self.hand_target = np.zeros(len(self._hand_names))
        self.hand_tau_max = limits.tau_max[self._hand].copy()
        self.neck_target = np.zeros(len(self._neck_names))
        # A planar base holds its pose like the neck until a navigation layer drives it; a free
        # base is not actuated (it is only the model's floating frame).
        planar = spec.base is not None and spec.base.kind == "planar"
        self.base_target = np.zeros(len(spec.base.group) if planar and spec.base else 0)
        # The target's velocity, fed forward (a drive moving the target; zero when it holds).
        self.base_velocity = np.zeros_like(self.base_target)
        self.q_des = np.zeros(
            self._n_arm
        )  # the arm's current reference, for tracking-error telemetry
        self._brake_q: FloatArray | None = None
        # Set by the World each period from its safety layer (a person near): applied in
        # compute, below every mode, so no command can exceed them.
        self.arm_limits: ArmLimits = NO_ARM_LIMITS
        self._cmd_scale = 1.0  # VELOCITY: the command's scale under those limits

    # -- arm commands ---------------------------------------------------------------------
    def hold_arm(
        self,
        q_arm: FloatArray,
        stiffness_Nm_rad: FloatArray | None = None,
        damping_Nms_rad: FloatArray | None = None,
    ) -> None:
        """Hold q_arm stiffly (computed torque) or, with a stiffness, as a joint spring."""
        self.limits.check_positions(self._arm_names, q_arm)
        self.q_hold = np.asarray(q_arm, dtype=float).copy()
        self._traj = None
        if stiffness_Nm_rad is None:
            self.mode = ArmMode.HOLD
            return
        k = np.broadcast_to(np.asarray(stiffness_Nm_rad, dtype=float), (self._n_arm,)).copy()
        if np.any(k < 0) or not np.all(np.isfinite(k)):
            raise LimitError(f"stiffness must be finite and >= 0, got {k.tolist()}")
        d = (
            2.0 * np.sqrt(k) * 0.5
            if damping_Nms_rad is None
            else np.broadcast_to(np.asarray(damping_Nms_rad, dtype=float), (self._n_arm,)).copy()
        )
        self._impedance_k, self._impedance_d = k, d
        self.mode = ArmMode.IMPEDANCE

    def track(self, trajectory: JointTrajectory, t_now_s: float) -> None:
        """Follow a joint trajectory starting now; holds its last point afterwards."""
        if trajectory.n_joints != self._n_arm:
            raise LimitError(
                f"arm trajectory must have {self._n_arm} joints, got {trajectory.n_joints}"
            )
        for wp in trajectory.waypoints:
            self.limits.check_positions(self._arm_names, wp)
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
        if qd.shape != (self._n_arm,) or not np.all(np.isfinite(qd)):
            raise LimitError(f"expected {self._n_arm} finite joint velocities, got {qd.tolist()}")
        if stiffness_scale is not None:
            S = np.asarray(stiffness_scale, dtype=float)
            if S.shape != (self._n_arm, self._n_arm) or not np.all(np.isfinite(S)):
                raise LimitError(
                    f"stiffness_scale must be a finite {self._n_arm}×{self._n_arm} matrix"
                )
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
            self._ref_a = np.zeros(self._n_arm)
            self._ramp_t0 = None
        v_lim = self.limits.v_max[self._arm]
        self._qd_cmd = np.clip(qd, -v_lim, v_lim)
        self._ramp_pending = True
        self.mode = ArmMode.VELOCITY

    def brake(self) -> None:
        """E-stop: decelerate every joint to rest, then hold where it stopped."""
        self.mode = ArmMode.BRAKE
        self._brake_q = None
        self._traj = None

    # -- hand and neck ----------------------------------------------------------------------
    def set_gripper(self, target: FloatArray, max_torque_scale: float = 1.0) -> None:
        """Joint targets of the gripper (a `Gripper` maps its commands to these) and a
        grip-torque scale in (0, 1]: the servo's torque limit is the grip force."""
        target = np.asarray(target, dtype=float)
        self.limits.check_positions(self._hand_names, target)
        if not 0.0 < max_torque_scale <= 1.0:
            raise LimitError(f"max_torque_scale must be in (0, 1], got {max_torque_scale}")
        self.hand_target = target.copy()
        self.hand_tau_max = self.limits.tau_max[self._hand] * max_torque_scale

    def set_base(self, q_base: FloatArray) -> None:
        """Pose [m, m, rad] a planar base servos to."""
        if not self.base_target.size:
            raise LimitError("this robot has no actuated planar base")
        self.limits.check_positions(self.model.spec.base.group.joints, q_base)  # type: ignore[union-attr]
        self.base_target = np.asarray(q_base, dtype=float).copy()
        self.base_velocity = np.zeros_like(self.base_target)

    def set_neck(self, q_neck: FloatArray) -> None:
        self.limits.check_positions(self._neck_names, q_neck)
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
        a_ref = (self._cmd_scale * self._qd_cmd - qd_ref) / max(self._ramp_end_t - t_s, h)
        lo, hi = self.limits.q_lower[self._arm], self.limits.q_upper[self._arm]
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
        d = (tau - tau_fb)[self._arm]
        fb = tau_fb[self._arm]
        budget = np.maximum(
            self.gains.velocity_tau_frac * self.limits.tau_max[self._arm], np.abs(fb)
        )
        moving = np.abs(d) > 1e-12
        if not np.any(moving):
            return 1.0
        s_j = (budget[moving] - np.sign(d[moving]) * fb[moving]) / np.abs(d[moving])
        return float(np.clip(s_j.min(), 0.0, 1.0))

    def compute(self, t_s: float, q: FloatArray, v: FloatArray) -> FloatArray:
        """Torques for all robot joints from the measured state (the spec's joint order)."""
        dt = max(t_s - self._last_t, 0.0)
        self._last_t = t_s
        g = self.gains
        a = self._a_cmd
        a[:] = 0.0
        q_arm, v_arm = q[self._arm], v[self._arm]
        kp, kd = g.arm_omega_rad_s**2, 2.0 * g.arm_zeta * g.arm_omega_rad_s
        tau_extra = np.zeros_like(q)
        a_ff: FloatArray | None = None
        arm_lim = self.arm_limits
        # The tool Jacobian, once per period while limited (speed and force limits share it).
        J_tool = self.model.frame_jacobian(q)[:, self._arm] if arm_lim.active else None
        k_time = self._speed_scale(t_s, dt, J_tool) if J_tool is not None else 1.0
        if self.mode is ArmMode.TRACK and self._traj is not None:
            # Under a speed limit the trajectory's clock runs at k_time (see _speed_scale):
            # the same path, its velocities times k, its accelerations times k².
            s = self._traj.sample(t_s - self._traj_t0)
            self.q_des = s.q
            qd_s, qdd_s = s.qd * k_time, s.qdd * (k_time * k_time)
            self._qd_ref = qd_s
            a_ff = qdd_s  # the reference's own acceleration: not feedback
            a[self._arm] = qdd_s + kp * (s.q - q_arm) + kd * (qd_s - v_arm)
            if t_s - self._traj_t0 >= self._traj.duration_s:
                self.q_hold = s.q.copy()
        elif self.mode is ArmMode.VELOCITY:
            qd_ref, a_ff = self._advance_velocity_reference(t_s, dt)
            fb = kp * (self.q_des - q_arm) + kd * (qd_ref - v_arm)
            S = self._stiffness_scale
            # The feedforward is the reference's own acceleration: not scaled by the compliance
            # (it adds no stiffness), so a soft direction still follows the reference in free space.
            a[self._arm] = (fb if S is None else S @ fb) + a_ff
            self.q_hold = self.q_des.copy()
        elif self.mode is ArmMode.BRAKE:
            # Decelerate first; once at rest, hold that pose stiffly so it can't sag.
            if self._brake_q is None and np.abs(v_arm).max() < g.brake_stopped_rad_s:
                self._brake_q = q_arm.copy()
            if self._brake_q is None:
                a[self._arm] = -g.brake_rate_1_s * v_arm
                self.q_hold = q_arm.copy()
            else:
                a[self._arm] = kp * (self._brake_q - q_arm) - kd * v_arm
                self.q_hold = self._brake_q.copy()
            a[self._neck] = -g.brake_rate_1_s * v[self._neck]
            if self.base_target.size:
                a[self._base] = -g.brake_rate_1_s * v[self._base]
            self.q_des = self.q_hold
        elif self.mode is ArmMode.IMPEDANCE:
            tau_extra[self._arm] = (
                self._impedance_k * (self.q_hold - q_arm) - self._impedance_d * v_arm
            )
            self.q_des = self.q_hold
        else:  # HOLD
            a[self._arm] = kp * (self.q_hold - q_arm) - kd * v_arm
            self.q_des = self.q_hold
        if self.mode is not ArmMode.BRAKE:
            kpn, kdn = g.neck_omega_rad_s**2, 2.0 * g.neck_omega_rad_s
            a[self._neck] = kpn * (self.neck_target - q[self._neck]) - kdn * v[self._neck]
            if self.base_target.size:
                a[self._base] = kpn * (self.base_target - q[self._base]) + kdn * (
                    self.base_velocity - v[self._base]
                )
        tracking = self.mode is ArmMode.TRACK and self._traj is not None
        if a_ff is None and not tracking:
            self._qd_ref = np.zeros(self._n_arm)  # at rest: a later VELOCITY command ramps from 0
        # Computed torque (eq. 6): one RNEA gives M a + C v + g for the whole robot.
        tau = self.model.rnea(q, v, a) + self._damping * v + tau_extra
        if a_ff is not None and not tracking:
            lim = g.velocity_tau_frac * self.limits.tau_max[self._arm]
            scale = 1.0
            if np.any(np.abs(tau[self._arm]) > lim) and np.any(a_ff):
                a[self._arm] -= a_ff
                tau_fb = self.model.rnea(q, v, a) + self._damping * v + tau_extra
                scale = self._torque_budget_scale(tau, tau_fb)
                tau = tau_fb + scale * (tau - tau_fb)
            self._ref_a = scale * a_ff  # what the reference integrates over the next period
        # The hand is a torque-limited PD servo: the torque limit is the grip force.
        tau_hand = (
            g.hand_kp_Nm_rad * (self.hand_target - q[self._hand])
            - g.hand_kd_Nms_rad * v[self._hand]
        )
        tau[self._hand] += np.clip(tau_hand, -self.hand_tau_max, self.hand_tau_max)
        limits = self.limits
        bias: FloatArray | None = None
        if arm_lim.active:
            if arm_lim.joint_speed_scale < 1.0:
                v_max = limits.v_max.copy()
                v_max[self._arm] *= arm_lim.joint_speed_scale
                limits = replace(limits, v_max=v_max)
            braking = self.mode is ArmMode.BRAKE  # an e-stop's brake is never weakened
            if arm_lim.tcp_force_max_N is not None and J_tool is not None and not braking:
                # What the servo adds beyond the reference's own motion (its feedforward):
                # the effort a blocked arm pushes with.
                a_ref = a.copy()
                a_ref[self._arm] = 0.0 if a_ff is None else a_ff
                tau_ref = self.model.rnea(q, v, a_ref) + self._damping * v
                tau = self._cap_tool_force(tau, tau_ref, J_tool, arm_lim.tcp_force_max_N)
        over = np.abs(v) > limits.v_max
        if bias is None and np.any(over):
            bias = self.model.bias(q, v)
        return limit_torques(tau, v, bias, limits)

    # -- safety limits (ArmLimits) -----------------------------------------------------------
    def _speed_scale(self, t_s: float, dt: float, J_tool: FloatArray) -> float:
        """The time scale k in (0, 1] of the arm's reference under `arm_limits`: the joint
        speed scale, lowered further where the reference's tool speed would pass the limit.
        TRACK: the trajectory's start shifts by dt (1 - k), so its clock runs at k (and
        `trajectory_done` waits for it). VELOCITY: the command is scaled by k."""
        lim = self.arm_limits
        k = lim.joint_speed_scale
        qd_ref: FloatArray | None = None
        if self.mode is ArmMode.TRACK and self._traj is not None:
            qd_ref = self._traj.sample(t_s - self._traj_t0).qd
        elif self.mode is ArmMode.VELOCITY:
            qd_ref = self._qd_cmd
        if qd_ref is not None and lim.tcp_speed_max_m_s is not None and np.any(qd_ref):
            v_tool = float(np.linalg.norm(J_tool[:3] @ qd_ref))
            if v_tool * k > lim.tcp_speed_max_m_s:
                k = lim.tcp_speed_max_m_s / v_tool
        if self.mode is ArmMode.TRACK and self._traj is not None:
            self._traj_t0 += dt * (1.0 - k)
        self._cmd_scale = k if self.mode is ArmMode.VELOCITY else 1.0
        return k

    def _cap_tool_force(
        self, tau: FloatArray, tau_ref: FloatArray, J: FloatArray, f_max_N: float
    ) -> FloatArray:
        """Scale the arm's feedback effort (tau beyond tau_ref: the reference's inverse
        dynamics with gravity, velocity and damping terms) so the force it would exert at the
        tool (the least-squares wrench through the tool Jacobian J, damped near
        singularities) is at most f_max_N: free motion needs little of it, a blocked arm
        pushes with no more than the limit."""
        arm = self._arm
        base = tau_ref[arm]
        effort = tau[arm] - base
        wrench = np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), J @ effort)
        f = float(np.linalg.norm(wrench[:3]))
        if f > f_max_N:
            tau = tau.copy()
            tau[arm] = base + effort * (f_max_N / f)
        return tau
