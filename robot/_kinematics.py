"""Kinematics and dynamics of the robot from the same MJCF MuJoCo simulates, through pinocchio."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from ._assets import ARM_JOINTS, CAMERA_NAMES, EE_SITE, GRASP_SITE, ROBOT_JOINTS, ROBOT_XML
from ._errors import UnknownNameError
from ._spatial import FloatArray, matrix_to_quat_wxyz


class RobotModel:
    """pinocchio model of the robot's joints, ordered as ROBOT_JOINTS (q and v alike).

    Every method takes and returns vectors in that order, so callers never see pinocchio's own
    joint ordering. All robot joints are 1-DOF (hinge or slide), so nq == nv.
    """

    def __init__(self, xml_path: Path = ROBOT_XML) -> None:
        self.model: pin.Model = pin.buildModelFromMJCF(str(xml_path))
        self.data: pin.Data = self.model.createData()
        self.joint_names: tuple[str, ...] = ROBOT_JOINTS
        self.nv = len(self.joint_names)
        # Index of each of our joints in pinocchio's q/v vectors.
        idx = []
        for name in self.joint_names:
            if not self.model.existJointName(name):
                raise UnknownNameError("joint in the robot MJCF", name, self.model.names[1:])
            jid = self.model.getJointId(name)
            idx.append(self.model.joints[jid].idx_v)
        self._pin_idx = np.array(idx, dtype=int)
        if self.model.nq != self.nv or self.model.nv != self.nv:
            raise UnknownNameError("robot joint set", sorted(self.model.names[1:]), ROBOT_JOINTS)
        self.arm_idx = np.array([self.joint_names.index(j) for j in ARM_JOINTS], dtype=int)
        self.q_lower = self.model.lowerPositionLimit[self._pin_idx].copy()
        self.q_upper = self.model.upperPositionLimit[self._pin_idx].copy()
        self._site_frames: dict[str, int] = {}
        self._add_mjcf_frames(xml_path, (EE_SITE, GRASP_SITE), CAMERA_NAMES)
        self._q_pin = np.zeros(self.nv)
        self._v_pin = np.zeros(self.nv)
        self._a_pin = np.zeros(self.nv)

    def _add_mjcf_frames(
        self, xml_path: Path, sites: tuple[str, ...], cameras: tuple[str, ...]
    ) -> None:
        """Give pinocchio an operational frame for each MJCF site and camera we compute with.

        The pose relative to the owning body is read from MuJoCo's compiled model, so both
        engines agree on where the tool and camera frames are. (pinocchio 4.1 parses sites
        itself but drops the offset of an intermediate fixed body: ee_site came out 6 cm short.)
        """
        mj_model = mujoco.MjModel.from_xml_path(str(xml_path))
        items = [(s, mujoco.mjtObj.mjOBJ_SITE) for s in sites]
        items += [(c, mujoco.mjtObj.mjOBJ_CAMERA) for c in cameras]
        for name, kind in items:
            oid = mujoco.mj_name2id(mj_model, kind, name)
            if oid < 0:
                continue
            if kind == mujoco.mjtObj.mjOBJ_SITE:
                body_id, pos, wxyz = (
                    mj_model.site_bodyid[oid],
                    mj_model.site_pos[oid],
                    mj_model.site_quat[oid],
                )
            else:
                body_id, pos, wxyz = (
                    mj_model.cam_bodyid[oid],
                    mj_model.cam_pos[oid],
                    mj_model.cam_quat[oid],
                )
            body = mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_BODY, body_id)
            parent_frame = self.model.getFrameId(body)
            parent = self.model.frames[parent_frame]
            # pin.Quaternion's 4-scalar constructor takes (w, x, y, z), like MuJoCo.
            w, x, y, z = (float(c) for c in wxyz)
            placement = parent.placement * pin.SE3(
                pin.Quaternion(w, x, y, z).matrix(), np.array(pos, dtype=float)
            )
            frame = pin.Frame(
                f"{name}@mjcf", parent.parentJoint, parent_frame, placement, pin.OP_FRAME
            )
            self._site_frames[name] = self.model.addFrame(frame)
        self.data = self.model.createData()

    # -- vector reordering ------------------------------------------------------------------
    def _to_pin(self, x: FloatArray, out: FloatArray) -> FloatArray:
        out[self._pin_idx] = x
        return out

    def _from_pin(self, x: FloatArray) -> FloatArray:
        return np.asarray(x)[self._pin_idx]

    def frame_id(self, frame: str) -> int:
        """pinocchio frame id of a site or body name."""
        if frame in self._site_frames:
            return self._site_frames[frame]
        if self.model.existFrame(frame):
            return int(self.model.getFrameId(frame))
        raise UnknownNameError("frame", frame, [f.name for f in self.model.frames])

    # -- kinematics -------------------------------------------------------------------------
    def frame_pose(self, q: FloatArray, frame: str = EE_SITE) -> FloatArray:
        """T_world_frame (4×4) at configuration q [rad | m]."""
        fid = self.frame_id(frame)
        qp = self._to_pin(q, self._q_pin)
        pin.framesForwardKinematics(self.model, self.data, qp)
        return np.array(self.data.oMf[fid].homogeneous)

    def frame_pose_wxyz(self, q: FloatArray, frame: str = EE_SITE) -> tuple[FloatArray, FloatArray]:
        """Position [m] and orientation (w, x, y, z) of a frame in the world."""
        T = self.frame_pose(q, frame)
        return T[:3, 3].copy(), matrix_to_quat_wxyz(T[:3, :3])

    def frame_jacobian(self, q: FloatArray, frame: str = EE_SITE) -> FloatArray:
        """6×nv Jacobian [linear; angular] of the frame origin, in world-aligned axes."""
        fid = self.frame_id(frame)
        qp = self._to_pin(q, self._q_pin)
        J = pin.computeFrameJacobian(
            self.model, self.data, qp, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return np.asarray(J)[:, self._pin_idx]

    # -- dynamics ---------------------------------------------------------------------------
    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """Joint-space inertia M(q), symmetric (pinocchio's CRBA fills one triangle)."""
        qp = self._to_pin(q, self._q_pin)
        M = np.array(pin.crba(self.model, self.data, qp))
        M = np.triu(M) + np.triu(M, 1).T
        return M[np.ix_(self._pin_idx, self._pin_idx)]

    def rnea(self, q: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """Inverse dynamics τ = M(q) a + C(q, v) v + g(q) (paper eq. 6 without the feedback)."""
        tau = pin.rnea(
            self.model,
            self.data,
            self._to_pin(q, self._q_pin),
            self._to_pin(v, self._v_pin),
            self._to_pin(a, self._a_pin),
        )
        return self._from_pin(tau)

    def bias(self, q: FloatArray, v: FloatArray) -> FloatArray:
        """Coriolis, centrifugal and gravity torques C(q, v) v + g(q)."""
        return self.rnea(q, v, np.zeros(self.nv))

    def gravity(self, q: FloatArray) -> FloatArray:
        """Gravity torques g(q)."""
        qp = self._to_pin(q, self._q_pin)
        return self._from_pin(pin.computeGeneralizedGravity(self.model, self.data, qp))


@lru_cache(maxsize=1)
def robot_joint_limits() -> dict[str, tuple[float, float]]:
    """Position limits of every robot joint by name, from the MJCF (for validating commands)."""
    m = mujoco.MjModel.from_xml_path(str(ROBOT_XML))
    out = {}
    for name in ROBOT_JOINTS:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        out[name] = (float(m.jnt_range[j, 0]), float(m.jnt_range[j, 1]))
    return out
