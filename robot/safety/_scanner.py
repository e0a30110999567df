"""The safety laser scanners: two horizontal 270° scanners at diagonal corners of the chassis
(front-left and rear-right), ray cast in MuJoCo like the navigation lidar (mj_multiRay), but
their own instances at their own height and rate: the safety function must not depend on the
navigation's sensor. Returns that hit the robot itself (forks, arm) are dropped: they block the
beam, as a real scanner's own vehicle does, and are never an intrusion."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from .._spatial import FloatArray
from ._config import SafetyConfig
from ._fields import Contour

_GROUPS = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)  # what cameras see: no helper geoms


@dataclass(frozen=True)
class Mount:
    """A scanner's pose in the base frame: position [m] and the middle of its fan [rad]."""

    x_m: float
    y_m: float
    yaw_rad: float


def corner_mounts(contour: Contour) -> tuple[Mount, Mount]:
    """Front-left corner looking 45° left, rear-right chassis corner looking 135° right: the
    two 270° fans overlap to 360° around the vehicle."""
    w = contour.half_width_m
    return (
        Mount(contour.x_front_m, w, math.radians(45.0)),
        Mount(-0.22, -w, math.radians(-135.0)),
    )


class SafetyScanners:
    """Scans both fans at once: world-frame hit points (N×2) of the current MjData."""

    def __init__(
        self, model: mujoco.MjModel, base_body: str, mounts: tuple[Mount, ...], cfg: SafetyConfig
    ) -> None:
        self._body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, base_body)
        root = model.body_rootid[self._body]
        # Every geom of the robot's own kinematic tree (its forks, its arm) is self.
        self._self_geom = model.body_rootid[model.geom_bodyid] == root
        # The robot's own geoms (arm, gripper, forks): the contour grows to hold them.
        self._robot_geoms = np.nonzero(self._self_geom)[0]
        # Bodies that can be the vehicle's load: the roots of free bodies (a pallet, goods).
        # People are mocap bodies, never load, even when they touch the vehicle.
        self._geom_root = model.body_rootid[model.geom_bodyid]
        free = np.zeros(model.nbody, dtype=bool)
        for j in np.nonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)[0]:
            free[model.jnt_bodyid[j]] = True
        self._free_root = free
        self.mounts = mounts
        half = math.radians(cfg.scanner_fov_deg) / 2.0
        fan = np.linspace(-half, half, cfg.scanner_rays)
        self._local_angles = np.concatenate([m.yaw_rad + fan for m in mounts])
        self._mount_xy = np.repeat(
            np.array([[m.x_m, m.y_m] for m in mounts]), cfg.scanner_rays, axis=0
        )
        self._height = cfg.scanner_height_m
        self._range = cfg.scanner_range_m
        self._n = len(self._local_angles)
        self._geomid = np.zeros(1, dtype=np.int32)
        self._dist = np.zeros(1)

    def scan(
        self, model: mujoco.MjModel, data: mujoco.MjData
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(hits_world N×2, base pose (x, y, yaw) from the chassis body, mount positions in the
        world M×2). One mj_multiRay per scanner (each has its own origin)."""
        b = self._body
        R = data.xmat[b].reshape(3, 3)
        yaw = math.atan2(R[1, 0], R[0, 0])
        base = np.array([data.xpos[b][0], data.xpos[b][1], yaw])
        c, s = math.cos(yaw), math.sin(yaw)
        hits: list[FloatArray] = []
        origins = []
        own = self._self_geom | self._load_geoms(data)
        per = self._n // len(self.mounts)
        for i, m in enumerate(self.mounts):
            ox = base[0] + c * m.x_m - s * m.y_m
            oy = base[1] + s * m.x_m + c * m.y_m
            origins.append((ox, oy))
            a = self._local_angles[i * per : (i + 1) * per] + yaw
            vec = np.column_stack([np.cos(a), np.sin(a), np.zeros(per)]).ravel()
            geomid = np.zeros(per, dtype=np.int32)
            dist = np.zeros(per)
            mujoco.mj_multiRay(
                model,
                data,
                np.array([ox, oy, self._height]),
                vec,
                _GROUPS,
                True,
                b,
                geomid,
                dist,
                None,
                per,
                self._range,
            )
            ok = (geomid >= 0) & (dist <= self._range)
            ok[ok] &= ~own[geomid[ok]]
            hits.append(
                np.column_stack([ox + dist[ok] * np.cos(a[ok]), oy + dist[ok] * np.sin(a[ok])])
            )
        return np.vstack(hits), base, np.array(origins)

    def _load_geoms(self, data: mujoco.MjData) -> np.ndarray:
        """Geoms of the vehicle's load: free bodies in contact with the robot (the pallet on
        the forks sticks out of the chassis outline and, lifted, stands in the scanners'
        plane). A real truck's scanners are mounted or muted so their own load never trips
        them; without this the pallet read as a person beside the arm."""
        mask = np.zeros(len(self._self_geom), dtype=bool)
        n = data.ncon
        if n == 0:
            return mask
        g = data.contact.geom[:n]
        own = self._self_geom[g]
        touching = own[:, 0] ^ own[:, 1]
        if not touching.any():
            return mask
        other = np.where(own[:, 0], g[:, 1], g[:, 0])[touching]
        roots = np.unique(self._geom_root[other])
        roots = roots[self._free_root[roots]]
        if len(roots):
            mask = np.isin(self._geom_root, roots)
        return mask

    def robot_extent(
        self, data: mujoco.MjData, model: mujoco.MjModel, base: FloatArray
    ) -> tuple[float, float, float]:
        """(x_min, x_max, |y|_max) [m] in the base frame of the robot's geoms (their bounding
        boxes): an arm reaching out past the chassis widens the vehicle's contour."""
        g = self._robot_geoms
        c, s = math.cos(base[2]), math.sin(base[2])
        R_base_world = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        R = R_base_world @ data.geom_xmat[g].reshape(-1, 3, 3)  # each geom in the base frame
        aabb = model.geom_aabb[g]
        centre = (data.geom_xpos[g] - np.array([base[0], base[1], 0.0])) @ R_base_world.T
        centre = centre + np.einsum("nij,nj->ni", R, aabb[:, :3])
        half = np.einsum("nij,nj->ni", np.abs(R), aabb[:, 3:])
        x, y = centre[:, 0], centre[:, 1]
        return (
            float((x - half[:, 0]).min()),
            float((x + half[:, 0]).max()),
            float((np.abs(y) + half[:, 1]).max()),
        )
