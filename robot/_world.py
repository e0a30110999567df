"""The World: owns MuJoCo's model and data, steps physics and control, publishes RobotState.

Per control period, in this order: (1) measure joints (with this episode's encoder offsets),
(2) the controller computes torques, (3) the lowest layer clamps them into the actuators,
(4) physics advances `control_period_s / dt` steps with the torques held. Nothing else in
bartop touches MjData; everything reads RobotState snapshots or calls the methods below.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from ._assets import (
    ARM_JOINTS,
    EE_SITE,
    HAND_JOINTS,
    NECK_JOINTS,
    ROBOT_JOINTS,
    ROBOT_XML,
    SCENES,
    TABLE_GEOM,
    TACTILE_CELLS,
    TACTILE_PADS,
)
from ._control import ARM, HAND, NECK, JointLimits, RobotController
from ._errors import ConfigurationError, RobotError, UnknownNameError
from ._geometry import GeomSpec, scene_geoms
from ._kinematics import RobotModel
from ._realism import EpisodeErrors, Realism, draw_episode_errors, realism_preset
from ._scene import compile_scene, place_objects, scene_objects
from ._seeds import check_seed
from ._sensors import CameraRig, apply_depth_noise, camera_spec, depth_to_points
from ._spatial import FloatArray, make_transform, matrix_to_quat_wxyz
from ._state import RobotState
from ._trajectory import JointTrajectory

# Joint speed limits [rad/s | m/s] and trajectory accelerations, per ROBOT_JOINTS block.
ARM_V_MAX = np.array([2.0, 2.0, 2.5, 2.5, 3.0, 3.0, 3.0])
ARM_A_MAX = np.array([4.0, 4.0, 6.0, 6.0, 8.0, 8.0, 8.0])
HAND_V_MAX = np.full(len(HAND_JOINTS), 4.0)
NECK_V_MAX = np.array([2.0, 2.0, 0.3, 2.0])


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
    """A simulated ARM-S robot in a scene. Not thread-safe by design except via `lock`."""

    def __init__(
        self,
        scene: str = "bench",
        seed: int = 0,
        realism: str | Realism = "ideal",
        control_period_s: float = 0.002,
        objects: list[str] | tuple[str, ...] | None = None,
        use_gl: bool | None = None,
    ) -> None:
        self.lock = threading.RLock()
        self.robot = RobotModel(ROBOT_XML)
        self._use_gl = use_gl
        self._realism = realism_preset(realism)
        self._control_period_s = float(control_period_s)
        self._home_q = self._read_home()
        self.cameras: CameraRig | None = None
        self._build(scene, check_seed(seed), None if objects is None else tuple(objects))

    # -- construction -------------------------------------------------------------------------
    @staticmethod
    def _read_home() -> FloatArray:
        m = mujoco.MjModel.from_xml_path(str(ROBOT_XML))
        d = mujoco.MjData(m)
        kid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home")
        if kid >= 0:
            mujoco.mj_resetDataKeyframe(m, d, kid)
        adr = [
            m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in ROBOT_JOINTS
        ]
        return d.qpos[adr].copy()

    def _build(self, scene: str, seed: int, objects: tuple[str, ...] | None) -> None:
        """Build everything into locals first, so a bad argument leaves the world unchanged."""
        if scene not in SCENES:
            raise UnknownNameError("scene", scene, SCENES)
        available = scene_objects(scene)
        if objects is not None:
            for o in objects:
                if o not in available:
                    raise UnknownNameError("object", o, available)
            objects = tuple(o for o in available if o in objects)
        else:
            objects = available
        model = compile_scene(scene, objects)
        steps = self._control_period_s / model.opt.timestep
        if self._control_period_s <= 0 or abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise ConfigurationError(
                f"control period {self._control_period_s} s must be a positive integer multiple "
                f"of the physics step {model.opt.timestep} s"
            )
        data = mujoco.MjData(model)
        rng = np.random.default_rng(seed)
        jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ROBOT_JOINTS]
        if min(jid) < 0:
            raise ConfigurationError("scene MJCF lacks robot joints")
        qadr = model.jnt_qposadr[jid]
        vadr = model.jnt_dofadr[jid]
        act = np.full(len(ROBOT_JOINTS), -1)
        for a in range(model.nu):
            j = model.actuator_trnid[a, 0]
            if j in jid:
                act[jid.index(j)] = a
        if np.any(act < 0):
            missing = [ROBOT_JOINTS[i] for i in np.nonzero(act < 0)[0]]
            raise ConfigurationError(f"no actuator drives joints {missing}")
        obj_bodies = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, o) for o in objects]
        obj_geoms = np.array(
            [g for g in range(model.ngeom) if model.geom_bodyid[g] in obj_bodies], dtype=int
        )
        errors = draw_episode_errors(
            self._realism, rng, len(ROBOT_JOINTS), len(obj_geoms), len(objects)
        )
        model.geom_friction[obj_geoms, 0] *= errors.friction_scale
        for i, b in enumerate(obj_bodies):
            model.body_mass[b] *= errors.mass_scale[i]
            model.body_inertia[b] *= errors.mass_scale[i]
        mujoco.mj_forward(model, data)
        sizes = {}
        for o, b in zip(objects, obj_bodies, strict=True):
            sizes[o] = self._body_extent(model, data, b)
        placements = place_objects(model, data, objects, rng, self._realism.randomize_objects)
        for p, b in zip(placements, obj_bodies, strict=True):
            j = model.body_jntadr[b]
            a = model.jnt_qposadr[j]
            data.qpos[a : a + 3] = p.pos_m
            data.qpos[a + 3 : a + 7] = p.quat_wxyz
        data.qpos[qadr] = self._home_q
        mujoco.mj_forward(model, data)

        lim_lo = model.jnt_range[jid, 0].copy()
        lim_hi = model.jnt_range[jid, 1].copy()
        tau_max = np.abs(model.actuator_ctrlrange[act, 1]) * np.abs(model.actuator_gear[act, 0])
        limits = JointLimits(
            q_lower=lim_lo,
            q_upper=lim_hi,
            v_max=np.concatenate([ARM_V_MAX, HAND_V_MAX, NECK_V_MAX]),
            a_max=np.concatenate([ARM_A_MAX, np.full(len(HAND_JOINTS) + len(NECK_JOINTS), 8.0)]),
            tau_max=tau_max,
        )
        controller = RobotController(self.robot, limits, model.dof_damping[vadr].copy())
        q_meas = data.qpos[qadr] + errors.encoder_offsets_rad
        controller.hold_arm(np.clip(q_meas[ARM], lim_lo[ARM], lim_hi[ARM]))
        controller.set_neck(np.clip(self._home_q[NECK], lim_lo[NECK], lim_hi[NECK]))
        controller.set_hand(self._home_q[HAND][[1, 4, 6]], float(self._home_q[HAND][0]))
        sens = self._sensor_addresses(model)

        with self.lock:  # commit: nothing above touched self's simulation state
            if self.cameras is not None:
                self.cameras.close()
            self.scene, self.seed, self.objects = scene, seed, objects
            self._m, self._d, self._rng = model, data, rng
            self._noise_rng = np.random.default_rng([seed, 1])
            self.errors: EpisodeErrors = errors
            self._qadr, self._vadr, self._act = qadr, vadr, act
            self._obj_bodies = dict(zip(objects, obj_bodies, strict=True))
            self._sizes = sizes
            self.limits, self.controller = limits, controller
            self._substeps = round(steps)
            self._sens = sens
            self._estop = False
            self.cameras = CameraRig(model, use_gl=self._use_gl)
            self._use_gl = self.cameras.use_gl
            self._latest: RobotState | None = self._make_state()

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

    @staticmethod
    def _sensor_addresses(model: mujoco.MjModel) -> dict[str, NDArray[np.int_]]:
        def adr(name: str) -> NDArray[np.int_]:
            sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
            if sid < 0:
                raise ConfigurationError(f"robot MJCF lacks sensor {name!r}")
            a, n = model.sensor_adr[sid], model.sensor_dim[sid]
            return np.arange(a, a + n)

        out = {"ft_force": adr("ft_force"), "ft_torque": adr("ft_torque")}
        for pad in TACTILE_PADS:
            out[pad] = np.concatenate([adr(f"tactile_{pad}_{i:02d}") for i in range(TACTILE_CELLS)])
        return out

    def reset(
        self,
        scene: str | None = None,
        seed: int | None = None,
        objects: list[str] | tuple[str, ...] | None = None,
    ) -> None:
        """Start a new episode; on bad input raise and leave the current episode as it was."""
        self._build(
            scene or self.scene,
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
        """Advance n control periods of physics and control."""
        m, d, ctrl = self._m, self._d, self.controller
        with self.lock:
            for _ in range(n_control):
                q = d.qpos[self._qadr] + self.errors.encoder_offsets_rad
                v = d.qvel[self._vadr]
                d.ctrl[self._act] = ctrl.compute(d.time, q, v)
                mujoco.mj_step(m, d, self._substeps)
            self._latest = None

    def run_for(self, seconds: float) -> None:
        """Advance simulated time by `seconds` (rounded to whole control periods)."""
        self.step(max(round(seconds / self._control_period_s), 0))

    # -- state ------------------------------------------------------------------------------
    def _measured_q(self) -> FloatArray:
        return self._d.qpos[self._qadr] + self.errors.encoder_offsets_rad

    def _make_state(self) -> RobotState:
        d, s, r = self._d, self._sens, self._realism
        rng = self._noise_rng
        q = self._measured_q()
        ee_T = self.robot.frame_pose(q, EE_SITE)
        tau = d.actuator_force[self._act]
        tactile = {}
        for pad in TACTILE_PADS:
            cells = d.sensordata[s[pad]].copy()
            if r.tactile_noise_N > 0:
                cells = np.maximum(cells + rng.normal(0, r.tactile_noise_N, cells.shape), 0.0)
            tactile[pad] = cells
        # MuJoCo reports what the wrist exerts on the sensor body; we publish the reaction,
        # what the hand (and anything it holds) exerts on the wrist, as a real F/T sensor reads.
        force = -d.sensordata[s["ft_force"]]
        torque = -d.sensordata[s["ft_torque"]]
        if r.ft_noise_N > 0:
            force = force + rng.normal(0, r.ft_noise_N, 3)
        if r.ft_noise_Nm > 0:
            torque = torque + rng.normal(0, r.ft_noise_Nm, 3)
        return RobotState.build(
            t_s=float(d.time),
            q_arm_rad=q[ARM],
            dq_arm_rad_s=d.qvel[self._vadr][ARM],
            tau_arm_Nm=tau[ARM],
            q_hand_rad=q[HAND],
            tau_hand_Nm=tau[HAND],
            q_neck=q[NECK],
            ft_force_N=force,
            ft_torque_Nm=torque,
            tactile_N=tactile,
            ee_pos_m=ee_T[:3, 3],
            ee_quat_wxyz=matrix_to_quat_wxyz(ee_T[:3, :3]),
            arm_mode=self.controller.mode.value,
            estop=self._estop,
            q_arm_des_rad=self.controller.q_des,
        )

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
            self.controller.hold_arm(
                np.clip(self._measured_q()[ARM], self.limits.q_lower[ARM], self.limits.q_upper[ARM])
            )

    def move_joints(
        self, q_arm_rad: FloatArray | list[float], waypoints: FloatArray | None = None
    ) -> JointTrajectory:
        """Start a smooth trajectory from the current arm pose through waypoints to q_arm_rad."""
        self._refuse_when_stopped()
        goal = np.asarray(q_arm_rad, dtype=float)
        self.limits.check_positions(ARM_JOINTS, goal)
        with self.lock:
            start = np.clip(
                self._measured_q()[ARM], self.limits.q_lower[ARM], self.limits.q_upper[ARM]
            )
            pts = [start] + ([] if waypoints is None else list(np.atleast_2d(waypoints))) + [goal]
            traj = JointTrajectory(np.array(pts), self.limits.v_max[ARM], self.limits.a_max[ARM])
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
        """Finger proximal angles for fingers 1-3 (distal links follow at 1/3) and spread."""
        self._refuse_when_stopped()
        prox = np.broadcast_to(np.asarray(prox_rad, dtype=float), (3,))
        with self.lock:
            self.controller.set_hand(prox, spread_rad, max_torque_scale)

    def set_neck(self, q_neck: list[float] | FloatArray) -> None:
        self._refuse_when_stopped()
        with self.lock:
            self.controller.set_neck(np.asarray(q_neck, dtype=float))

    def _refuse_when_stopped(self) -> None:
        if self._estop:
            raise RobotError("e-stop is latched: release it before commanding motion")

    @property
    def estopped(self) -> bool:
        return self._estop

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
            self.controller.set_neck(
                np.clip(
                    self._measured_q()[NECK], self.limits.q_lower[NECK], self.limits.q_upper[NECK]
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
        bid = mujoco.mj_name2id(self._m, mujoco.mjtObj.mjOBJ_BODY, name)
        if bid < 0:
            names = [self._m.body(i).name for i in range(1, self._m.nbody)]
            raise UnknownNameError("body", name, names)
        with self.lock:
            return make_transform(self._d.xmat[bid].reshape(3, 3).copy(), self._d.xpos[bid].copy())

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

    def table_height_m(self) -> float:
        g = mujoco.mj_name2id(self._m, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
        return float(self._d.geom_xpos[g, 2] + self._m.geom_size[g, 2])

    def true_joint_positions(self) -> FloatArray:
        """Ground-truth joint positions (no encoder offsets), for tests and success checks."""
        return self._d.qpos[self._qadr].copy()

    def joint_velocities(self) -> FloatArray:
        return self._d.qvel[self._vadr].copy()

    def true_ee_pose(self) -> FloatArray:
        sid = mujoco.mj_name2id(self._m, mujoco.mjtObj.mjOBJ_SITE, EE_SITE)
        return make_transform(
            self._d.site_xmat[sid].reshape(3, 3).copy(), self._d.site_xpos[sid].copy()
        )

    def site_pose(self, site: str) -> FloatArray:
        sid = mujoco.mj_name2id(self._m, mujoco.mjtObj.mjOBJ_SITE, site)
        if sid < 0:
            raise UnknownNameError(
                "site", site, [self._m.site(i).name for i in range(self._m.nsite)]
            )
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
        camera_spec(camera)
        with self.lock:
            return self.cameras.render_rgb(self._d, camera)

    def depth_image(self, camera: str = "tof", noisy: bool = True) -> NDArray[np.float32]:
        """z-depth image [m]; with `noisy` the realism preset's noise and dropout are applied."""
        assert self.cameras is not None
        camera_spec(camera)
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
        return self._home_q[ARM].copy()

    @property
    def gl_available(self) -> bool:
        return bool(self._use_gl)

    def contact_force_between(self, body_a: str, body_b: str) -> float:
        """Total normal contact force [N] between two bodies (ground truth, for task checks)."""
        m, d = self._m, self._d
        ia = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body_a)
        ib = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body_b)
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
