"""Ground truth for scoring human detection: which walkers the safety camera could see.

A walker counts as visible when it is inside the system's coverage (1-20 m, the 100 deg
field, from the true camera pose) and a ray from the camera to its vest's centre meets the
vest first (no rack, pallet or other person in between). Benches and tests score recall and
precision against this; nothing in the detector reads it.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

from ..._names import geom_id
from ...fixtures import WalkerTruth
from ._detect import FIELD_OF_VIEW_RAD, MAX_RANGE_M, MIN_RANGE_M

VEST_HEIGHT_M = 1.17  # the vest band's centre above the floor (robot.fixtures.walker_mjcf)
_VISIBLE = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)


def visible_walkers(world: object, camera: str, walkers: tuple[WalkerTruth, ...]) -> list[str]:
    """Names of the walkers inside the coverage with a clear line of sight to their vest."""
    m = world.mj_model  # type: ignore[attr-defined]
    d = world.clone_data()  # type: ignore[attr-defined]
    T = world.T_world_camera(camera, believed=False)  # type: ignore[attr-defined]
    cam_body = int(m.cam_bodyid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, camera)])
    axis = -T[:3, 2]
    heading = math.atan2(axis[1], axis[0])
    out = []
    geomid = np.zeros(1, dtype=np.int32)
    for w in walkers:
        ray = np.array([w.pos_xy_m[0], w.pos_xy_m[1], VEST_HEIGHT_M]) - T[:3, 3]
        r = float(np.hypot(ray[0], ray[1]))
        bearing = (math.atan2(ray[1], ray[0]) - heading + math.pi) % (2 * math.pi) - math.pi
        if not (MIN_RANGE_M <= r <= MAX_RANGE_M) or abs(bearing) > FIELD_OF_VIEW_RAD / 2:
            continue
        mujoco.mj_ray(m, d, T[:3, 3].copy(), ray, _VISIBLE, 1, cam_body, geomid)
        if geomid[0] == geom_id(m, f"{w.name}_vest"):
            out.append(w.name)
    return out


SEPARATION_CAP_M = 2.0  # separations are measured exactly up to this; farther reads as this
_NEAR_M = 4.0  # a walker's axis this close to the robot's root (xy) is measured exactly


class WalkerProximity:
    """Ground truth of how close the robot came to people: the smallest distance between the
    robot's collision geoms (chassis, forks, arm, gripper; not its load) and any walker's
    (legs, torso, head), and which walkers touch it (MuJoCo contacts). `measure()` on the
    World's state now; a walker farther than `_NEAR_M` from the robot's root reads as
    `SEPARATION_CAP_M` without the geometry."""

    def __init__(self, world: object, walkers: tuple[str, ...]) -> None:
        m = world.mj_model  # type: ignore[attr-defined]
        self._world = world
        spec = world.robot_spec  # type: ignore[attr-defined]
        root_body = int(m.body_rootid[int(m.jnt_bodyid[_joint(m, spec.joints[0])])])
        collide = (m.geom_contype != 0) | (m.geom_conaffinity != 0)
        self._root = root_body
        self._robot = np.nonzero(collide & (m.body_rootid[m.geom_bodyid] == root_body))[0]
        self._robot_set = frozenset(int(g) for g in self._robot)
        self._walker_geoms: dict[str, NDArray[np.int_]] = {}
        self._walker_body: dict[str, int] = {}
        self._geom_walker: dict[int, str] = {}
        for name in walkers:
            b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
            if b < 0:
                raise ValueError(f"no walker body {name!r} in the scene")
            geoms = np.nonzero(collide & (m.geom_bodyid == b))[0]
            self._walker_geoms[name] = geoms
            self._walker_body[name] = int(b)
            for g in geoms:
                self._geom_walker[int(g)] = name

    def measure(self) -> tuple[float, frozenset[str]]:
        """(the smallest robot-walker distance [m], capped at SEPARATION_CAP_M, negative when
        they interpenetrate; the walkers in contact with the robot now)."""
        m = self._world.mj_model  # type: ignore[attr-defined]
        d = self._world.clone_data()  # type: ignore[attr-defined]
        touching = set()
        for i in range(d.ncon):
            g1, g2 = int(d.contact.geom1[i]), int(d.contact.geom2[i])
            if g1 in self._robot_set and g2 in self._geom_walker:
                touching.add(self._geom_walker[g2])
            elif g2 in self._robot_set and g1 in self._geom_walker:
                touching.add(self._geom_walker[g1])
        root_xy = d.xpos[self._root][:2]
        best = SEPARATION_CAP_M
        for name, geoms in self._walker_geoms.items():
            if np.hypot(*(d.xpos[self._walker_body[name]][:2] - root_xy)) > _NEAR_M:
                continue
            for gw in geoms:
                for gr in self._robot:
                    dist = mujoco.mj_geomDistance(m, d, int(gr), int(gw), best, None)
                    best = min(best, float(dist))
        return best, frozenset(touching)


def _joint(m: mujoco.MjModel, name: str) -> int:
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
    if j < 0:
        raise ValueError(f"no joint {name!r} in the scene")
    return int(j)
