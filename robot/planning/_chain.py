"""Batched forward kinematics and Jacobians of the 7-joint arm, vectorised over configurations.

Planners evaluate the arm at many configurations at once (CHOMP's waypoints, IK seeds, RRT
edges). pinocchio answers one configuration per Python call; this chain is read from the same
compiled MuJoCo model and answers a whole batch in a few numpy operations. The hand is rigid
here, frozen at the finger angles of the state it was built from. Tests check it against
pinocchio and finite differences.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .._errors import ConfigurationError
from .._names import joint_id, site_id
from .._spatial import FloatArray
from ._errors import PlanningError


def _pose(pos: FloatArray, quat_wxyz: FloatArray) -> FloatArray:
    T = np.eye(4)
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat_wxyz, dtype=float))
    T[:3, :3] = mat.reshape(3, 3)
    T[:3, 3] = pos
    return T


@dataclass(frozen=True)
class ChainFrames:
    """World poses of every arm link frame for a batch of B configurations."""

    T_world_link: FloatArray  # (B, 7, 4, 4): body frame of wam_link1..7 (after its joint)
    axis_world: FloatArray  # (B, 7, 3): joint axes
    origin_world_m: FloatArray  # (B, 7, 3): a point on each joint axis


class ArmChain:
    """The arm's kinematic chain (hinge joints) with a rigid tool and hand on the last link."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        arm_joints: tuple[str, ...],
        ee_site: str,
    ) -> None:
        jids = [joint_id(model, j) for j in arm_joints]
        self.n = len(jids)
        bodies = [int(model.jnt_bodyid[j]) for j in jids]
        for i in range(1, self.n):
            if model.body_parentid[bodies[i]] != bodies[i - 1]:
                raise ConfigurationError("arm joints must form a serial chain, one per body")
        for j in jids:
            if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
                raise ConfigurationError("every arm joint must be a hinge")
        self.link_bodies = tuple(bodies)
        mujoco.mj_kinematics(model, data)
        parent = int(model.body_parentid[bodies[0]])
        self.T_world_base = _pose(data.xpos[parent], data.xquat[parent])
        # Each link's placement in its parent at q = 0, and its joint axis and anchor (local).
        self._T_parent_link = np.stack(
            [_pose(model.body_pos[b], model.body_quat[b]) for b in bodies]
        )
        self._axis = np.array([model.jnt_axis[j] / np.linalg.norm(model.jnt_axis[j]) for j in jids])
        self._anchor = np.array([model.jnt_pos[j] for j in jids], dtype=float)
        self._z_axis = [
            bool(np.allclose(a, [0, 0, 1]) and np.allclose(p, 0))
            for a, p in zip(self._axis, self._anchor, strict=True)
        ]
        self._K = np.array(
            [[[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]] for a in self._axis]
        )
        self.q_lower = model.jnt_range[jids, 0].copy()
        self.q_upper = model.jnt_range[jids, 1].copy()
        # The tool frame relative to the last link, from the same state (rigid from here on).
        last = bodies[-1]
        self._T_last_world = np.linalg.inv(_pose(data.xpos[last], data.xquat[last]))
        sid = site_id(model, ee_site)
        T_world_site = np.eye(4)
        T_world_site[:3, :3] = data.site_xmat[sid].reshape(3, 3)
        T_world_site[:3, 3] = data.site_xpos[sid]
        self.T_link7_ee = self._T_last_world @ T_world_site

    def T_link7_of(self, T_world_x: FloatArray) -> FloatArray:
        """A frame rigidly attached to the hand, expressed in link 7 (for the hand's geoms)."""
        return self._T_last_world @ T_world_x

    def check_batch(self, Q: FloatArray) -> FloatArray:
        Q = np.asarray(Q, dtype=float)
        if Q.ndim == 1:
            Q = Q[None]
        if Q.ndim != 2 or Q.shape[1] != self.n:
            raise PlanningError(
                f"expected arm configurations of shape (B, {self.n}), got {Q.shape}"
            )
        return Q

    def frames(self, Q: FloatArray) -> ChainFrames:
        """Link frames, joint axes and anchors in the world for configurations Q (B, 7)."""
        Q = self.check_batch(Q)
        B = Q.shape[0]
        Ts = np.empty((B, self.n, 4, 4))
        Ts[:, :, 3, :] = (0.0, 0.0, 0.0, 1.0)
        axes = np.empty((B, self.n, 3))
        origins = np.empty((B, self.n, 3))
        R = np.broadcast_to(self.T_world_base[:3, :3], (B, 3, 3))
        p = np.broadcast_to(self.T_world_base[:3, 3], (B, 3))
        c_all, s_all = np.cos(Q), np.sin(Q)
        for i in range(self.n):
            p = p + R @ self._T_parent_link[i, :3, 3]
            M = R @ self._T_parent_link[i, :3, :3]  # (B, 3, 3) link frame at q_i = 0
            c, s = c_all[:, i, None], s_all[:, i, None]
            if self._z_axis[i]:
                # Rotation about the local z through the origin mixes only columns 0 and 1.
                R = np.empty((B, 3, 3))
                R[:, :, 0] = c * M[:, :, 0] + s * M[:, :, 1]
                R[:, :, 1] = c * M[:, :, 1] - s * M[:, :, 0]
                R[:, :, 2] = M[:, :, 2]
                axes[:, i] = M[:, :, 2]
                origins[:, i] = p
            else:
                a, K = self._axis[i], self._K[i]
                Rj = np.eye(3)[None] + s[..., None] * K[None] + (1.0 - c)[..., None] * (K @ K)[None]
                axes[:, i] = M @ a
                origins[:, i] = M @ self._anchor[i] + p
                offset = self._anchor[i] - Rj @ self._anchor[i]  # (B, 3) in the link frame
                p = p + np.einsum("bij,bj->bi", M, offset)
                R = M @ Rj
            Ts[:, i, :3, :3] = R
            Ts[:, i, :3, 3] = p
        return ChainFrames(Ts, axes, origins)

    def ee_pose(self, Q: FloatArray) -> FloatArray:
        """T_world_ee (B, 4, 4) of the tool frame ee_site."""
        return self.frames(Q).T_world_link[:, -1] @ self.T_link7_ee

    def point_jacobian(
        self, fr: ChainFrames, points_world_m: FloatArray, link: FloatArray
    ) -> FloatArray:
        """Linear Jacobians (B, S, 3, 7) of S points, point s rigidly on arm link `link[s]`.

        Column j of a point on link k is z_j × (p − o_j) for j ≤ k and zero beyond.
        """
        P = points_world_m  # (B, S, 3)
        r = P[:, :, None, :] - fr.origin_world_m[:, None, :, :]  # (B, S, 7, 3)
        cols = np.cross(fr.axis_world[:, None, :, :], r)  # (B, S, 7, 3)
        mask = np.arange(self.n)[None, :] <= np.asarray(link)[:, None]  # (S, 7)
        cols = cols * mask[None, :, :, None]
        return np.swapaxes(cols, 2, 3)

    def ee_jacobian(self, Q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(T_world_ee (B,4,4), J (B,6,7) [linear; angular], world-aligned at the tool origin)."""
        fr = self.frames(Q)
        T = fr.T_world_link[:, -1] @ self.T_link7_ee
        # Every joint moves the tool: column j is z_j × (p − o_j).
        Jv = np.swapaxes(np.cross(fr.axis_world, T[:, None, :3, 3] - fr.origin_world_m), 1, 2)
        Jw = np.swapaxes(fr.axis_world, 1, 2)
        return T, np.concatenate([Jv, Jw], axis=1)


def rotvec_batch(R: FloatArray) -> FloatArray:
    """Rotation vectors (B, 3) of rotation matrices (B, 3, 3) (the batched matrix log)."""
    R = np.asarray(R, dtype=float)
    tr = np.clip((np.trace(R, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    theta = np.arccos(tr)
    w = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], 1)
    s = np.sin(theta)
    small = s < 1e-6
    scale = np.where(small, 0.5, theta / (2.0 * np.where(small, 1.0, s)))
    out = w * scale[:, None]
    near_pi = small & (tr < 0)
    for i in np.nonzero(near_pi)[0]:
        # Near π the skew part vanishes: the axis is the dominant column of (R + I) / 2.
        M = (R[i] + np.eye(3)) / 2.0
        k = int(np.argmax(np.diag(M)))
        axis = M[:, k] / np.sqrt(max(M[k, k], 1e-12))
        out[i] = axis / np.linalg.norm(axis) * theta[i]
    return out
