"""The reactive grasp-approach controller: one hierarchical QP per control step (APPLE III-B).

Levels, highest first: (1) the hard group: joint position/speed/acceleration limits, then
collision distances (infeasible only if the arm is already too close, and then with least
slack), (2) the grasp envelope's inequalities, (3) posture regularisation. The solution is a joint
velocity reference, tracked by the arm's joint impedance (computed-torque VELOCITY mode).
Anything suspect (NaN state, solver failure, non-finite or oversized output) yields a zero
velocity, i.e. hold position: never an unbounded command.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._kinematics import RobotModel
from .._spatial import FloatArray
from ._collision import DistanceTask, RobotCapsules, Scene, robot_capsules, scene_from_world
from ._envelopes import Envelope, EnvelopeTask
from ._errors import GraspingError
from ._hqp import Backend, HQPResult, solve_hierarchy
from ._tasks import N_ARM, JointLimitTask, KinematicState, PostureTask, Rows

LEVEL_NAMES = ("joint_limits", "collision", "smoothing", "envelope", "posture")
ENVELOPE_LEVEL = LEVEL_NAMES.index("envelope")
# The hard group: what is never given up (smoothing, between it and the envelope, yields to it).
HARD_LEVELS = (LEVEL_NAMES.index("joint_limits"), LEVEL_NAMES.index("collision"))


@dataclass(frozen=True)
class ReactiveConfig:
    """Gains [1/s], margins [m] and limits of the controller."""

    dt_s: float = 0.02  # control period the acceleration bound is taken over
    envelope_gain_1_s: float = 10.0  # x dt = 0.2 at 50 Hz: fast and still well damped
    collision_gain_1_s: float = 5.0
    posture_gain_1_s: float = 0.3
    limit_gain_1_s: float = 10.0
    v_scale: float = 1.0  # fraction of each joint's speed limit the reference may use
    accel_limits: bool = True
    # Acceleration bound on the reference, as a multiple of the World's trajectory a_max (1x
    # took up to 2.7 s on the radio). Measured every control period (bench/hqp.py), the bench
    # reaches at 2x touch the actuator torque limits in about half the runs (the earlier
    # 56-97 % was sampled at the 50 Hz ticks only). Likely cause, not yet verified: the 50 Hz
    # reference is a staircase and the servo's damping turns each step into an acceleration
    # spike, whatever this bound.
    accel_scale: float = 2.0
    d_safe_m: float = 0.02
    influence_m: float = 0.10
    backend: Backend = "daqp"
    # Cartesian wrist stiffness scale along the envelope's pull_dir (cluster pull-in); None: stiff.
    pull_compliance: float | None = None

    def __post_init__(self) -> None:
        if not (np.isfinite(self.dt_s) and self.dt_s > 0):
            raise GraspingError(f"dt_s must be > 0, got {self.dt_s}")
        if not (np.isfinite(self.accel_scale) and self.accel_scale > 0):
            raise GraspingError(f"accel_scale must be > 0, got {self.accel_scale}")
        if not 0 < self.v_scale <= 1:
            raise GraspingError(f"v_scale must be in (0, 1], got {self.v_scale}")
        if self.pull_compliance is not None and not 0 < self.pull_compliance <= 1:
            raise GraspingError(f"pull_compliance must be in (0, 1], got {self.pull_compliance}")


@dataclass(frozen=True)
class ReactiveCommand:
    qd_arm: FloatArray  # joint velocity reference [rad/s]; zeros when holding
    status: str  # "ok" or "hold: <why>"
    slacks: tuple[FloatArray, ...] = ()
    contained: bool = False
    violation: float = np.inf  # max envelope violation (m or cos units)
    min_distance_m: float = np.inf
    stiffness_scale: FloatArray | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def envelope_slack(self) -> float:
        """Largest slack the envelope level was left with (0 when it could be met)."""
        if len(self.slacks) <= ENVELOPE_LEVEL:
            return np.inf
        return float(np.max(self.slacks[ENVELOPE_LEVEL], initial=0.0))

    @property
    def hard_slack(self) -> float:
        """Largest slack of the hard group (joint limits, collisions). The smoothing level's
        slack is not in it: the acceleration bound yields to a collision distance by design."""
        return float(
            max(
                (np.max(self.slacks[i], initial=0.0) for i in HARD_LEVELS if i < len(self.slacks)),
                default=0.0,
            )
        )


@dataclass(frozen=True)
class ArmLimits:
    q_lower: FloatArray
    q_upper: FloatArray
    v_max: FloatArray
    a_max: FloatArray


class ReactiveController:
    """Drive the tool frame into a grasp envelope while respecting limits and obstacles."""

    def __init__(
        self,
        robot: RobotModel,
        envelope: Envelope,
        limits: ArmLimits,
        scene: Scene | None = None,
        target: str | None = None,
        q_ref_arm: FloatArray | None = None,
        config: ReactiveConfig | None = None,
        capsules: RobotCapsules | None = None,
    ) -> None:
        if not isinstance(envelope, Envelope):
            raise GraspingError(f"expected an Envelope, got {type(envelope).__name__}")
        self.robot, self.envelope = robot, envelope
        self.config = cfg = config or ReactiveConfig()
        self._data = robot.model.createData()
        self.limit_task = JointLimitTask(
            limits.q_lower,
            limits.q_upper,
            limits.v_max,
            np.asarray(limits.a_max, float) * cfg.accel_scale if cfg.accel_limits else None,
            gain_1_s=cfg.limit_gain_1_s,
            v_scale=cfg.v_scale,
        )
        self.limit_task.dt_s = cfg.dt_s
        self.v_max = np.asarray(limits.v_max, float)
        self.envelope_task = EnvelopeTask(envelope, gain_1_s=cfg.envelope_gain_1_s)
        self.distance_task: DistanceTask | None = None
        if scene is not None:
            self.distance_task = DistanceTask(
                capsules or robot_capsules(robot),
                scene,
                target=target,
                d_safe_m=cfg.d_safe_m,
                influence_m=cfg.influence_m,
                gain_1_s=cfg.collision_gain_1_s,
            )
        self._q_ref = None if q_ref_arm is None else np.asarray(q_ref_arm, float)
        self.posture_task: PostureTask | None = None
        if self._q_ref is not None:
            self.posture_task = PostureTask(self._q_ref, cfg.posture_gain_1_s)
        self.qd_prev = np.zeros(N_ARM)
        self.last: HQPResult | None = None

    @classmethod
    def for_world(
        cls,
        world: object,
        envelope: Envelope,
        target: str | None = None,
        config: ReactiveConfig | None = None,
        q_lower_arm: FloatArray | None = None,
        q_upper_arm: FloatArray | None = None,
    ) -> ReactiveController:
        """A controller with the World's limits, its table and objects as obstacles.

        `q_lower_arm` / `q_upper_arm` narrow the joint box for this motion (task bounds inside
        the hardware limits, e.g. keeping the shoulder off its singular q2 = 0 so the arm stays
        on the elbow branch it starts on); they never widen it.
        """
        from .._world import World

        if not isinstance(world, World):
            raise GraspingError(f"expected a robot.World, got {type(world).__name__}")
        lim = world.limits
        arm = world.robot_spec.arm_slice
        lo, hi = lim.q_lower[arm].copy(), lim.q_upper[arm].copy()
        for bound, name in ((q_lower_arm, "q_lower_arm"), (q_upper_arm, "q_upper_arm")):
            if bound is not None:
                b = np.asarray(bound, dtype=float)
                if b.shape != lo.shape or not np.all(np.isfinite(b)):
                    raise GraspingError(f"{name} must be {lo.size} finite angles, got {b.tolist()}")
        if q_lower_arm is not None:
            lo = np.maximum(lo, np.asarray(q_lower_arm, dtype=float))
        if q_upper_arm is not None:
            hi = np.minimum(hi, np.asarray(q_upper_arm, dtype=float))
        if np.any(lo >= hi):
            raise GraspingError("the narrowed joint bounds leave no range for some joint")
        limits = ArmLimits(lo, hi, lim.v_max[arm], lim.a_max[arm])
        cfg = config or ReactiveConfig(dt_s=0.02)
        return cls(
            world.robot,
            envelope,
            limits,
            scene=scene_from_world(world),
            target=target,
            q_ref_arm=world.state().q_arm_rad,
            config=cfg,
        )

    def reset(self, q_ref_arm: FloatArray | None = None) -> None:
        """Forget the previous command (after a pause or a hold); optionally a new posture."""
        self.qd_prev = np.zeros(N_ARM)
        self.limit_task.qd_prev = self.qd_prev
        if q_ref_arm is not None:
            self.posture_task = PostureTask(q_ref_arm, self.config.posture_gain_1_s)

    def levels(self, kin: KinematicState) -> list[Rows]:
        """The priority levels of eq. 4 at this configuration.

        The hard group is split in two: the joint-limit box first (feasible by construction,
        so it is always met exactly and the output can never exceed a speed limit), then the
        collision distances (met exactly unless the arm is already too close, when they keep
        the least slack the box allows). Then the reference's acceleration bound (smoothness
        yields to safety, never to the envelope), the envelope, and posture.
        """
        self.limit_task.qd_prev = self.qd_prev
        collision = (
            self.distance_task.rows(kin)
            if self.distance_task is not None
            else Rows(np.zeros((0, N_ARM)), np.zeros(0), np.zeros(0), "collision")
        )
        if self.posture_task is None:
            self.posture_task = PostureTask(kin.q_arm.copy(), self.config.posture_gain_1_s)
        return [
            self.limit_task.rows(kin),
            collision,
            self.limit_task.accel_rows(),
            self.envelope_task.rows(kin),
            self.posture_task.rows(kin),
        ]

    def _hold(self, why: str, **kw: object) -> ReactiveCommand:
        self.qd_prev = np.zeros(N_ARM)
        return ReactiveCommand(np.zeros(N_ARM), f"hold: {why}", **kw)  # type: ignore[arg-type]

    def step(self, q: FloatArray) -> ReactiveCommand:
        """One control step from the full joint vector (the robot's order)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.robot.nv,) or not np.all(np.isfinite(q)):
            return self._hold("non-finite or misshapen joint state")
        kin = KinematicState(self.robot, q, self._data)
        fid = kin.frame_id(self.envelope.frame)
        try:
            levels = self.levels(kin)
            viol = self.envelope_task.last_violation
            contained = viol <= 1e-6
            res = solve_hierarchy(levels, N_ARM, self.config.backend)
        except GraspingError as exc:
            return self._hold(f"bad QP rows: {exc}")
        self.last = res
        d_min = np.inf if self.distance_task is None else self.distance_task.last_min_distance_m
        qd = res.qd
        if not res.ok:
            return self._hold(res.status, contained=contained, violation=viol, slacks=res.slacks)
        if not np.all(np.isfinite(qd)) or np.any(np.abs(qd) > self.v_max * (1 + 1e-6)):
            return self._hold("solver returned an out-of-range velocity", contained=contained)
        self.qd_prev = qd.copy()
        S = self._compliance(kin, fid)
        return ReactiveCommand(qd, "ok", res.slacks, contained, viol, d_min, S)

    def _compliance(self, kin: KinematicState, fid: int) -> FloatArray | None:
        """I - (1 - s) P, P projecting on the joint motion that moves the wrist along pull_dir."""
        s, u = self.config.pull_compliance, self.envelope.pull_dir
        if s is None or u is None:
            return None
        j = kin.jacobian(fid)[:3].T @ u
        nj = float(j @ j)
        if nj < 1e-12:
            return None
        return np.eye(N_ARM) - (1.0 - s) * np.outer(j, j) / nj

    def apply(self, world: object, cmd: ReactiveCommand) -> None:
        """Send a command to a World's arm: velocity tracking, or hold on any failure."""
        from .._world import World

        if not isinstance(world, World):
            raise GraspingError(f"expected a robot.World, got {type(world).__name__}")
        if world.estopped:
            return
        with world.lock:
            if not cmd.ok:
                world.hold()
                return
            q_now = world.state().q_arm_rad
            world.controller.set_arm_velocity(
                cmd.qd_arm, q_now, stiffness_scale=cmd.stiffness_scale
            )


@dataclass(frozen=True)
class Rollout:
    """A kinematic rollout: q per step (full vectors), commands, and when the palm got in."""

    q: FloatArray
    commands: tuple[ReactiveCommand, ...]
    reached_s: float | None


def rollout(
    controller: ReactiveController, q0: FloatArray, duration_s: float, dwell_steps: int = 3
) -> Rollout:
    """Integrate the controller's qd on the model (perfect velocity tracking, no physics).

    Stops `dwell_steps` steps after the palm first stays inside the envelope.
    """
    dt = controller.config.dt_s
    q = np.asarray(q0, dtype=float).copy()
    arm = controller.robot.arm_idx
    qs, cmds = [q.copy()], []
    inside, reached = 0, None
    for k in range(max(round(duration_s / dt), 1)):
        cmd = controller.step(q)
        cmds.append(cmd)
        inside = inside + 1 if cmd.contained else 0
        if inside >= dwell_steps and reached is None:
            reached = (k - dwell_steps + 1) * dt
            break
        q = q.copy()
        q[arm] += cmd.qd_arm * dt
        qs.append(q.copy())
    return Rollout(np.array(qs), tuple(cmds), reached)
