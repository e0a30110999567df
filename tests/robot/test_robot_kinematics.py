"""pinocchio's RobotModel against MuJoCo on the same MJCF; Jacobians against finite differences."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robot import EE_SITE, GRASP_SITE, ROBOT_JOINTS, ROBOT_XML, RobotModel

N_CONFIGS = 100
TOL = 1e-9


@pytest.fixture(scope="module")
def mj() -> tuple[mujoco.MjModel, mujoco.MjData, np.ndarray, np.ndarray]:
    m = mujoco.MjModel.from_xml_path(str(ROBOT_XML))
    d = mujoco.MjData(m)
    jid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ROBOT_JOINTS]
    return m, d, m.jnt_qposadr[jid], m.jnt_dofadr[jid]


@pytest.fixture(scope="module")
def model() -> RobotModel:
    return RobotModel()


def _configs(model: RobotModel, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(model.q_lower, model.q_upper, size=(n, model.nv))


def _set(mj, q, v=None):
    m, d, qadr, vadr = mj
    d.qpos[:] = 0
    d.qvel[:] = 0
    d.qpos[qadr] = q
    if v is not None:
        d.qvel[vadr] = v
    mujoco.mj_forward(m, d)


@pytest.mark.parametrize("site", [EE_SITE, GRASP_SITE])
def test_fk_and_jacobian_match_mujoco(mj, model: RobotModel, site: str) -> None:
    m, d, _, vadr = mj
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
    assert worst_p < TOL and worst_R < TOL and worst_J < TOL, (worst_p, worst_R, worst_J)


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


def test_rnea_is_mass_matrix_times_acceleration_plus_bias(model: RobotModel) -> None:
    rng = np.random.default_rng(3)
    for q in _configs(model, 10, seed=4):
        v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
        expected = model.mass_matrix(q) @ a + model.bias(q, v)
        assert np.allclose(model.rnea(q, v, a), expected, atol=1e-9)
        assert np.allclose(model.gravity(q), model.bias(q, np.zeros(model.nv)), atol=1e-12)


def test_jacobian_matches_finite_differences(model: RobotModel) -> None:
    eps = 1e-6
    for q in _configs(model, 20, seed=5):
        J = model.frame_jacobian(q, EE_SITE)
        T0 = model.frame_pose(q, EE_SITE)
        J_fd = np.zeros_like(J)
        for i in range(model.nv):
            dq = np.zeros(model.nv)
            dq[i] = eps
            Tp, Tm = model.frame_pose(q + dq, EE_SITE), model.frame_pose(q - dq, EE_SITE)
            J_fd[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * eps)
            # Angular part: the world-frame rotation vector of R(q+dq) R(q)^T.
            dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * eps) @ T0[:3, :3].T
            J_fd[3:, i] = [dR[2, 1], dR[0, 2], dR[1, 0]]
        assert np.allclose(J, J_fd, atol=1e-6), np.abs(J - J_fd).max()
