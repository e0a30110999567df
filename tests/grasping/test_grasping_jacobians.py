"""Every task's Jacobian against central finite differences, and the collision model against
MuJoCo's own geometry."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robot import ARMS, RobotModel, World
from robot.grasping import (
    DistanceTask,
    EnvelopeTask,
    FramePointTask,
    FramePoseTask,
    JointLimitTask,
    KinematicState,
    PostureTask,
    box_envelope,
    capsule_capsule,
    closest_segment_params,
    cluster_envelope,
    cylinder_side_envelope,
    robot_capsules,
    scene_from_world,
    top_envelope,
)
from robot.grasping._collision import capsule_frames
from robot.grasping._primitives import _box_sd, capsule_box, capsule_plane


@pytest.fixture(scope="module")
def world() -> World:
    return World(use_gl=False)


@pytest.fixture(scope="module")
def robot(world: World) -> RobotModel:
    return world.robot


def _q0(world: World) -> np.ndarray:
    s = world.state()
    return np.concatenate([s.q_arm_rad, s.q_hand_rad, s.q_neck])


def _configs(world: World, n: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = _q0(world)
        q[world.robot.arm_idx] += rng.uniform(-0.4, 0.4, 7)
        out.append(q)
    return out


def fd_jacobian(task: object, robot: RobotModel, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    cols = []
    for j in robot.arm_idx:
        qp, qm = q.copy(), q.copy()
        qp[j] += h
        qm[j] -= h
        ep = task.error(KinematicState(robot, qp))  # type: ignore[attr-defined]
        em = task.error(KinematicState(robot, qm))  # type: ignore[attr-defined]
        cols.append((ep - em) / (2 * h))
    return np.array(cols).T


def _check(task: object, robot: RobotModel, q: np.ndarray, atol: float = 1e-6) -> None:
    J = task.jacobian(KinematicState(robot, q))  # type: ignore[attr-defined]
    J_fd = fd_jacobian(task, robot, q)
    assert J.shape == J_fd.shape
    np.testing.assert_allclose(J, J_fd, atol=atol, rtol=1e-5)


def _envelopes() -> dict[str, object]:
    c = np.array([0.45, -0.3, 0.80])
    T_box = np.eye(4)
    T_box[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T_box[:3, 3] = c
    return {
        "cylinder_side": cylinder_side_envelope(
            c, [1.0, 0.3, 0.0], 0.03, 0.25, table_z_m=0.75, free_dir=[0, 0, 1]
        ),
        "top": top_envelope(c + np.array([0, 0, 0.04]), 0.02, closing_axis=[1.0, 1.0, 0.0]),
        "box": box_envelope(T_box, [0.2, 0.06, 0.04], "+z", table_z_m=0.75),
        "box_side": box_envelope(T_box, [0.2, 0.06, 0.14], "-y"),
        "cluster": cluster_envelope(c, [1.0, 0.2, 0.0]),
    }


@pytest.mark.parametrize("kind", list(_envelopes()))
def test_envelope_task_jacobian_matches_fd(world: World, robot: RobotModel, kind: str) -> None:
    task = EnvelopeTask(_envelopes()[kind])  # type: ignore[arg-type]
    for q in _configs(world, 4, seed=hash(kind) % 1000):
        _check(task, robot, q)


def test_frame_tasks_and_posture_jacobians_match_fd(world: World, robot: RobotModel) -> None:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [0.4, -0.3, 0.95]
    tasks = [
        FramePointTask([0.4, -0.3, 0.9]),
        FramePoseTask(T),
        PostureTask(np.zeros(7)),
        JointLimitTask(np.full(7, -3.0), np.full(7, 3.0), np.ones(7)),
    ]
    for q in _configs(world, 3, seed=5):
        for t in tasks:
            _check(t, robot, q)


def test_distance_task_jacobian_matches_fd(world: World, robot: RobotModel) -> None:
    task = DistanceTask(robot_capsules(robot), scene_from_world(world), target="maglite")
    kinds = np.array([k for _, _, k in task.labels()])
    assert {"plane", "capsule", "box"} <= set(kinds.tolist())
    n_checked = {"plane": 0, "capsule": 0, "box": 0}
    for q in _configs(world, 4, seed=7):
        kin = KinematicState(robot, q)
        J = task.jacobian(kin)
        J_fd = fd_jacobian(task, robot, q, h=1e-7)
        # Distances are only piecewise smooth (the closest feature can switch); compare the
        # pairs whose one-sided differences agree, i.e. away from a switch.
        J_fwd = []
        for j in robot.arm_idx:
            qp = q.copy()
            qp[j] += 1e-7
            J_fwd.append((task.error(KinematicState(robot, qp)) - task.error(kin)) / 1e-7)
        smooth = np.all(np.abs(np.array(J_fwd).T - J_fd) < 1e-4, axis=1)
        assert smooth.mean() > 0.9
        np.testing.assert_allclose(J[smooth], J_fd[smooth], atol=1e-5)
        for k in n_checked:
            n_checked[k] += int(np.sum(smooth & (kinds == k)))
    assert n_checked["plane"] > 20 and n_checked["capsule"] > 100 and n_checked["box"] > 100


def test_box_distances_match_mujoco(world: World, robot: RobotModel) -> None:
    """Robot capsules against the scene's box geoms, as MuJoCo measures them (mj_geomDistance),
    at configurations that bring the arm down among the objects."""
    task = DistanceTask(robot_capsules(robot), scene_from_world(world))
    m, d = world.mj_model, world.clone_data()
    gid = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g): g for g in range(m.ngeom)}
    rows = [
        (i, gid[r], gid[o])
        for i, (r, o, kind) in enumerate(task.labels())
        if kind == "box" and m.geom_type[gid[r]] == mujoco.mjtGeom.mjGEOM_CAPSULE
    ]
    assert len(rows) > 50
    rng = np.random.default_rng(2)
    n_near = 0
    for _ in range(120):  # enough random arms that some come near the objects, in any layout
        q = _q0(world)
        q[robot.arm_idx] += rng.uniform(-1.2, 1.2, 7)
        d.qpos[world.robot_qpos_addresses] = q
        mujoco.mj_forward(m, d)
        dist = task.error(KinematicState(robot, q))
        for i, g_robot, g_box in rows:
            ref = mujoco.mj_geomDistance(m, d, g_robot, g_box, 1.0, None)
            if ref >= 1.0:  # MuJoCo reports distmax beyond it
                assert dist[i] >= 1.0 - 1e-6
                continue
            n_near += ref < 0.1
            if ref > 0:
                assert dist[i] == pytest.approx(ref, abs=1e-5)
            else:
                assert dist[i] <= 1e-6  # penetration depths are measured differently
    assert n_near > 20


def _rotations(rng: np.random.Generator, k: int) -> np.ndarray:
    Q, _ = np.linalg.qr(rng.normal(size=(k, 3, 3)))
    return Q * np.sign(np.linalg.det(Q))[:, None, None]


def test_capsule_box_distance_matches_brute_force() -> None:
    """Signed segment-box distances (outside, touching and inside; spheres; segments parallel
    to a face) against dense sampling, and the normal as the distance's gradient."""
    rng = np.random.default_rng(5)
    k = 600
    R = _rotations(rng, k)
    c = rng.normal(size=(k, 3)) * 0.2
    h = rng.uniform(0.01, 0.3, (k, 3))
    p = c + rng.normal(size=(k, 3)) * 0.3
    q = p + rng.normal(size=(k, 3)) * 0.3
    q[:60] = p[:60]  # spheres
    R[60:120] = np.eye(3)
    q[60:120] = p[60:120] + np.array([0.4, 0.0, 0.0])  # parallel to four faces
    r = rng.uniform(0.0, 0.05, k)
    d, c1, u = capsule_box(p, q, r, R, c, h)
    g = np.linspace(0.0, 1.0, 2001)
    n_inside = 0
    for i in range(k):
        local = (p[i] + g[:, None] * (q[i] - p[i]) - c[i]) @ R[i]
        sd = _box_sd(local, h[i]) - r[i]
        assert sd.min() - 2e-3 * np.linalg.norm(q[i] - p[i]) - 1e-12 <= d[i] <= sd.min() + 1e-12
        n_inside += d[i] + r[i] < 0
    assert n_inside > 20
    # Moving c1 along u changes the distance at unit rate (both outside and inside the box).
    eps = 1e-6
    moved = _box_sd(np.einsum("kji,kj->ki", R, c1 + eps * u - c), h) - r
    np.testing.assert_allclose((moved - d) / eps, 1.0, atol=1e-6)


def test_capsule_is_a_rounded_segment_box() -> None:
    """Scene capsules go through the box routine as segment boxes rounded by their radius."""
    rng = np.random.default_rng(6)
    k = 500
    p1, q1, p2, q2 = (rng.normal(size=(k, 3)) for _ in range(4))
    q2[:50] = p2[:50]
    q2[50:100] = p2[50:100] + 0.5 * (q1[50:100] - p1[50:100])  # parallel axes
    r1, r2 = rng.uniform(0, 0.1, k), rng.uniform(0, 0.1, k)
    d_ref, _, _, u_ref = capsule_capsule(p1, q1, r1, p2, q2, r2)
    R, half = capsule_frames(p2, q2)
    d, _, u = capsule_box(p1, q1, r1, R, 0.5 * (p2 + q2), half)
    np.testing.assert_allclose(d - r2, d_ref, atol=1e-12)
    np.testing.assert_allclose(u, u_ref, atol=1e-9)


def test_robot_capsules_follow_mujoco_geoms(world: World, robot: RobotModel) -> None:
    """Capsule axes sit on MuJoCo's geoms at random configurations (independent kinematics)."""
    caps = robot_capsules(robot)
    m = mujoco.MjModel.from_xml_path(str(ARMS.mjcf))
    d = mujoco.MjData(m)
    adr = [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in ARMS.joints]
    for q in _configs(world, 3, seed=11):
        d.qpos[adr] = q
        mujoco.mj_forward(m, d)
        a, b = caps.world(KinematicState(robot, q))
        for i, name in enumerate(caps.names):
            g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name)
            centre = d.geom_xpos[g]
            np.testing.assert_allclose(0.5 * (a[i] + b[i]), centre, atol=1e-9)
            axis = b[i] - a[i]
            if np.linalg.norm(axis) > 1e-9:
                z = d.geom_xmat[g].reshape(3, 3)
                # along the geom's z (capsules/cylinders) or one of its axes (boxes)
                assert np.max(np.abs(z.T @ axis)) == pytest.approx(np.linalg.norm(axis))


def test_segment_distance_matches_brute_force() -> None:
    rng = np.random.default_rng(3)
    k = 300
    p1, q1, p2, q2 = (rng.normal(size=(k, 3)) for _ in range(4))
    q1[:40] = p1[:40]  # points/spheres
    q2[20:60] = p2[20:60]
    q2[100:140] = p2[100:140] + (q1[100:140] - p1[100:140]) * 0.7  # parallel
    s, t = closest_segment_params(p1, q1, p2, q2)
    d = np.linalg.norm(p1 + s[:, None] * (q1 - p1) - p2 - t[:, None] * (q2 - p2), axis=1)
    g = np.linspace(0, 1, 201)
    for i in range(k):
        seg1 = p1[i] + g[:, None] * (q1[i] - p1[i])
        seg2 = p2[i] + g[:, None] * (q2[i] - p2[i])
        brute = np.min(np.linalg.norm(seg1[:, None] - seg2[None], axis=2))
        assert d[i] <= brute + 1e-12
        assert d[i] >= brute - 0.02 * (
            np.linalg.norm(q1[i] - p1[i]) + np.linalg.norm(q2[i] - p2[i])
        )


def test_capsule_distances_closed_form() -> None:
    # Two crossing capsules 0.5 m apart along z, radii 0.1 and 0.05.
    d, _, _, u = capsule_capsule(
        np.array([[-1.0, 0, 0.5]]),
        np.array([[1.0, 0, 0.5]]),
        np.array([0.1]),
        np.array([[0.0, -1, 0]]),
        np.array([[0.0, 1, 0]]),
        np.array([0.05]),
    )
    assert d[0] == pytest.approx(0.35)
    np.testing.assert_allclose(u[0], [0, 0, 1])
    dp, low = capsule_plane(
        np.array([[0.0, 0, 1.0]]),
        np.array([[0.0, 0, 0.8]]),
        np.array([0.05]),
        np.array([0, 0, 1.0]),
        0.75,
    )
    assert dp[0] == pytest.approx(0.0)
    np.testing.assert_allclose(low[0], [0, 0, 0.8])
