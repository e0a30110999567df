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
