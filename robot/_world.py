"""The World: owns MuJoCo's model and data, steps physics and control, publishes RobotState.

Per control period, in this order: (1) measure joints (with this episode's encoder offsets),
(2) the controller computes torques, (3) the lowest layer clamps them into the actuators,
(4) physics advances `control_period_s / dt` steps with the torques held, each scene fixture's
`step` after every one of them. Nothing else in bartop touches MjData; everything reads
RobotState snapshots or calls the methods below.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from ._control import JointLimits, RobotController
from ._errors import (
    ConfigurationError,
    LimitError,
    PhysicsError,
    RobotError,
    UnknownNameError,
)
from ._geometry import GeomSpec, drawn_geom_ids, scene_geoms
from ._gripper import BarrettHand, Gripper, make_gripper
from ._kinematics import RobotModel
from ._names import body_id, geom_id, joint_id, model_id, site_id
from ._realism import EpisodeErrors, Realism, draw_episode_errors, realism_preset
from ._scene import compile_scene, place_floor_objects, place_objects
from ._seeds import check_seed
from ._sensor_set import (
    ForceTorqueSensor,
    JointEncoders,
    Sensor,
    SensorContext,
    SensorSet,
    TactilePads,
    WrenchSample,
)
from ._sensors import CameraRig, CameraSensor, apply_depth_noise, depth_to_points
from ._spatial import FloatArray, make_transform, matrix_to_quat_wxyz
from ._spec import RobotSpec, SceneSpec, SupportSurface
from ._state import RobotState
from ._trajectory import JointTrajectory
from .audio import AudioScene, WorldMicrophones
from .fixtures import RETROREFLECTIVE_MATERIAL, EpisodeFixture, Fixture
from .navigation._drive import ForkliftDrive, OdometrySensor, SlipModel
from .navigation._lidar import LidarSensor
from .navigation._map import static_boxes
from .navigation._vehicle import FORKLIFT
from .safety import (
    Contour,
    PeopleMonitor,
    SafetyConfig,
    SafetyConfigError,
    SafetyLayer,
    SafetyStatus,
)
from .scenes import scene_spec as _scene_spec

# Frame rates of simulated time a streaming consumer sees (the SR4000-like ToF runs at 20 Hz).
CAMERA_RATE_HZ = {"rgb": 15.0, "depth": 20.0}
# The warnings MuJoCo raises before it auto-resets a diverged state (NaN, Inf or > 1e10).
_DIVERGENCE_WARNINGS = (
    int(mujoco.mjtWarning.mjWARN_BADQACC),
    int(mujoco.mjtWarning.mjWARN_BADQPOS),
    int(mujoco.mjtWarning.mjWARN_BADQVEL),
)
_DIVERGENCE_NAMES = ("BADQACC", "BADQPOS", "BADQVEL")


@dataclass(frozen=True)
class ObjectInfo:
    name: str
    pos_m: FloatArray
    quat_wxyz: FloatArray
    size_m: FloatArray  # full extents of the body-frame bounding box

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "pose": {"pos": self.pos_m.tolist(), "quat_wxyz": self.quat_wxyz.tolist()},
            "size": self.size_m.tolist(),
        }


class World:
    """A simulated robot in a scene (a `SceneSpec`, or a scene's name). Not thread-safe by
    design except via `lock`."""

    def __init__(
        self,
        scene: str | SceneSpec = "bench",
        seed: int = 0,
        realism: str | Realism = "ideal",
        control_period_s: float = 0.002,
        objects: list[str] | tuple[str, ...] | None = None,
        use_gl: bool | None = None,
        safety: SafetyConfig | bool | None = None,
    ) -> None:
        # safety: the forklift's safety layer's configuration (None: the defaults); False
        # builds none, for tests of the bare physics (a vehicle driven into a person) only.
        if safety is not None and safety is not False and not isinstance(safety, SafetyConfig):
            raise SafetyConfigError(
                f"safety must be a SafetyConfig, None (the defaults) or False (none), got "
                f"{type(safety).__name__}"
            )
        self._safety_config = safety
        self.lock = threading.RLock()
        spec = _scene_spec(scene)
        self.robot_spec: RobotSpec = spec.robot
        self.robot = RobotModel(spec.robot)
        self._use_gl = use_gl
        self._realism = realism_preset(realism)
        self._control_period_s = float(control_period_s)
        self._home_q = self._read_home(spec.robot)
        self._drawn_ids: tuple[Any, np.ndarray] | None = None  # (model, drawn geom ids)
        self.cameras: CameraRig | None = None
        self._build(spec, check_seed(seed), None if objects is None else tuple(objects))

    # -- construction -------------------------------------------------------------------------
    @staticmethod
    def _read_home(robot: RobotSpec) -> FloatArray:
        """The robot's home pose: its MJCF keyframe `home_key`, else the model's qpos0."""
        m = mujoco.MjModel.from_xml_path(str(robot.mjcf))
        d = mujoco.MjData(m)
        if robot.home_key and mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, robot.home_key) >= 0:
            mujoco.mj_resetDataKeyframe(m, d, model_id(m, "keyframe", robot.home_key))
        return d.qpos[_qpos_addresses(m, robot.joints)].copy()

    def _build(self, scene: SceneSpec, seed: int, objects: tuple[str, ...] | None) -> None:
        """Build everything into locals first, so a bad argument leaves the world unchanged."""
        if scene.robot != self.robot_spec:
            raise ConfigurationError(
                f"scene {scene.name!r} hosts robot {scene.robot.name!r}, this world was built "
                f"for {self.robot_spec.name!r}: build a new World for it"
            )
        available = scene.objects
        if objects is not None:
            for o in objects:
                if o not in available:
                    raise UnknownNameError("object", o, available)
            objects = tuple(o for o in available if o in objects)
        else:
            objects = available
        robot = self.robot_spec
        model = compile_scene(scene, objects)
        steps = self._control_period_s / model.opt.timestep
        if self._control_period_s <= 0 or abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise ConfigurationError(
                f"control period {self._control_period_s} s must be a positive integer multiple "
                f"of the physics step {model.opt.timestep} s"
            )
        data = mujoco.MjData(model)
        rng = np.random.default_rng(seed)
        jid = [joint_id(model, j) for j in robot.joints]
        qadr = _qpos_addresses(model, robot.joints)
        vadr = _qvel_addresses(model, robot.joints)
        act = self._actuators(model, robot, jid)
        obj_bodies = [body_id(model, o) for o in objects]
        obj_geoms = np.array(
            [g for g in range(model.ngeom) if model.geom_bodyid[g] in obj_bodies], dtype=int
        )
        errors = draw_episode_errors(self._realism, rng, len(qadr), len(obj_geoms), len(objects))
        model.geom_friction[obj_geoms, 0] *= errors.friction_scale
        for i, b in enumerate(obj_bodies):
            model.body_mass[b] *= errors.mass_scale[i]
            model.body_inertia[b] *= errors.mass_scale[i]
        mujoco.mj_forward(model, data)
        sizes = {}
        for o, b in zip(objects, obj_bodies, strict=True):
            sizes[o] = self._body_extent(model, data, b)
        placements = place_objects(
            model,
            data,
            objects,
            rng,
            self._realism.randomize_objects and scene.randomize_layout,
            scene,
        )
        for p, b in zip(placements, obj_bodies, strict=True):
            j = model.body_jntadr[b]
            a = model.jnt_qposadr[j]
            data.qpos[a : a + 3] = p.pos_m
            data.qpos[a + 3 : a + 7] = p.quat_wxyz
        if scene.floor_objects and self._realism.randomize_objects:
            place_floor_objects(model, data, scene, objects, np.random.default_rng([seed, 13]))
        data.qpos[qadr] = self._home_q
        mujoco.mj_forward(model, data)
        fixtures = self._make_fixtures(model, data, scene, objects, seed)

        limits = self._limits(model, robot, jid, act)
        controller = RobotController(self.robot, limits, model.dof_damping[vadr].copy())
        q_meas = data.qpos[qadr] + errors.encoder_offsets_rad
        arm, neck = robot.arm_slice, robot.neck_slice
        controller.hold_arm(np.clip(q_meas[arm], limits.q_lower[arm], limits.q_upper[arm]))
        if robot.neck is not None:
            controller.set_neck(
                np.clip(self._home_q[neck], limits.q_lower[neck], limits.q_upper[neck])
            )
        if controller.base_target.size:
            controller.set_base(self._home_q[robot.base_slice])
        sensors = self._make_sensors(model, robot)
        drive: ForkliftDrive | None = None
        if robot.base is not None and robot.base.kind == "planar":
            # Its own streams: the slip draws leave every other episode draw as it was.
            q_base = self._home_q[robot.base_slice]
            drive = ForkliftDrive(
                q_base[:3],
                float(q_base[3]) if len(q_base) > 3 else 0.0,
                SlipModel.draw(self._realism, np.random.default_rng([seed, 11])),
                np.random.default_rng([seed, 12]),
            )
            sensors.add(OdometrySensor(drive))
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "lidar_site") >= 0:
                sensors.add(LidarSensor(model))
        safety: SafetyLayer | None = None
        if (
            self._safety_config is not False
            and drive is not None
            and mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "agv_body") >= 0
        ):
            # The forklift's safety scanners and fields (robot.safety), sized for its contour:
            # chassis front to fork tips, the chassis' width.
            P = FORKLIFT
            safety = SafetyLayer(
                model,
                Contour(P.fork_x_m[0], P.body_x_m[1], P.body_half_width_m),
                static_boxes(model, data, (0.05, 2.0)),
                int(model.jnt_bodyid[jid[robot.arm_slice.start]]),
                self._safety_config if isinstance(self._safety_config, SafetyConfig) else None,
                wheelbase_m=P.wheelbase_m,
            )

        with self.lock:  # commit: nothing above touched self's simulation state
            if self.cameras is not None:
                self.cameras.close()
            self.scene_spec: SceneSpec = scene
            self.scene, self.seed, self.objects = scene.name, seed, objects
            self._m, self._d, self._rng = model, data, rng
            self._noise_rng = np.random.default_rng([seed, 1])
            self.errors: EpisodeErrors = errors
            self._qadr, self._vadr, self._act = qadr, vadr, act
            self._obj_bodies = dict(zip(objects, obj_bodies, strict=True))
            self._fixtures = fixtures
            # Bound methods, looked up once: the hook runs after every physics step.
            self._fixture_steps = tuple(f.step for f in fixtures.values())
            self._sizes = sizes
            self.limits, self.controller = limits, controller
            self._substeps = round(steps)
            self.sensors = sensors
            self.base_drive: ForkliftDrive | None = drive
            self.safety: SafetyLayer | None = safety
            self._all_actuated = bool(np.all(act >= 0))
            # Actuated dofs (our v order) and their actuators; a free base's dofs have none.
            dof_act: list[int] = []
            for a, j in zip(act, jid, strict=True):
                free = model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
                dof_act += [-1] * 6 if free else [int(a)]  # a free joint: 6 dofs, no actuator
            gripper_act = robot.gripper.actuators if robot.gripper is not None else ()
            self._gripper_act = np.array([model_id(model, "actuator", a) for a in gripper_act], int)
            self._gripper_ctrl = np.zeros(len(gripper_act))
            # Velocity servos among them (belt drives: a bias of -kv times velocity) stop on an
            # e-stop; a grip motor keeps its force so a held item is not dropped.
            self._gripper_stops = model.actuator_biasprm[self._gripper_act, 2] < 0
            # Full scale of each: its force limit, else its largest control times its gear (a
            # motor's current limit), so the state reports currents as fractions of maximum.
            ga = self._gripper_act
            limited = model.actuator_forcelimited[ga].astype(bool)
            self._gripper_full_scale = np.where(
                limited,
                np.abs(model.actuator_forcerange[ga]).max(axis=1),
                np.abs(model.actuator_ctrlrange[ga]).max(axis=1)
                * np.abs(model.actuator_gear[ga, 0]),
            )
            self._gripper_act_names = tuple(gripper_act)
            dofs = np.array(dof_act, dtype=int)
            self._tau_idx = np.nonzero(dofs >= 0)[0]
            self._ctrl_idx = dofs[self._tau_idx]
            self._joint_names = {k: g.joints for k, g in robot.groups.items()}
            base = robot.base_slice
            # q indices of the base (a free base's 7 qpos numbers end the q vector).
            self._base_q = (
                np.arange(len(qadr))[base.start :] if robot.base is not None else np.arange(0)
            )
            self._estop = False
            # MuJoCo's bad-value warning counts seen so far, and the divergence message once
            # one fired (step() raises PhysicsError from then on). Zero, not the current
            # counts: a blow-up while the scene settled in this build raises at the first step.
            self._warn_counts: tuple[int, ...] = (0,) * len(_DIVERGENCE_WARNINGS)
            self._diverged: str | None = None
            self.cameras = CameraRig(model, robot.cameras, use_gl=self._use_gl)
            self._use_gl = self.cameras.use_gl
            for cam in robot.cameras:
                sensors.add(CameraSensor(self.cameras, cam, CAMERA_RATE_HZ[cam.kind]))
            self.gripper: Gripper | None = (
                None
                if robot.gripper is None
                else make_gripper(
                    robot.gripper,
                    self,
                    limits.q_lower[robot.gripper_slice],
                    limits.q_upper[robot.gripper_slice],
                )
            )
            if isinstance(self.gripper, BarrettHand):
                self.gripper.set_fingers(
                    self._home_q[robot.gripper_slice][[1, 4, 6]],
                    float(self._home_q[robot.gripper_slice][0]),
                )
            # The robot's ears: this episode's sound sources (room, its own motors; a scene's
            # drill adds itself) heard by its microphones, a streaming sensor like the others.
            self.audio: AudioScene | None = None
            self.microphones: WorldMicrophones | None = None
            if robot.microphones:
                self.audio = AudioScene.episode(seed)
                self.microphones = WorldMicrophones(
                    self, self.audio, mic_sites=(robot.microphones[0], robot.microphones[1])
                )
                sensors.add(self.microphones)
                # A fixture that sounds (the drill) drives its source in this scene.
                for fixture in fixtures.values():
                    attach = getattr(fixture, "attach_audio", None)
                    if attach is not None:
                        attach(self.audio)
            # The vest camera's people monitor (robot.safety.PeopleMonitor): stepped in the
            # control step beside the scanners, so its tracks limit the arm whatever runs.
            # A scene without the vests' material has nothing it could ever detect (only
            # retro-reflection is bright beyond its 1 m minimum range): no frames there.
            self.people_monitor: PeopleMonitor | None = None
            if (
                safety is not None
                and safety.config.camera_rate_hz > 0
                and any(c.role == "safety" for c in robot.cameras)
                and mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MATERIAL, RETROREFLECTIVE_MATERIAL)
                >= 0
            ):
                self.people_monitor = PeopleMonitor(self, safety, safety.config.camera_rate_hz)
            self._latest: RobotState | None = self._make_state()

    @staticmethod
    def _actuators(model: mujoco.MjModel, robot: RobotSpec, jid: list[int]) -> NDArray[np.int_]:
        """The joint actuator of each robot joint: -1 for a free base and for the passive joints
        of a gripper driven by its own actuators (`GripperSpec.actuators`)."""
        act = np.full(len(jid), -1)
        for a in range(model.nu):
            if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
                continue
            j = model.actuator_trnid[a, 0]
            if j in jid:
                act[jid.index(j)] = a
        passive = model.jnt_type[jid] == mujoco.mjtJoint.mjJNT_FREE
        if robot.gripper is not None and robot.gripper.actuators:
            passive[robot.gripper_slice] = True
            act[robot.gripper_slice] = -1  # the gripper's own actuators drive these
        missing = [robot.joints[i] for i in np.nonzero((act < 0) & ~passive)[0]]
        if missing:
            raise ConfigurationError(f"no actuator drives joints {missing}")
        return act

    def _limits(
        self, model: mujoco.MjModel, robot: RobotSpec, jid: list[int], act: NDArray[np.int_]
    ) -> JointLimits:
        """Per-dof limits; a free base's six dofs are unlimited and unactuated."""
        lo, hi, tau = [], [], []
        for j, a in zip(jid, act, strict=True):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                lo += [-np.inf] * 6
                hi += [np.inf] * 6
                tau += [0.0] * 6
                continue
            limited = bool(model.jnt_limited[j])  # a belt roller turns freely
            lo.append(model.jnt_range[j, 0] if limited else -np.inf)
            hi.append(model.jnt_range[j, 1] if limited else np.inf)
            if a < 0:  # passive: no servo torque at all
                tau.append(0.0)
            else:
                tau.append(abs(model.actuator_ctrlrange[a, 1]) * abs(model.actuator_gear[a, 0]))
        free_v = self.robot.nv - len(robot.v_max)  # a free base adds 6 dofs for 1 joint entry
        return JointLimits(
            names=robot.joints,
            q_lower=np.array(lo),
            q_upper=np.array(hi),
            v_max=np.concatenate([robot.v_max, np.full(free_v, np.inf)]),
            a_max=np.concatenate([robot.a_max, np.full(free_v, np.inf)]),
            tau_max=np.array(tau),
        )

    @staticmethod
    def _make_fixtures(
        model: mujoco.MjModel,
        data: mujoco.MjData,
        scene: SceneSpec,
        objects: tuple[str, ...],
        seed: int,
    ) -> dict[str, Fixture]:
        """A fresh, bound and reset `Fixture` per articulated fixture of the scene (a free
        fixture left out of this episode's `objects` is not in the model, so not built); an
        `EpisodeFixture` then begins this seed's episode (walkers draw their routes)."""
        out: dict[str, Fixture] = {}
        seeded = False
        for f in scene.fixtures:
            if f.make is None or (f.name in scene.objects and f.name not in objects):
                continue
            fixture = f.make()
            fixture.bind(model)
            fixture.reset()
            if isinstance(fixture, EpisodeFixture):
                fixture.begin_episode(seed, model, data)
                seeded = True
            out[f.name] = fixture
        if seeded:
            mujoco.mj_forward(model, data)
        return out

    @staticmethod
    def _make_sensors(model: mujoco.MjModel, robot: RobotSpec) -> SensorSet:
        sensors: list[Sensor] = [JointEncoders()]
        if robot.tactile is not None:
            sensors.append(TactilePads(robot.tactile, model))
        if robot.ft is not None:
            sensors.append(ForceTorqueSensor(robot.ft, model))
        return SensorSet(sensors)

    @staticmethod
    def _body_extent(model: mujoco.MjModel, data: mujoco.MjData, body: int) -> FloatArray:
        R_b = data.xmat[body].reshape(3, 3)
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for g in np.nonzero(model.geom_bodyid == body)[0]:
            R = R_b.T @ data.geom_xmat[g].reshape(3, 3)
            c = R_b.T @ (data.geom_xpos[g] - data.xpos[body]) + R @ model.geom_aabb[g, :3]
            h = np.abs(R) @ model.geom_aabb[g, 3:]
            lo, hi = np.minimum(lo, c - h), np.maximum(hi, c + h)
        return hi - lo

    def reset(
        self,
        scene: str | SceneSpec | None = None,
        seed: int | None = None,
        objects: list[str] | tuple[str, ...] | None = None,
    ) -> None:
        """Start a new episode; on bad input raise and leave the current episode as it was."""
        self._build(
            _scene_spec(self.scene_spec if scene is None else scene),
            check_seed(self.seed if seed is None else seed),
            None if objects is None else tuple(objects),
        )

    # -- model access for robot-internal algorithms (planning, perception templates) -----------
    @property
    def mj_model(self) -> mujoco.MjModel:
        """The compiled scene model. For code inside robot/ only (DESIGN.md's layering)."""
        return self._m

    def clone_data(self) -> mujoco.MjData:
        """A private copy of the current simulation state, for planners and collision checks
        that must not disturb the simulation (robot/ only)."""
        with self.lock:
            d = mujoco.MjData(self._m)
            mujoco.mj_copyData(d, self._m, self._d)
        return d

    @property
    def robot_qpos_addresses(self) -> NDArray[np.int_]:
        """qpos indices of ROBOT_JOINTS in the scene model (robot/ only)."""
        return self._qadr.copy()

    # -- drawing ----------------------------------------------------------------------------------
    def geom_specs(self) -> list[GeomSpec]:
        """Every visible geom, body-relative: what the console draws."""
        return scene_geoms(self._m)

    def geom_rgba(self) -> FloatArray:
        """The drawn geoms' colours now (rows aligned with `geom_specs()`): fixtures change
        theirs at run time (the flashlight's lens), so the console compares these each frame."""
        m = self._m
        cached = self._drawn_ids
        if cached is None or cached[0] is not m:
            # The alpha-0 test that picks drawn geoms is taken at build time: a geom a fixture
            # later fades to 0 keeps its row (drawn transparent) rather than shifting the rest.
            cached = self._drawn_ids = (m, drawn_geom_ids(m))
        with self.lock:
            return m.geom_rgba[cached[1]]  # fancy indexing: a copy

    def body_names(self) -> list[str]:
        return [self._m.body(i).name or "world" for i in range(self._m.nbody)]

    def body_poses(self) -> tuple[FloatArray, FloatArray]:
        """True positions (nbody×3) and orientations (nbody×4, wxyz) of every body."""
        with self.lock:
            return self._d.xpos.copy(), self._d.xquat.copy()

    # -- time -----------------------------------------------------------------------------------
    @property
    def dt_s(self) -> float:
        return float(self._m.opt.timestep)

    @property
    def control_period_s(self) -> float:
        return self._control_period_s

    @property
    def sim_time_s(self) -> float:
        return float(self._d.time)

    @property
    def realism(self) -> Realism:
        return self._realism

    def now(self) -> float:
        """Simulated clock (seconds): the behavior executor ticks against it."""
        return float(self._d.time)

    def step(self, n_control: int = 1) -> None:
        """Advance n control periods of physics and control. Raises PhysicsError when MuJoCo
        met a NaN/Inf/huge value (and reset its state), in this call or any earlier one."""
        m, d, ctrl = self._m, self._d, self.controller
        with self.lock:
            if self._diverged is not None:
                raise PhysicsError(self._diverged)
            for _ in range(n_control):
                drive, safety = self.base_drive, self.safety
                if safety is not None:
                    # The safety layer first: its scan sees this period's start, its caps and
                    # the arm's limits act on this period's commands (the camera's tracks
                    # too, when a frame is due now).
                    if self.people_monitor is not None:
                        self.people_monitor.step(d.time)
                    safety.update(m, d, d.time, self._control_period_s, drive)
                    ctrl.arm_limits = safety.arm_limits
                if drive is not None:
                    if self._estop:
                        drive.stop()
                    elif safety is not None:
                        safety.drive_step(drive, self._control_period_s)
                    else:
                        drive.step(self._control_period_s)
                    n = ctrl.base_target.size
                    ctrl.base_target = np.array([*drive.pose_true, drive.lift_m])[:n]
                    ctrl.base_velocity = np.array([*drive.velocity_true, drive.lift_speed_m_s])[:n]
                q = d.qpos[self._qadr] + self.errors.encoder_offsets_rad
                v = d.qvel[self._vadr]
                tau = ctrl.compute(d.time, q, v)
                if self._all_actuated:
                    d.ctrl[self._act] = tau
                else:
                    d.ctrl[self._ctrl_idx] = tau[self._tau_idx]
                    if self._gripper_act.size:  # held between the gripper's commands
                        u = self._gripper_ctrl
                        d.ctrl[self._gripper_act] = (
                            np.where(self._gripper_stops, 0.0, u) if self._estop else u
                        )
                t_period_s = d.time  # a divergence's reset zeroes the clock: report this one
                if self._fixture_steps:
                    for _ in range(self._substeps):
                        mujoco.mj_step(m, d)
                        for fixture_step in self._fixture_steps:
                            fixture_step(m, d)
                else:
                    mujoco.mj_step(m, d, self._substeps)
                self._check_physics(t_period_s)
            self._latest = None

    def _check_physics(self, t_s: float) -> None:
        """Raise if MuJoCo's bad-value warnings fired since the last check: its auto-reset put
        every body back to the model's default pose, so carrying on would judge a scene the
        episode never produced. The error stays latched: every later step raises again."""
        d = self._d
        counts = tuple(int(d.warning[i].number) for i in _DIVERGENCE_WARNINGS)
        if counts == self._warn_counts:
            return
        self._warn_counts = counts
        if self._diverged is None:
            names = [n for n, c in zip(_DIVERGENCE_NAMES, counts, strict=True) if c]
            info = [int(d.warning[i].lastinfo) for i in _DIVERGENCE_WARNINGS]
            dof = max(info)
            where = ""
            if 0 <= dof < self._m.nv:
                body = self._m.body(int(self._m.dof_bodyid[dof])).name
                where = f" (dof {dof}, body {body!r})"
            self._diverged = (
                f"physics diverged in the control period from t={t_s:.3f} s: MuJoCo "
                f"{', '.join(names)}{where}; it reset the state to the model's defaults"
            )
        raise PhysicsError(self._diverged)

    def run_for(self, seconds: float) -> None:
        """Advance simulated time by `seconds` (rounded to whole control periods)."""
        self.step(max(round(seconds / self._control_period_s), 0))

    # -- state ------------------------------------------------------------------------------
    def _measured_q(self) -> FloatArray:
        return self._d.qpos[self._qadr] + self.errors.encoder_offsets_rad

    def _sensor_context(self) -> SensorContext:
        return SensorContext(
            self._m, self._d, self._realism, self.errors, self._noise_rng, self._qadr, self._vadr
        )

    def read_sensor(self, name: str) -> Any:
        """The latest sample of one of the robot's sensors (see `sensor_names`)."""
        with self.lock:
            return self.sensors.read(name, self._sensor_context())

    def sensor_names(self) -> list[str]:
        return self.sensors.names()

    def _make_state(self) -> RobotState:
        d, r = self._d, self.robot_spec
        ctx = self._sensor_context()
        q = self._measured_q()
        ee_T = self.robot.frame_pose(q, r.ee_site)
        tau = self._actuator_torques()
        tactile = self.sensors.read("tactile", ctx) if "tactile" in self.sensors else {}
        wrench = (
            self.sensors.read("ft", ctx)
            if "ft" in self.sensors
            else WrenchSample(np.zeros(3), np.zeros(3))
        )
        arm, hand, neck = r.arm_slice, r.gripper_slice, r.neck_slice
        return RobotState.build(
            t_s=float(d.time),
            q_arm_rad=q[arm],
            dq_arm_rad_s=d.qvel[self._vadr][arm],
            tau_arm_Nm=tau[arm],
            q_hand_rad=q[hand],
            tau_hand_Nm=tau[hand],
            q_neck=q[neck],
            ft_force_N=wrench.force_N,
            ft_torque_Nm=wrench.torque_Nm,
            tactile_N=tactile,
            ee_pos_m=ee_T[:3, 3],
            ee_quat_wxyz=matrix_to_quat_wxyz(ee_T[:3, :3]),
            arm_mode=self.controller.mode.value,
            estop=self._estop,
            q_arm_des_rad=self.controller.q_des,
            q_base=q[self._base_q],
            robot=r.name,
            joint_names=self._joint_names,
            safety=None if self.safety is None else self.safety.status().to_dict(),
            gripper_currents={
                n: float(f / max(fs, 1e-12))
                for n, f, fs in zip(
                    self._gripper_act_names,
                    d.actuator_force[self._gripper_act],
                    self._gripper_full_scale,
                    strict=True,
                )
            },
        )

    def _actuator_torques(self) -> FloatArray:
        """Each dof's actuator torque [N·m | N] (zero on a free base's unactuated dofs)."""
        if self._all_actuated:
            return self._d.actuator_force[self._act]
        tau = np.zeros(self.robot.nv)
        tau[self._tau_idx] = self._d.actuator_force[self._ctrl_idx]
        return tau

    def state(self) -> RobotState:
        """The current RobotState snapshot (built at most once per control period)."""
        with self.lock:
            if self._latest is None:
                self._latest = self._make_state()
            return self._latest

    # -- commands -----------------------------------------------------------------------------
    def hold(self) -> None:
        """Hold the arm where it is now (a no-op while the e-stop brake owns the arm)."""
        with self.lock:
            if self._estop:
                return
            arm = self.robot_spec.arm_slice
            self.controller.hold_arm(
                np.clip(self._measured_q()[arm], self.limits.q_lower[arm], self.limits.q_upper[arm])
            )

    def move_joints(
        self, q_arm_rad: FloatArray | list[float], waypoints: FloatArray | None = None
    ) -> JointTrajectory:
        """Start a smooth trajectory from the current arm pose through waypoints to q_arm_rad."""
        self._refuse_when_stopped()
        goal = np.asarray(q_arm_rad, dtype=float)
        arm = self.robot_spec.arm_slice
        self.limits.check_positions(self.robot_spec.arm.joints, goal)
        with self.lock:
            start = np.clip(
                self._measured_q()[arm], self.limits.q_lower[arm], self.limits.q_upper[arm]
            )
            pts = [start] + ([] if waypoints is None else list(np.atleast_2d(waypoints))) + [goal]
            traj = JointTrajectory(np.array(pts), self.limits.v_max[arm], self.limits.a_max[arm])
            self.controller.track(traj, self.now())
            return traj

    def execute_trajectory(self, traj: JointTrajectory) -> None:
        self._refuse_when_stopped()
        with self.lock:
            self.controller.track(traj, self.now())

    def trajectory_done(self) -> bool:
        return self.controller.trajectory_done(self.now())

    def set_hand(
        self,
        prox_rad: list[float] | FloatArray,
        spread_rad: float = 0.0,
        max_torque_scale: float = 1.0,
    ) -> None:
        """BarrettHand-like hands: proximal angles of fingers 1-3 (distal links follow at 1/3)
        and the spread. Other grippers use `gripper` (open, close, grasp)."""
        self._refuse_when_stopped()
        if not isinstance(self.gripper, BarrettHand):
            raise RobotError(
                f"robot {self.robot_spec.name!r} has no BarrettHand-like hand "
                f"(gripper: {self.robot_spec.gripper.kind if self.robot_spec.gripper else 'none'})"
            )
        prox = np.broadcast_to(np.asarray(prox_rad, dtype=float), (3,))
        with self.lock:
            self.gripper.set_fingers(prox, spread_rad, max_torque_scale)

    # -- GripperCommands (what the World's `gripper` drives) --------------------------------
    def command_gripper(self, target: FloatArray, max_torque_scale: float) -> None:
        self._refuse_when_stopped()
        with self.lock:
            self.controller.set_gripper(target, max_torque_scale)

    def gripper_joint_state(self) -> tuple[FloatArray, FloatArray]:
        s = self.state()
        return s.q_hand_rad.copy(), s.tau_hand_Nm.copy()

    def command_gripper_actuators(self, controls: FloatArray) -> None:
        """Controls of the gripper's own actuators (`GripperSpec.actuators` order), held until
        the next command; each is clipped to its MJCF ctrlrange."""
        self._refuse_when_stopped()
        u = np.asarray(controls, dtype=float)
        if u.shape != self._gripper_ctrl.shape or not np.all(np.isfinite(u)):
            raise RobotError(
                f"expected {self._gripper_ctrl.size} finite gripper actuator controls, "
                f"got {u.tolist()}"
            )
        lo, hi = self._m.actuator_ctrlrange[self._gripper_act].T
        with self.lock:
            self._gripper_ctrl = np.clip(u, lo, hi)

    def gripper_actuator_forces(self) -> FloatArray:
        """What the gripper's own actuators exert now [N·m | N]: motor current times the torque
        constant for a motor, the belt drives' torques."""
        with self.lock:
            return self._d.actuator_force[self._gripper_act].copy()

    def set_neck(self, q_neck: list[float] | FloatArray) -> None:
        self._refuse_when_stopped()
        with self.lock:
            self.controller.set_neck(np.asarray(q_neck, dtype=float))

    def set_base(self, q_base: list[float] | FloatArray) -> None:
        """Pose (x [m], y [m], yaw [rad], fork lift [m]) a planar base servos to (a drive
        there stands still at that pose, its odometry re-started there)."""
        self._refuse_when_stopped()
        with self.lock:
            q = np.asarray(q_base, dtype=float)
            self.controller.set_base(q)
            if self.base_drive is not None:
                self.base_drive.teleport(q[:3], float(q[3]) if q.size > 3 else None)

    def teleport_base(self, q_base: list[float] | FloatArray) -> None:
        """Put a planar base at (x [m], y [m], yaw [rad][, fork lift [m]]) at rest, at once (a
        test or a bench staging a scene; the servo and the drive hold it there)."""
        self._refuse_when_stopped()
        q = np.asarray(q_base, dtype=float).reshape(-1)
        base = self.robot_spec.base_slice
        n = base.stop - base.start
        if self.robot_spec.base is None or q.size not in (3, n) or not np.all(np.isfinite(q)):
            raise LimitError(f"teleport_base needs 3 or {n} finite numbers, got {q_base!r}")
        with self.lock:
            full = self._d.qpos[self._qadr[self._base_q]].copy()
            full[: q.size] = q
            self.controller.set_base(full)
            self._d.qpos[self._qadr[self._base_q]] = full
            self._d.qvel[self._vadr[self._base_q]] = 0.0
            if self.base_drive is not None:
                self.base_drive.teleport(full[:3], float(full[3]) if n > 3 else None)
            mujoco.mj_forward(self._m, self._d)
            self._latest = None

    def drive_base(self, speed_m_s: float, steer_rad: float) -> None:
        """Command the forklift's drive: speed [m/s] (negative: reverse, toward the forks) and
        steering angle [rad]; the drive follows within its rate limits (robot.navigation)."""
        self._refuse_when_stopped()
        if self.base_drive is None:
            raise LimitError(f"robot {self.robot_spec.name!r} has no drive")
        with self.lock:
            self.base_drive.command(speed_m_s, steer_rad)

    def set_fork_lift(self, height_m: float) -> None:
        """Fork lift height [m] the forks move to at the lift's speed."""
        self._refuse_when_stopped()
        if self.base_drive is None:
            raise LimitError(f"robot {self.robot_spec.name!r} has no fork lift")
        with self.lock:
            self.base_drive.set_lift(height_m)

    def true_base_pose(self) -> FloatArray:
        """Ground-truth base pose (x [m], y [m], yaw [rad]) from the planar joints (judges)."""
        with self.lock:
            return self._d.qpos[self._qadr[self._base_q[:3]]].copy()

    def true_fork_lift_m(self) -> float:
        with self.lock:
            return float(self._d.qpos[self._qadr[self._base_q[3]]])

    # -- commands for controller leaves (velocity servoing) ---------------------------------
    def set_arm_velocity(
        self,
        qd_arm_rad_s: FloatArray,
        q_arm_rad: FloatArray | None = None,
        stiffness_scale: FloatArray | None = None,
    ) -> None:
        """Servo the arm to a joint velocity from the measured q (resolved-rate control)."""
        self._refuse_when_stopped()
        with self.lock:
            self.controller.set_arm_velocity(qd_arm_rad_s, q_arm_rad, stiffness_scale)

    def hold_reference(self) -> None:
        """Hold the arm at the controller's current hold reference (not the measured pose)."""
        with self.lock:
            if not self._estop:
                self.controller.hold_arm(self.controller.q_hold)

    @property
    def arm_mode(self) -> str:
        """The arm controller's mode: hold, impedance, track, velocity or brake."""
        return str(self.controller.mode.value)

    def _refuse_when_stopped(self) -> None:
        if self._estop:
            raise RobotError("e-stop is latched: release it before commanding motion")

    @property
    def estopped(self) -> bool:
        return self._estop

    def safety_status(self) -> SafetyStatus | None:
        """The safety layer's latest decision (fields, state, limits, reasons); None for a
        robot without one (no forklift drive)."""
        return None if self.safety is None else self.safety.status()

    def set_person_tracks(self, xy_world_m: FloatArray | list[list[float]]) -> None:
        """People another sensor tracks (world (x, y) [m]) for the safety layer's arm limit,
        valid for `robot.safety.TRACK_TTL_S`; a LimitError on a robot without the layer."""
        if self.safety is None:
            raise LimitError(f"robot {self.robot_spec.name!r} has no safety layer")
        with self.lock:
            self.safety.set_person_tracks(xy_world_m, self.now())

    def estop(self) -> None:
        """Latch the e-stop: brake every joint to rest and refuse motion until release()."""
        with self.lock:
            self._estop = True
            self.controller.brake()
            self._latest = None

    def release(self) -> None:
        """Release the e-stop latch; the arm holds where it stopped."""
        with self.lock:
            self._estop = False
            neck = self.robot_spec.neck_slice
            if self.robot_spec.neck is not None:
                self.controller.set_neck(
                    np.clip(
                        self._measured_q()[neck],
                        self.limits.q_lower[neck],
                        self.limits.q_upper[neck],
                    )
                )
            self.hold()
            self._latest = None

    # -- ground truth and sensors ------------------------------------------------------------------
    def object_pose(self, name: str) -> tuple[FloatArray, FloatArray]:
        """True position [m] and orientation (w, x, y, z) of a scene object."""
        if name not in self._obj_bodies:
            raise UnknownNameError("object", name, self._obj_bodies)
        b = self._obj_bodies[name]
        with self.lock:
            return self._d.xpos[b].copy(), self._d.xquat[b].copy()

    def body_pose(self, name: str) -> FloatArray:
        """True T_world_body of any body (fixtures such as target_paper included)."""
        bid = body_id(self._m, name)
        with self.lock:
            return make_transform(self._d.xmat[bid].reshape(3, 3).copy(), self._d.xpos[bid].copy())

    @property
    def fixtures(self) -> dict[str, Fixture]:
        """This episode's articulated fixtures by name (a copy of the mapping; the fixtures are
        the World's: read their state through `fixture_state`)."""
        return dict(self._fixtures)

    def fixture_state(self, name: str) -> dict[str, Any]:
        """Ground truth of one fixture (JSON-able), e.g. the stapler's staples driven."""
        if name not in self._fixtures:
            raise UnknownNameError(f"fixture in scene {self.scene!r}", name, self._fixtures)
        with self.lock:
            return self._fixtures[name].state(self._d)

    def apply_external_force(
        self,
        body: str,
        force_world_N: FloatArray | list[float],
        point_world_m: FloatArray | list[float] | None = None,
    ) -> None:
        """Push a body with a world-frame force [N] at a world point (by default its centre of
        mass), held on every step until changed; zeros release it. For tests and disturbance
        trials (a fixture driven by hand, a shove), never for a task: tasks act through the
        robot."""
        bid = body_id(self._m, body)
        f = np.asarray(force_world_N, dtype=float)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            raise RobotError(f"expected a finite 3-vector force [N], got {f.tolist()}")
        with self.lock:
            p = self._d.xipos[bid] if point_world_m is None else np.asarray(point_world_m, float)
            if p.shape != (3,) or not np.all(np.isfinite(p)):
                raise RobotError(f"expected a finite 3-vector point [m], got {p.tolist()}")
            # xfrc_applied acts at the body's centre of mass: move the force's torque there.
            r = p - self._d.xipos[bid]
            torque = np.array(
                [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]]
            )
            self._d.xfrc_applied[bid] = np.concatenate([f, torque])

    def object_mass_kg(self, name: str) -> float:
        """Mass of a scene object this episode (with the realism preset's mass spread)."""
        if name not in self._obj_bodies:
            raise UnknownNameError("object", name, self._obj_bodies)
        return float(self._m.body_subtreemass[self._obj_bodies[name]])

    def objects_info(self) -> list[ObjectInfo]:
        out = []
        for name in self.objects:
            p, q = self.object_pose(name)
            out.append(ObjectInfo(name, p, q, self._sizes[name]))
        return out

    def surface(self, name: str | None = None) -> SupportSurface:
        """A support surface of the scene (its first, the work surface, by default), from the
        compiled model: an axis-aligned box geom's top face in world coordinates."""
        surfaces = self.scene_spec.surfaces
        if name is None:
            if not surfaces:
                raise ConfigurationError(f"scene {self.scene!r} declares no support surface")
            name = surfaces[0]
        elif name not in surfaces:
            raise UnknownNameError("surface", name, surfaces)
        g = geom_id(self._m, name)
        with self.lock:
            R = self._d.geom_xmat[g].reshape(3, 3)
            c = self._d.geom_xpos[g].copy()
        half = np.abs(R) @ self._m.geom_size[g]
        return SupportSurface(
            name,
            (float(c[0]), float(c[1])),
            (float(half[0]), float(half[1])),
            float(c[2] + half[2]),
        )

    def table_height_m(self) -> float:
        """Height [m] of the work surface's top (the scene's first support surface)."""
        return self.surface().top_z_m

    def true_joint_positions(self) -> FloatArray:
        """Ground-truth joint positions (no encoder offsets), for tests and success checks."""
        return self._d.qpos[self._qadr].copy()

    def joint_velocities(self) -> FloatArray:
        return self._d.qvel[self._vadr].copy()

    def true_ee_pose(self) -> FloatArray:
        sid = site_id(self._m, self.robot_spec.ee_site)
        return make_transform(
            self._d.site_xmat[sid].reshape(3, 3).copy(), self._d.site_xpos[sid].copy()
        )

    def site_pose(self, site: str) -> FloatArray:
        sid = site_id(self._m, site)
        return make_transform(
            self._d.site_xmat[sid].reshape(3, 3).copy(), self._d.site_xpos[sid].copy()
        )

    def T_world_camera(self, camera: str, believed: bool = True) -> FloatArray:
        """Camera pose: `believed` applies this episode's extrinsic calibration error."""
        assert self.cameras is not None
        with self.lock:
            T = self.cameras.T_world_cam(self._d, camera)
        return T @ self.errors.T_cam_believed_cam if believed else T

    def render_rgb(self, camera: str) -> NDArray[np.uint8]:
        assert self.cameras is not None
        self.cameras.spec(camera)
        with self.lock:
            return self.cameras.render_rgb(self._d, camera)

    def depth_image(self, camera: str = "tof", noisy: bool = True) -> NDArray[np.float32]:
        """z-depth image [m]; with `noisy` the realism preset's noise and dropout are applied."""
        assert self.cameras is not None
        self.cameras.spec(camera)
        with self.lock:
            depth = self.cameras.render_depth(self._d, camera)
        return apply_depth_noise(depth, self._realism, self._noise_rng) if noisy else depth

    def point_cloud(
        self, camera: str = "tof", noisy: bool = True, believed: bool = True
    ) -> FloatArray:
        """World-frame N×3 points seen by a depth camera, through the believed extrinsics."""
        assert self.cameras is not None
        depth = self.depth_image(camera, noisy)
        return depth_to_points(
            depth, self.cameras.intrinsics(camera), self.T_world_camera(camera, believed)
        )

    def home_configuration(self) -> FloatArray:
        return self._home_q[self.robot_spec.arm_slice].copy()

    @property
    def gl_available(self) -> bool:
        return bool(self._use_gl)

    def contact_force_between(self, body_a: str, body_b: str) -> float:
        """Total normal contact force [N] between two bodies (ground truth, for task checks)."""
        m, d = self._m, self._d
        ia, ib = body_id(m, body_a), body_id(m, body_b)
        total = 0.0
        f = np.zeros(6)
        with self.lock:
            for i in range(d.ncon):
                c = d.contact[i]
                pair = {m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]}
                if pair == {ia, ib}:
                    mujoco.mj_contactForce(m, d, i, f)
                    total += abs(f[0])
        return total


def _qpos_addresses(model: mujoco.MjModel, joints: tuple[str, ...]) -> NDArray[np.int_]:
    """qpos indices of the joints, in order (a free joint contributes its 7 numbers)."""
    return _addresses(model, joints, model.jnt_qposadr, 7)


def _qvel_addresses(model: mujoco.MjModel, joints: tuple[str, ...]) -> NDArray[np.int_]:
    """qvel indices of the joints, in order (a free joint contributes its 6 dofs)."""
    return _addresses(model, joints, model.jnt_dofadr, 6)


def _addresses(
    model: mujoco.MjModel, joints: tuple[str, ...], start: NDArray[np.int_], n_free: int
) -> NDArray[np.int_]:
    out: list[int] = []
    for name in joints:
        j = joint_id(model, name)
        n = n_free if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE else 1
        out.extend(range(start[j], start[j] + n))
    return np.array(out, dtype=int)
