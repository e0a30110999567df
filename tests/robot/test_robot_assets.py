"""The robot and scene assets, for every robot in `robot.ROBOTS` and scene in `robot.SCENES` plus
the test robots and scene of tests/robot/assets: the MJCF parses in MuJoCo and pinocchio, every
name a spec gives exists, the arm holds a payload against gravity, the cameras see the work
surface and not their own neck, F/T and tactile sensors read what they carry and touch, the robot
holds still, objects rest and pushed objects stop. Names and limits come from the specs; a check a
robot lacks the parts for is skipped by its spec. pinocchio-vs-MuJoCo kinematics and dynamics are
tests/robot/test_robot_kinematics.py's."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from robot import ROBOTS, SCENES, RobotModel, RobotSpec, SceneSpec
from robot._scene import compile_scene

OBJ = mujoco.mjtObj
FREE = mujoco.mjtJoint.mjJNT_FREE
VISIBLE_GROUPS = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)  # what the cameras render
# Every arm is sized to hold its hand and a 2 kg object in any pose (arms_robot.xml sizes the
# WAM's torque limits for it); no scene may hold an object its robot cannot lift.
PAYLOAD_KG = 2.0
STEREO_PAIR = ("stereo_left", "stereo_right")
STEREO_BASELINE_M = 0.12  # the ARM-S head's stereo pair (arms_robot.xml)
# At home, a depth camera sees at least this share of the work surface the arm can reach (the
# rest is beyond the image edge: the neck turns the head there).
MIN_SURFACE_IN_VIEW = 0.85

ROBOT_IDS = [*ROBOTS, "mini_arm", "mini_arm_free"]
SCENE_IDS = [*SCENES, "mini"]
_TEST_FIXTURES = {
    "mini_arm": "mini_robot",
    "mini_arm_free": "mini_free_robot",
    "mini": "mini_scene",
}


@pytest.fixture(scope="module", params=ROBOT_IDS)
def spec(request: pytest.FixtureRequest) -> RobotSpec:
    if request.param in ROBOTS:
        return ROBOTS[request.param]
    return request.getfixturevalue(_TEST_FIXTURES[request.param])


@pytest.fixture(scope="module", params=SCENE_IDS)
def scene(request: pytest.FixtureRequest) -> SceneSpec:
    if request.param in SCENES:
        return SCENES[request.param]
    return request.getfixturevalue(_TEST_FIXTURES[request.param])


# -- helpers ---------------------------------------------------------------------------------
@cache
def _robot_model(mjcf: Path) -> mujoco.MjModel:
    """A robot's own MJCF compiled once per session; tests only read it (each makes its MjData)."""
    return mujoco.MjModel.from_xml_path(str(mjcf))


def _id(m: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(m, obj, name)
    kind = obj.name.removeprefix("mjOBJ_").lower()
    model = m.names[: m.names.index(b"\0")].decode()
    assert i >= 0, f"model {model!r} has no {kind} named {name!r}"
    return i


def _names(m: mujoco.MjModel, obj: mujoco.mjtObj, n: int) -> list[str]:
    return [mujoco.mj_id2name(m, obj, i) or "" for i in range(n)]


def _addresses(m: mujoco.MjModel, joints: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """qpos and dof addresses of the named joints in `m` (a free joint: 7 and 6 of them)."""
    qadr: list[int] = []
    vadr: list[int] = []
    for name in joints:
        j = _id(m, OBJ.mjOBJ_JOINT, name)
        free = m.jnt_type[j] == FREE
        qadr += range(m.jnt_qposadr[j], m.jnt_qposadr[j] + (7 if free else 1))
        vadr += range(m.jnt_dofadr[j], m.jnt_dofadr[j] + (6 if free else 1))
    return np.array(qadr), np.array(vadr)


def _robot_at_home(spec: RobotSpec) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The robot alone at its home keyframe."""
    m = _robot_model(spec.mjcf)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, _id(m, OBJ.mjOBJ_KEY, spec.home_key))
    mujoco.mj_forward(m, d)
    return m, d


def _home_qpos(spec: RobotSpec) -> np.ndarray:
    """The robot's home pose in the spec's joint order."""
    m, d = _robot_at_home(spec)
    return d.qpos[_addresses(m, spec.joints)[0]].copy()


def _scene_at_home(
    scene: SceneSpec, objects: tuple[str, ...] | None = None
) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The composed scene with its robot at home and objects at their nominal poses. Island
    sleep is off: a slowly creeping object must show its creep, not fall asleep."""
    m = compile_scene(scene, objects)
    m.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    d = mujoco.MjData(m)
    d.qpos[_addresses(m, scene.robot.joints)[0]] = _home_qpos(scene.robot)
    mujoco.mj_forward(m, d)
    return m, d


def _robot_bodies(m: mujoco.MjModel, spec: RobotSpec) -> set[int]:
    """Bodies of the robot's kinematic trees (those holding its joints) in a composed model."""
    roots = {m.body_rootid[m.jnt_bodyid[_id(m, OBJ.mjOBJ_JOINT, j)]] for j in spec.joints}
    return {b for b in range(1, m.nbody) if m.body_rootid[b] in roots}


def _ancestors(m: mujoco.MjModel, body: int) -> set[int]:
    """The bodies a body hangs from, up to (not including) the world."""
    out = set()
    while (body := int(m.body_parentid[body])) > 0:
        out.add(body)
    return out


def _hold(
    m: mujoco.MjModel, d: mujoco.MjData, qadr: np.ndarray, vadr: np.ndarray, q_ref: np.ndarray
) -> None:
    """Gravity compensation plus a stiff PD about q_ref on the robot's 1-DOF joints (a test
    harness, not the product's controller). Gains scale with the joint-space inertia diagonal
    (30 rad/s, critically damped) so the explicit force stays stable on light links at 2 ms."""
    w = 30.0
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    mii = np.diag(M)[vadr]
    d.qfrc_applied[:] = 0.0
    d.qfrc_applied[vadr] = d.qfrc_bias[vadr] + mii * (
        w * w * (q_ref - d.qpos[qadr]) - 2 * w * d.qvel[vadr]
    )


def _camera_rays(m: mujoco.MjModel, d: mujoco.MjData, cam: int, w: int, h: int) -> np.ndarray:
    """World-frame rays through a w x h grid of pixel centres, camera-frame z = -1."""
    f = 0.5 * h / np.tan(np.deg2rad(m.cam_fovy[cam]) / 2)
    u, v = np.meshgrid(np.arange(w) + 0.5 - w / 2, np.arange(h) + 0.5 - h / 2)
    rays_cam = np.stack([u / f, -v / f, -np.ones_like(u)], -1).reshape(-1, 3)
    return rays_cam @ d.cam_xmat[cam].reshape(3, 3).T


def _in_image(
    m: mujoco.MjModel, d: mujoco.MjData, cam: int, w: int, h: int, P_world: np.ndarray
) -> np.ndarray:
    """Which world points project inside the camera's w x h image (in front of it)."""
    f = 0.5 * h / np.tan(np.deg2rad(m.cam_fovy[cam]) / 2)
    pc = (P_world - d.cam_xpos[cam]) @ d.cam_xmat[cam].reshape(3, 3)  # looks along -z, y up
    with np.errstate(divide="ignore", invalid="ignore"):
        u = w / 2 + f * pc[:, 0] / -pc[:, 2]
        v = h / 2 - f * pc[:, 1] / -pc[:, 2]
    return (pc[:, 2] < 0) & (u >= 0) & (u < w) & (v >= 0) & (v < h)


# -- robots ----------------------------------------------------------------------------------
def test_mjcf_parses_in_mujoco_and_pinocchio_alike(spec: RobotSpec) -> None:
    """Both engines read the same joints, and the same armature on every dof."""
    m = _robot_model(spec.mjcf)
    pm = pin.buildModelFromMJCF(str(spec.mjcf))
    assert sorted(pm.names[1:]) == sorted(_names(m, OBJ.mjOBJ_JOINT, m.njnt))
    for name in spec.joints:
        j = pm.joints[pm.getJointId(name)]
        _, vadr = _addresses(m, (name,))
        armature = pm.armature[j.idx_v : j.idx_v + j.nv]
        assert np.allclose(armature, m.dof_armature[vadr], atol=1e-12), name


def test_every_name_the_spec_gives_exists_in_the_mjcf(spec: RobotSpec) -> None:
    m = _robot_model(spec.mjcf)
    # The spec's joint groups are all of the MJCF's joints, each driven by one joint actuator
    # but a free base and a gripper that names its own actuators (then those exist).
    assert sorted(spec.joints) == sorted(_names(m, OBJ.mjOBJ_JOINT, m.njnt))
    own = spec.gripper is not None and bool(spec.gripper.actuators)
    passive = set(spec.gripper.group.joints) if own and spec.gripper else set()
    for name in spec.joints:
        j = _id(m, OBJ.mjOBJ_JOINT, name)
        drives = [
            a
            for a in range(m.nu)
            if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and m.actuator_trnid[a, 0] == j
        ]
        if name in passive:
            assert len(drives) <= 1, (name, drives)
        else:
            assert len(drives) == (0 if m.jnt_type[j] == FREE else 1), (name, drives)
    if own and spec.gripper is not None:
        for a in spec.gripper.actuators:
            _id(m, OBJ.mjOBJ_ACTUATOR, a)
    if spec.base is not None:
        kinds = [int(m.jnt_type[_id(m, OBJ.mjOBJ_JOINT, j)]) for j in spec.base.group.joints]
        T = mujoco.mjtJoint
        expected = {"planar": [T.mjJNT_SLIDE, T.mjJNT_SLIDE, T.mjJNT_HINGE], "free": [FREE]}
        n = len(expected[spec.base.kind])  # a planar base may carry more axes (a fork lift)
        assert kinds[:n] == [int(k) for k in expected[spec.base.kind]], spec.base
    sites = [spec.ee_site, spec.grasp_site, *spec.microphones]
    sites += [spec.ft.site] if spec.ft is not None else []
    for name in (s for s in sites if s is not None):
        _id(m, OBJ.mjOBJ_SITE, name)
    for cam in spec.cameras:
        c = _id(m, OBJ.mjOBJ_CAMERA, cam.name)
        if tuple(m.cam_resolution[c]) != (1, 1):  # the MJCF gives a resolution: it must agree
            assert tuple(m.cam_resolution[c]) == (cam.width, cam.height), cam
    if spec.ft is not None:
        ft_site = _id(m, OBJ.mjOBJ_SITE, spec.ft.site)
        for name, kind in ((spec.ft.force, "FORCE"), (spec.ft.torque, "TORQUE")):
            sensor = _id(m, OBJ.mjOBJ_SENSOR, name)
            assert m.sensor_type[sensor] == getattr(mujoco.mjtSensor, f"mjSENS_{kind}"), name
            assert m.sensor_objid[sensor] == ft_site, f"{name} is not on {spec.ft.site}"
    touch = [
        n
        for s, n in enumerate(_names(m, OBJ.mjOBJ_SENSOR, m.nsensor))
        if m.sensor_type[s] == mujoco.mjtSensor.mjSENS_TOUCH
    ]
    spec_cells = (
        []
        if spec.tactile is None
        else [c for pad in spec.tactile.pads for c in spec.tactile.sensor_names(pad)]
    )
    assert sorted(touch) == sorted(spec_cells), "the MJCF's touch sensors are the spec's cells"
    for cell in spec_cells:  # each cell's zone is the site of the same name
        s = _id(m, OBJ.mjOBJ_SENSOR, cell)
        assert mujoco.mj_id2name(m, OBJ.mjOBJ_SITE, m.sensor_objid[s]) == cell


def test_home_pose_is_within_the_joint_limits(spec: RobotSpec) -> None:
    m = _robot_model(spec.mjcf)
    home = _home_qpos(spec)
    qadr, _ = _addresses(m, spec.joints)
    for name in spec.joints:
        j = _id(m, OBJ.mjOBJ_JOINT, name)
        if m.jnt_limited[j]:
            q = home[list(qadr).index(m.jnt_qposadr[j])]
            lo, hi = m.jnt_range[j]
            assert lo <= q <= hi, f"{name} home {q} outside [{lo}, {hi}]"


def _arm_torque_limits_nm(m: mujoco.MjModel, spec: RobotSpec) -> np.ndarray:
    limits = []
    for name in spec.arm.joints:
        j = _id(m, OBJ.mjOBJ_JOINT, name)
        a = next(a for a in range(m.nu) if m.actuator_trnid[a, 0] == j)
        limits.append(abs(m.actuator_ctrlrange[a]).max() * abs(m.actuator_gear[a, 0]))
    return np.array(limits)


def _worst_static_torque_nm(spec: RobotSpec, payload_kg: float) -> np.ndarray:
    """Per arm joint, the largest static torque holding the robot and `payload_kg` at its grasp
    site (else its ee site) against gravity: over random poses, then pushed further by a local
    random search from each joint's worst sample. A base stays at home (it stands on the floor)."""
    model = RobotModel(spec)
    site = spec.grasp_site or spec.ee_site
    g = float(np.linalg.norm(_robot_model(spec.mjcf).opt.gravity))
    arm = model.arm_idx
    movable = np.arange(spec.base_slice.start)  # q indices before the base (the base is last)
    # Freely turning joints (belt rollers) have no range: a turn either way covers them.
    lo = np.maximum(model.q_lower[movable], -np.pi)
    hi = np.minimum(model.q_upper[movable], np.pi)
    home = _home_qpos(spec)

    def torque(q_movable: np.ndarray) -> np.ndarray:
        q = home.copy()
        q[movable] = q_movable
        J = model.frame_jacobian(q, site)[:3]
        return np.abs(model.gravity(q) + J.T @ np.array([0.0, 0.0, payload_kg * g]))[arm]

    rng = np.random.default_rng(1)
    samples = rng.uniform(lo, hi, size=(400, len(movable)))
    taus = np.array([torque(q) for q in samples])
    worst = taus.max(axis=0)
    for i in range(len(arm)):
        q, best = samples[taus[:, i].argmax()], worst[i]
        for step in np.geomspace(0.5, 0.01, 60):
            trial = np.clip(q + rng.normal(0.0, step, q.shape), lo, hi)
            t = torque(trial)[i]
            if t > best:
                q, best = trial, t
        worst[i] = best
    return worst


def test_arm_holds_its_hand_and_the_payload_in_any_pose(spec: RobotSpec) -> None:
    worst = _worst_static_torque_nm(spec, PAYLOAD_KG)
    limit = _arm_torque_limits_nm(_robot_model(spec.mjcf), spec)
    assert np.all(worst < limit), {
        j: f"{w:.2f} of {lim:g} N m"
        for j, w, lim in zip(spec.arm.joints, worst, limit, strict=True)
    }


def test_force_torque_sensor_reads_the_hand_weight_at_rest(spec: RobotSpec) -> None:
    """Held still by gravity compensation (qacc = 0), the wrist F/T reads the weight of
    everything beyond it and its moment about the sensor site, at home and in random poses."""
    if spec.ft is None:
        pytest.skip(f"{spec.name} has no F/T sensor")
    m = _robot_model(spec.mjcf)
    d = mujoco.MjData(m)
    qadr, _ = _addresses(m, spec.joints)
    site = _id(m, OBJ.mjOBJ_SITE, spec.ft.site)
    body = m.site_bodyid[site]
    f_adr = m.sensor_adr[_id(m, OBJ.mjOBJ_SENSOR, spec.ft.force)]
    t_adr = m.sensor_adr[_id(m, OBJ.mjOBJ_SENSOR, spec.ft.torque)]
    model = RobotModel(spec)
    rng = np.random.default_rng(2)
    home = _home_qpos(spec)
    n = spec.base_slice.start  # a base stays at home; the base comes last in q
    poses = [home]
    for _ in range(10):
        q = home.copy()
        q[:n] = rng.uniform(model.q_lower[:n], model.q_upper[:n])
        poses.append(q)
    for q in poses:
        mujoco.mj_resetData(m, d)
        d.qpos[qadr] = q
        mujoco.mj_forward(m, d)
        d.qfrc_applied[:] = d.qfrc_bias
        mujoco.mj_forward(m, d)
        assert np.abs(d.qacc).max() < 1e-9 and d.ncon == 0
        R = d.site_xmat[site].reshape(3, 3)
        f_world = R @ d.sensordata[f_adr : f_adr + 3]
        t_world = R @ d.sensordata[t_adr : t_adr + 3]
        # What holds the hand up: minus its weight, and the moment of that weight.
        f_hold = -m.body_subtreemass[body] * m.opt.gravity
        t_hold = np.cross(d.subtree_com[body] - d.site_xpos[site], f_hold)
        assert np.allclose(f_world, f_hold, atol=1e-6), (f_world, f_hold)
        assert np.allclose(t_world, t_hold, atol=1e-6), (t_world, t_hold)


def _probe_model(spec: RobotSpec, radius_m: float) -> mujoco.MjModel:
    """The robot's MJCF with a mocap sphere that collides with the robot's geoms."""
    m0 = _robot_model(spec.mjcf)
    contype = int(np.bitwise_or.reduce(m0.geom_conaffinity))
    conaffinity = int(np.bitwise_or.reduce(m0.geom_contype))
    s = mujoco.MjSpec.from_file(str(spec.mjcf))
    probe = s.worldbody.add_body(name="tactile_probe", mocap=True, pos=[0, 0, -5])
    probe.add_geom(
        name="tactile_probe",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[radius_m, 0, 0],
        contype=contype,
        conaffinity=conaffinity,
    )
    return s.compile()


def _pad_normal(m: mujoco.MjModel, d: mujoco.MjData, cells: tuple[str, ...]) -> np.ndarray:
    """A pad's surface normal (world, either sign): the direction its cell centres don't spread."""
    P = np.array([d.site_xpos[_id(m, OBJ.mjOBJ_SITE, c)] for c in cells])
    return np.linalg.svd(P - P.mean(axis=0))[2][-1]


def test_every_tactile_cell_reads_a_press_on_it(spec: RobotSpec) -> None:
    """A small sphere pressed 0.5 mm into the surface under each cell (found by casting a ray
    onto the cell's body from outside) registers in that cell alone, as the contact's normal
    force."""
    if spec.tactile is None:
        pytest.skip(f"{spec.name} has no tactile pads")
    r, press = 0.002, 0.0005
    m = _probe_model(spec, r)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, _id(m, OBJ.mjOBJ_KEY, spec.home_key))
    mujoco.mj_forward(m, d)
    probe_body = _id(m, OBJ.mjOBJ_BODY, "tactile_probe")
    probe_geom = _id(m, OBJ.mjOBJ_GEOM, "tactile_probe")
    mocap = m.body_mocapid[probe_body]
    touch = np.array(
        [
            m.sensor_adr[s]
            for s in range(m.nsensor)
            if m.sensor_type[s] == mujoco.mjtSensor.mjSENS_TOUCH
        ]
    )
    force = np.zeros(6)
    failures = []
    for pad in spec.tactile.pads:
        cells = spec.tactile.sensor_names(pad)
        n_pad = _pad_normal(m, d, cells)
        for cell in cells:
            site = _id(m, OBJ.mjOBJ_SITE, cell)
            c, R = d.site_xpos[site], d.site_xmat[site].reshape(3, 3)
            depth = np.abs(R.T @ n_pad) @ m.site_size[site]  # the zone's half depth along n_pad
            surface = None
            for n in (n_pad, -n_pad):  # the side the cell's body is reached from
                geom = np.zeros(1, np.int32)
                dist = mujoco.mj_ray(m, d, c + 0.03 * n, -n, None, 1, probe_body, geom)
                hit = c + (0.03 - dist) * n
                on_body = geom[0] >= 0 and m.geom_bodyid[geom[0]] == m.site_bodyid[site]
                if on_body and abs((hit - c) @ n) <= depth:
                    surface = (hit, n)
                    break
            if surface is None:
                failures.append(f"{cell}: no surface of its body inside the cell zone")
                continue
            d.mocap_pos[mocap] = surface[0] + (r - press) * surface[1]
            mujoco.mj_forward(m, d)
            normal = 0.0
            for i in range(d.ncon):
                if probe_geom in d.contact[i].geom:
                    mujoco.mj_contactForce(m, d, i, force)
                    normal += force[0]
            reading = d.sensordata[m.sensor_adr[_id(m, OBJ.mjOBJ_SENSOR, cell)]]
            total = d.sensordata[touch].sum()
            if not (
                normal > 0 and np.isclose(reading, normal, rtol=1e-6) and np.isclose(total, reading)
            ):
                failures.append(
                    f"{cell}: reads {reading:.4g} N of {normal:.4g} N (all cells {total:.4g})"
                )
    assert not failures, failures


def test_robot_holds_still_under_gravity_compensation(spec: RobotSpec) -> None:
    """With qfrc_applied = qfrc_bias, nothing else moves the robot at home: no self-contact, no
    spring, no unmodelled force (1 s)."""
    m, d = _robot_at_home(spec)
    q0 = d.qpos.copy()
    for _ in range(round(1.0 / m.opt.timestep)):
        d.qfrc_applied[:] = d.qfrc_bias
        mujoco.mj_step(m, d)
    assert d.ncon == 0
    assert np.abs(d.qpos - q0).max() < 1e-6, np.abs(d.qpos - q0).max()


def test_cameras_do_not_see_their_own_neck(spec: RobotSpec) -> None:
    """Rays through a grid of each camera's pixels hit neither the camera's own body (the head)
    nor any body it hangs from (the neck) short of what the arm stands on, at home."""
    if not spec.cameras:
        pytest.skip(f"{spec.name} has no cameras")
    m, d = _robot_at_home(spec)
    for cam in spec.cameras:
        c = _id(m, OBJ.mjOBJ_CAMERA, cam.name)
        rays = _camera_rays(m, d, c, max(cam.width // 4, 8), max(cam.height // 4, 6))
        geom = np.zeros(len(rays), np.int32)
        dist = np.zeros(len(rays))
        mujoco.mj_multiRay(
            m,
            d,
            d.cam_xpos[c],
            rays.ravel(),
            VISIBLE_GROUPS,
            1,
            -1,
            geom,
            dist,
            None,
            len(rays),
            10.0,
        )
        neck = _ancestors(m, int(m.cam_bodyid[c])) | {int(m.cam_bodyid[c])}
        # What the arm stands on (a torso, an AGV's chassis) may be in view: a palm camera
        # looking down past the arm sees it.
        neck -= _ancestors(m, int(m.jnt_bodyid[_id(m, OBJ.mjOBJ_JOINT, spec.arm.joints[0])]))
        body = _names(m, OBJ.mjOBJ_BODY, m.nbody)
        seen = [body[m.geom_bodyid[g]] for g in geom if g >= 0 and m.geom_bodyid[g] in neck]
        assert not seen, f"{cam.name}: {len(seen)} of {len(rays)} rays hit {sorted(set(seen))}"


def test_stereo_pair_is_rectified_with_the_arms_baseline(spec: RobotSpec) -> None:
    if not set(STEREO_PAIR) <= set(spec.camera_names):
        pytest.skip(f"{spec.name} has no {STEREO_PAIR} stereo pair")
    left, right = (spec.camera(n) for n in STEREO_PAIR)
    assert (left.width, left.height) == (right.width, right.height)
    m, d = _robot_at_home(spec)
    cl, cr = (_id(m, OBJ.mjOBJ_CAMERA, n) for n in STEREO_PAIR)
    assert m.cam_fovy[cl] == m.cam_fovy[cr]
    R = d.cam_xmat[cl].reshape(3, 3)
    assert np.allclose(R, d.cam_xmat[cr].reshape(3, 3), atol=1e-12)  # parallel optical axes
    p_left_right = R.T @ (d.cam_xpos[cr] - d.cam_xpos[cl])  # in the left camera's frame
    assert np.allclose(p_left_right, [STEREO_BASELINE_M, 0.0, 0.0], atol=1e-9), p_left_right


# -- scenes ----------------------------------------------------------------------------------
def test_scene_composes_with_its_robot_and_names_what_it_holds(scene: SceneSpec) -> None:
    """The spec's objects are the scene MJCF's free bodies in file order; surfaces are box geoms,
    fixtures bodies; the robot's joints come first, at the same addresses as in its own model."""
    env = mujoco.MjSpec.from_file(str(scene.mjcf))
    free = [b.name for b in env.worldbody.bodies if any(j.type == FREE for j in b.joints)]
    assert list(scene.objects) == free
    m, _ = _scene_at_home(scene)
    for s in scene.surfaces:
        assert m.geom_type[_id(m, OBJ.mjOBJ_GEOM, s)] == mujoco.mjtGeom.mjGEOM_BOX, s
    for f in scene.fixtures:
        _id(m, OBJ.mjOBJ_BODY, f.name)
    r = _robot_model(scene.robot.mjcf)
    for a, b in zip(
        _addresses(m, scene.robot.joints), _addresses(r, scene.robot.joints), strict=True
    ):
        assert np.array_equal(a, b)
    # Floor objects (pallets) are the forks' load, not the arm's.
    floor = {f.name for f in scene.floor_objects}
    heaviest = max(
        m.body_subtreemass[_id(m, OBJ.mjOBJ_BODY, o)] for o in scene.objects if o not in floor
    )
    assert heaviest <= PAYLOAD_KG, f"an object of {heaviest:.2f} kg outweighs the payload"


def test_nothing_interpenetrates_and_the_robot_touches_nothing_at_home(scene: SceneSpec) -> None:
    """At home, with the objects at their nominal poses, no two geoms overlap, and nothing of the
    robot but its base (which stands on the floor) is in contact."""
    m, d = _scene_at_home(scene)
    geom = _names(m, OBJ.mjOBJ_GEOM, m.ngeom)
    contacts = [
        (geom[c.geom[0]], geom[c.geom[1]], c.dist, set(m.geom_bodyid[c.geom]))
        for c in d.contact[: d.ncon]
    ]
    assert not [c[:3] for c in contacts if c[2] < -1e-6], "interpenetrating at the start"
    base = (
        set()
        if scene.robot.base is None
        else {m.jnt_bodyid[_id(m, OBJ.mjOBJ_JOINT, j)] for j in scene.robot.base.group.joints}
    )
    robot = _robot_bodies(m, scene.robot) - base
    assert not [c[:3] for c in contacts if robot & c[3]], "the robot touches something at home"


def test_objects_rest_stably_with_the_robot_held_at_home(scene: SceneSpec) -> None:
    """After 0.5 s settling, no object moves 1 mm or turns 0.5 deg in 2 s, and each rests
    above the main surface's top (on it, or on another object)."""
    m, d = _scene_at_home(scene)
    qadr, vadr = _addresses(m, scene.robot.joints)
    q_ref = d.qpos[qadr].copy()
    bodies = [_id(m, OBJ.mjOBJ_BODY, o) for o in scene.objects]

    def run(seconds: float) -> None:
        for _ in range(round(seconds / m.opt.timestep)):
            _hold(m, d, qadr, vadr, q_ref)
            mujoco.mj_step(m, d)

    run(0.5)
    p0, R0 = d.xpos[bodies].copy(), d.xmat[bodies].reshape(-1, 3, 3).copy()
    run(2.0)
    top = _surface_top_m(m, d, scene)
    for i, o in enumerate(scene.objects):
        drift = np.linalg.norm(d.xpos[bodies[i]] - p0[i])
        R = d.xmat[bodies[i]].reshape(3, 3)
        tilt = np.degrees(np.arccos(np.clip((np.trace(R0[i].T @ R) - 1) / 2, -1, 1)))
        assert drift < 1e-3 and tilt < 0.5, (o, drift, tilt)
        floor = o in {f.name for f in scene.floor_objects}  # pallets stand on the floor
        # An origin on the object's base (the drill stands on its battery) rests a contact's
        # penetration (µm) below the top: 1 mm tells sinking from resting.
        assert d.xpos[bodies[i]][2] > (-1e-3 if floor else top - 1e-3), o


def _surface_top_m(m: mujoco.MjModel, d: mujoco.MjData, scene: SceneSpec) -> float:
    g = _id(m, OBJ.mjOBJ_GEOM, scene.surfaces[0])
    return float(d.geom_xpos[g][2] + m.geom_size[g][2])


def test_pushed_objects_come_to_rest_on_the_surface(scene: SceneSpec) -> None:
    """Each object alone, pushed at 0.2 m/s toward the surface's centre, stops within 3 s and
    stays on the surface: a ball that kept rolling needs rolling friction (condim 6)."""
    floor = {f.name for f in scene.floor_objects}  # pallets stand on the floor, not on it
    for o in (o for o in scene.objects if o not in floor):
        m, d = _scene_at_home(scene, objects=(o,))
        robot_v = _addresses(m, scene.robot.joints)[1]
        b = _id(m, OBJ.mjOBJ_BODY, o)
        v = m.jnt_dofadr[m.body_jntadr[b]]
        for _ in range(round(0.3 / m.opt.timestep)):  # land first
            d.qfrc_applied[robot_v] = d.qfrc_bias[robot_v]
            mujoco.mj_step(m, d)
        g = _id(m, OBJ.mjOBJ_GEOM, scene.surfaces[0])
        toward = d.geom_xpos[g][:2] - d.xpos[b][:2]
        toward = toward / np.linalg.norm(toward) if np.linalg.norm(toward) > 0.01 else [1.0, 0.0]
        d.qvel[v : v + 2] = 0.2 * np.asarray(toward)  # free joint: linear velocity is world-frame
        for _ in range(round(3.0 / m.opt.timestep)):
            d.qfrc_applied[robot_v] = d.qfrc_bias[robot_v]
            mujoco.mj_step(m, d)
        speed = np.linalg.norm(d.qvel[v : v + 3])
        assert speed < 1e-3, f"{o} still moves at {speed:.2e} m/s"
        assert d.xpos[b][2] > _surface_top_m(m, d, scene) - 1e-3, f"{o} left the surface"


def test_cameras_see_the_work_surface_at_home(scene: SceneSpec) -> None:
    """Every camera sees the main surface's centre past the robot; a depth camera's image holds
    at least MIN_SURFACE_IN_VIEW of the surface within the arm's reach (a 2 cm grid)."""
    if not scene.robot.cameras or not scene.surfaces:
        pytest.skip(f"scene {scene.name!r} has no camera or no surface")
    m, d = _scene_at_home(scene, objects=())
    robot = _robot_bodies(m, scene.robot)
    g = _id(m, OBJ.mjOBJ_GEOM, scene.surfaces[0])
    centre, half = d.geom_xpos[g].copy(), m.geom_size[g]
    centre[2] += half[2]
    shoulder = d.xpos[m.jnt_bodyid[_id(m, OBJ.mjOBJ_JOINT, scene.robot.arm.joints[0])]]
    R_s = d.geom_xmat[g].reshape(3, 3)
    grid = np.array(
        [
            centre + R_s[:, :2] @ [x, y]
            for x in np.arange(-half[0] + 0.01, half[0], 0.02)
            for y in np.arange(-half[1] + 0.01, half[1], 0.02)
        ]
    )
    reachable = grid[np.linalg.norm(grid[:, :2] - shoulder[:2], axis=1) <= scene.reach_m]
    for cam in (c for c in scene.robot.cameras if c.role == "work"):  # not a fork camera
        c = _id(m, OBJ.mjOBJ_CAMERA, cam.name)
        assert _in_image(m, d, c, cam.width, cam.height, centre[None])[0], cam.name
        geom = np.zeros(1, np.int32)
        mujoco.mj_ray(
            m,
            d,
            d.cam_xpos[c],
            centre - d.cam_xpos[c],
            VISIBLE_GROUPS,
            1,
            -1,
            geom,
        )
        assert geom[0] >= 0 and m.geom_bodyid[geom[0]] not in robot, f"{cam.name}: robot in the way"
        if cam.kind == "depth":
            seen = _in_image(m, d, c, cam.width, cam.height, reachable).mean()
            assert seen >= MIN_SURFACE_IN_VIEW, (cam.name, seen)
