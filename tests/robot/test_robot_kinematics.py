"""pinocchio's RobotModel against MuJoCo on the same MJCF, for every robot spec (ARM-S, a
planar-base 3-DOF arm with a parallel gripper, and the same arm on a free base, nq != nv);
Jacobians against finite differences."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robot import ARMS, RobotModel, RobotSpec, quat_wxyz_to_matrix

N_CONFIGS = 60
TOL = 1e-9
ROBOTS = ["arms", "mini_arm", "mini_arm_free"]


@pytest.fixture(scope="module", params=ROBOTS)
def spec(request: pytest.FixtureRequest) -> RobotSpec:
    if request.param == "arms":
        return ARMS
    return request.getfixturevalue(
        "mini_robot" if request.param == "mini_arm" else "mini_free_robot"
    )


@pytest.fixture(scope="module")
def mj(spec: RobotSpec) -> tuple[mujoco.MjModel, mujoco.MjData, np.ndarray, np.ndarray]:
    m = mujoco.MjModel.from_xml_path(str(spec.mjcf))
    d = mujoco.MjData(m)
    qadr, vadr = [], []
    for name in spec.joints:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        free = m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
        qadr += range(m.jnt_qposadr[j], m.jnt_qposadr[j] + (7 if free else 1))
        vadr += range(m.jnt_dofadr[j], m.jnt_dofadr[j] + (6 if free else 1))
    return m, d, np.array(qadr), np.array(vadr)


@pytest.fixture(scope="module")
def model(spec: RobotSpec) -> RobotModel:
    return RobotModel(spec)


def _configs(model: RobotModel, n: int, seed: int = 0) -> np.ndarray:
    """Random configurations; a free joint gets a position in a 1 m box and a unit quaternion."""
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(model.q_lower), model.q_lower, -1.0)
    hi = np.where(np.isfinite(model.q_upper), model.q_upper, 1.0)
    Q = rng.uniform(lo, hi, size=(n, model.nq))
    for iq, _, _ in model._free:
        quat = rng.normal(size=(n, 4))
        Q[:, iq + 3 : iq + 7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    return Q


def _set(mj, q, v=None):
    m, d, qadr, vadr = mj
    d.qpos[:] = 0
    d.qvel[:] = 0
    d.qpos[qadr] = q
    if v is not None:
        d.qvel[vadr] = v
    mujoco.mj_forward(m, d)


def test_joint_layout_follows_the_spec(spec: RobotSpec, model: RobotModel) -> None:
    assert model.joint_names == spec.joints
    assert np.array_equal(model.arm_idx, np.arange(len(spec.arm)))
    free = spec.base is not None and spec.base.kind == "free"
    assert model.nq == model.nv + (1 if free else 0)


def test_fk_and_jacobian_match_mujoco(spec: RobotSpec, mj, model: RobotModel) -> None:
    m, d, _, vadr = mj
    for site in (s for s in (spec.ee_site, spec.grasp_site) if s):
        sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site)
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        worst_p = worst_R = worst_J = 0.0
        for q in _configs(model, N_CONFIGS):
            _set(mj, q)
            T = model.frame_pose(q, site)
            worst_p = max(worst_p, np.abs(T[:3, 3] - d.site_xpos[sid]).max())
            worst_R = max(worst_R, np.abs(T[:3, :3] - d.site_xmat[sid].reshape(3, 3)).max())
            mujoco.mj_jacSite(m, d, jp, jr, sid)
            J_mj = np.vstack([jp, jr])[:, vadr]
            worst_J = max(worst_J, np.abs(model.frame_jacobian(q, site) - J_mj).max())
        assert worst_p < TOL and worst_R < TOL and worst_J < TOL, (site, worst_p, worst_R, worst_J)


def test_mass_matrix_and_bias_match_mujoco(mj, model: RobotModel) -> None:
    m, d, _, vadr = mj
    rng = np.random.default_rng(1)
    M_full = np.zeros((m.nv, m.nv))
    worst_M = worst_b = 0.0
    for q in _configs(model, N_CONFIGS, seed=2):
        v = rng.normal(0.0, 1.0, model.nv)
        _set(mj, q, v)
        mujoco.mj_fullM(m, d, M_full)
        M_mj = M_full[np.ix_(vadr, vadr)]
        worst_M = max(worst_M, np.abs(model.mass_matrix(q) - M_mj).max())
        worst_b = max(worst_b, np.abs(model.bias(q, v) - d.qfrc_bias[vadr]).max())
    assert worst_M < TOL, worst_M
    assert worst_b < TOL, worst_b


def test_rnea_matches_mujoco_dynamics(mj, model: RobotModel) -> None:
    """RNEA(q, v, a) = M a + bias in MuJoCo's coordinates (the free base's acceleration
    conversion included: MuJoCo's linear free acceleration is world-frame)."""
    m, d, _, vadr = mj
    rng = np.random.default_rng(3)
    worst = 0.0
    Ma = np.zeros(m.nv)
    for q in _configs(model, 20, seed=4):
        v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
        _set(mj, q, v)
        acc = np.zeros(m.nv)
        acc[vadr] = a
        mujoco.mj_mulM(m, d, Ma, acc)
        expected = (Ma + d.qfrc_bias)[vadr]
        worst = max(worst, np.abs(model.rnea(q, v, a) - expected).max())
        assert np.allclose(model.gravity(q), model.bias(q, np.zeros(model.nv)), atol=1e-12)
    assert worst < 1e-8, worst


def test_jacobian_matches_finite_differences(spec: RobotSpec, model: RobotModel) -> None:
    eps = 1e-6
    for q in _configs(model, 10, seed=5):
        J = model.frame_jacobian(q)
        T0 = model.frame_pose(q)
        J_fd = np.zeros_like(J)
        for i in range(model.nv):
            qp, qm = _perturb(model, q, i, eps), _perturb(model, q, i, -eps)
            Tp, Tm = model.frame_pose(qp), model.frame_pose(qm)
            J_fd[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * eps)
            # Angular part: the world-frame rotation vector of R(q+dq) R(q)^T.
            dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * eps) @ T0[:3, :3].T
            J_fd[3:, i] = [dR[2, 1], dR[0, 2], dR[1, 0]]
        assert np.allclose(J, J_fd, atol=1e-6), np.abs(J - J_fd).max()


def _perturb(model: RobotModel, q: np.ndarray, i: int, eps: float) -> np.ndarray:
    """q moved by eps along velocity coordinate i (MuJoCo's convention for a free joint:
    linear world-frame, angular body-frame)."""
    out = q.copy()
    for iq, iv, _ in model._free:
        if iv <= i < iv + 6:
            k = i - iv
            if k < 3:
                out[iq + k] += eps
            else:
                w = np.zeros(3)
                w[k - 3] = eps
                R = quat_wxyz_to_matrix(q[iq + 3 : iq + 7])
                out[iq + 3 : iq + 7] = _quat_of(R @ _rotvec(w))
            return out
    shift = sum(1 for iq, iv, _ in model._free if iv < i)  # a free joint's extra q entry
    out[i + shift] += eps
    return out


def _rotvec(w: np.ndarray) -> np.ndarray:
    th = np.linalg.norm(w)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) / th
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def _quat_of(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, R.reshape(-1))
    return q
