"""Kinematics and dynamics of the robot from the same MJCF MuJoCo simulates, through pinocchio."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from ._errors import ConfigurationError, UnknownNameError
from ._names import joint_id, model_id
from ._spatial import FloatArray, matrix_to_quat_wxyz, quat_wxyz_to_matrix
from ._spec import RobotSpec


class RobotModel:
    """pinocchio model of a robot's joints, in its spec's order (arm, gripper, neck, base).

    Every method takes and returns vectors in MuJoCo's conventions and that order, so callers
    never see pinocchio's joint ordering: q holds each joint's qpos (a free joint: position and
    a wxyz quaternion, 7 numbers), v and torques each joint's qvel (a free joint: linear velocity
    in the world frame, angular in the body frame, 6 numbers), so nq != nv with a free base.
    Robots of 1-DOF joints only (hinge, slide; a planar base is slide-slide-hinge) take the
    plain reordering path and nothing else.
    """

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        xml_path = spec.mjcf
        self.model: pin.Model = pin.buildModelFromMJCF(str(xml_path))
        self.data: pin.Data = self.model.createData()
        self.joint_names: tuple[str, ...] = spec.joints
        q_idx: list[int] = []
        v_idx: list[int] = []
        # Free joints: (offset in our q, offset in our v, offset in pinocchio's q).
        self._free: list[tuple[int, int, int]] = []
        for name in self.joint_names:
            if not self.model.existJointName(name):
                raise UnknownNameError("joint in the robot MJCF", name, self.model.names[1:])
            j = self.model.joints[self.model.getJointId(name)]
            if j.nq == 7 and j.nv == 6:
                self._free.append((len(q_idx), len(v_idx), j.idx_q))
            elif not (j.nq == 1 and j.nv == 1):
                raise ConfigurationError(
                    f"joint {name!r} has nq={j.nq}, nv={j.nv}: only hinge, slide and free "
                    "joints are supported"
                )
            q_idx.extend(range(j.idx_q, j.idx_q + j.nq))
            v_idx.extend(range(j.idx_v, j.idx_v + j.nv))
        self.nq, self.nv = len(q_idx), len(v_idx)
        if self.model.nq != self.nq or self.model.nv != self.nv:
            raise UnknownNameError(
                f"robot joint set of {spec.name!r}", sorted(self.model.names[1:]), self.joint_names
            )
        self._pin_q_idx = np.array(q_idx, dtype=int)
        self._pin_idx = np.array(v_idx, dtype=int)
        # The arm's joints in our v vectors (the arm comes first, a free base last, so these
        # are the arm's q indices too).
        self.arm_idx = np.arange(self.nv)[spec.arm_slice]
        self.q_lower = self.model.lowerPositionLimit[self._pin_q_idx].copy()
        self.q_upper = self.model.upperPositionLimit[self._pin_q_idx].copy()
        self._site_frames: dict[str, int] = {}
        sites = tuple(s for s in (spec.ee_site, spec.grasp_site) if s is not None)
        self._add_mjcf_frames(xml_path, sites, spec.camera_names)
        self._frame_ids: dict[str, int] = dict(self._site_frames)
        self._q_pin = np.zeros(self.model.nq)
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
            oid = model_id(mj_model, "site" if kind == mujoco.mjtObj.mjOBJ_SITE else "camera", name)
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

    @property
    def pin_v_indices(self) -> np.ndarray:
        """Where each of our velocity entries sits in pinocchio's v (for code in robot/ that
        calls pinocchio directly, e.g. the stack of tasks' batched Jacobians)."""
        return self._pin_idx

    # -- vector reordering ------------------------------------------------------------------
    def _to_pin(self, x: FloatArray, out: FloatArray) -> FloatArray:
        """A v-sized vector (velocity, acceleration, torque) in pinocchio's order; with a free
        joint, only a velocity is meaningful here (see `_v_to_pin`)."""
        out[self._pin_idx] = x
        return out

    def _q_to_pin(self, q: FloatArray) -> FloatArray:
        out = self._q_pin
        out[self._pin_q_idx] = q
        for iq, _, pq in self._free:
            w, x, y, z = q[iq + 3 : iq + 7]  # MuJoCo wxyz -> pinocchio xyzw
            out[pq + 3 : pq + 7] = (x, y, z, w)
        return out

    def _free_rotations(self, q: FloatArray) -> list[FloatArray]:
        """R_world_body of each free joint at q (MuJoCo's linear free velocity is world-frame,
        pinocchio's is body-frame: v_pin = R^T v_mj)."""
        return [quat_wxyz_to_matrix(q[iq + 3 : iq + 7]) for iq, _, _ in self._free]

    def _v_to_pin(self, q: FloatArray, v: FloatArray, out: FloatArray) -> FloatArray:
        out[self._pin_idx] = v
        for (_, iv, _), R in zip(self._free, self._free_rotations(q), strict=True):
            out[self._pin_idx[iv : iv + 3]] = R.T @ v[iv : iv + 3]
        return out

    def _a_to_pin(self, q: FloatArray, v: FloatArray, a: FloatArray, out: FloatArray) -> FloatArray:
        """d/dt of the pinocchio velocity: a_lin_body = R^T a_lin_world - omega x v_lin_body."""
        out[self._pin_idx] = a
        for (_, iv, _), R in zip(self._free, self._free_rotations(q), strict=True):
            w = v[iv + 3 : iv + 6]
            v_b = R.T @ v[iv : iv + 3]
            out[self._pin_idx[iv : iv + 3]] = R.T @ a[iv : iv + 3] - np.cross(w, v_b)
        return out

    def _from_pin(self, x: FloatArray, q: FloatArray | None = None) -> FloatArray:
        """A generalised force (or a Jacobian's columns, along axis -1) back in our order:
        tau_mj = T^T tau_pin with T = dv_pin/dv_mj = blockdiag(R^T, I) at free joints."""
        out = np.asarray(x)[..., self._pin_idx]
        if self._free and q is not None:
            out = out.copy()
            for (_, iv, _), R in zip(self._free, self._free_rotations(q), strict=True):
                out[..., iv : iv + 3] = out[..., iv : iv + 3] @ R.T
        return out

    def frame_id(self, frame: str) -> int:
        """pinocchio frame id of a site, camera or body name."""
        fid = self._frame_ids.get(frame)
        if fid is not None:
            return fid
        if self.model.existFrame(frame):
            fid = int(self.model.getFrameId(frame))
            self._frame_ids[frame] = fid
            return fid
        raise UnknownNameError("frame", frame, [f.name for f in self.model.frames])

    # -- kinematics -------------------------------------------------------------------------
    def frame_pose(self, q: FloatArray, frame: str | None = None) -> FloatArray:
        """T_world_frame (4×4) at configuration q [rad | m]; the end-effector site by default."""
        fid = self.frame_id(self.spec.ee_site if frame is None else frame)
        qp = self._q_to_pin(q)
        pin.framesForwardKinematics(self.model, self.data, qp)
        return np.array(self.data.oMf[fid].homogeneous)

    def frame_pose_wxyz(
        self, q: FloatArray, frame: str | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Position [m] and orientation (w, x, y, z) of a frame in the world."""
        T = self.frame_pose(q, frame)
        return T[:3, 3].copy(), matrix_to_quat_wxyz(T[:3, :3])

    def frame_jacobian(self, q: FloatArray, frame: str | None = None) -> FloatArray:
        """6×nv Jacobian [linear; angular] of the frame origin, in world-aligned axes, with
        respect to our velocity vector (MuJoCo's qvel convention)."""
        fid = self.frame_id(self.spec.ee_site if frame is None else frame)
        qp = self._q_to_pin(q)
        J = pin.computeFrameJacobian(
            self.model, self.data, qp, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return self._from_pin(J, q)

    # -- dynamics ---------------------------------------------------------------------------
    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """Joint-space inertia M(q), symmetric (pinocchio's CRBA fills one triangle)."""
        qp = self._q_to_pin(q)
        M = np.array(pin.crba(self.model, self.data, qp))
        M = np.triu(M) + np.triu(M, 1).T
        M = M[np.ix_(self._pin_idx, self._pin_idx)]
        for (_, iv, _), R in zip(self._free, self._free_rotations(q), strict=True):
            T = np.eye(self.nv)
            T[iv : iv + 3, iv : iv + 3] = R.T
            M = T.T @ M @ T
        return M

    def rnea(self, q: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """Inverse dynamics τ = M(q) a + C(q, v) v + g(q) (paper eq. 6 without the feedback)."""
        if self._free:
            vp = self._v_to_pin(q, v, self._v_pin)
            ap = self._a_to_pin(q, v, a, self._a_pin)
        else:
            vp, ap = self._to_pin(v, self._v_pin), self._to_pin(a, self._a_pin)
        tau = pin.rnea(self.model, self.data, self._q_to_pin(q), vp, ap)
        return self._from_pin(tau, q)

    def bias(self, q: FloatArray, v: FloatArray) -> FloatArray:
        """Coriolis, centrifugal and gravity torques C(q, v) v + g(q)."""
        return self.rnea(q, v, np.zeros(self.nv))

    def gravity(self, q: FloatArray) -> FloatArray:
        """Gravity torques g(q)."""
        qp = self._q_to_pin(q)
        return self._from_pin(pin.computeGeneralizedGravity(self.model, self.data, qp), q)


def robot_joint_limits(spec: RobotSpec) -> dict[str, tuple[float, float]]:
    """Position limits of every 1-DOF robot joint by name, from the MJCF (validating commands)."""
    return _joint_limits(spec.mjcf, spec.joints)


@lru_cache(maxsize=8)
def _joint_limits(mjcf: Path, joints: tuple[str, ...]) -> dict[str, tuple[float, float]]:
    m = mujoco.MjModel.from_xml_path(str(mjcf))
    out = {}
    for name in joints:
        j = joint_id(m, name)
        if int(m.jnt_type[j]) in (
            int(mujoco.mjtJoint.mjJNT_HINGE),
            int(mujoco.mjtJoint.mjJNT_SLIDE),
        ):
            out[name] = (float(m.jnt_range[j, 0]), float(m.jnt_range[j, 1]))
    return out
