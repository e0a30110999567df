"""The hand's shape for edge tracking: its primitive geoms in the tool (ee_site) frame.

Everything rigidly attached to the last arm joint moves with the hand: the wrist flange
cylinder, the F/T sensor, the palm, the knuckles and the fingers (whose pose relative to the
palm follows the measured finger joints). The shapes come from the World's compiled model, so
the tracker sees the same robot MuJoCo draws.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from ..._spatial import FloatArray, invert_transform, make_transform
from ._errors import HandTrackingError

VISUAL_GROUPS = (0, 1, 2)  # what the cameras draw (robot/_sensors.py VISIBLE_GROUPS)
_KINDS = {
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
}


@dataclass(frozen=True)
class Primitive:
    """One convex hand geom: `size_m` as MuJoCo gives it (box half-extents; capsule and
    cylinder (radius, half-length along the local z axis)), placed by `T_hand_geom`."""

    name: str
    kind: str  # "box" | "cylinder" | "capsule"
    size_m: FloatArray
    T_hand_geom: FloatArray
    geom_id: int


@dataclass(frozen=True)
class HandGeometry:
    """The hand's primitives in the hand frame (the tool frame `ee_site`) at one finger pose."""

    primitives: tuple[Primitive, ...]
    geom_ids: NDArray[np.int_]  # MuJoCo ids of the geoms above (for ray-cast visibility)
    body_ids: NDArray[np.int_]  # every body rigid with or distal to the last arm link


def hand_bodies(model: mujoco.MjModel, frame_site: str) -> NDArray[np.int_]:
    """The bodies that move with the hand: the subtree of the last jointed body above the site."""
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, frame_site)
    if sid < 0:
        raise HandTrackingError("bad_input", f"the model has no site {frame_site!r}")
    root = int(model.site_bodyid[sid])
    while model.body_jntnum[root] == 0 and model.body_parentid[root] != 0:
        root = int(model.body_parentid[root])
    out = [b for b in range(model.nbody) if _descends(model, b, root)]
    return np.array(out, dtype=int)


def _descends(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False


def hand_geoms(model: mujoco.MjModel, frame_site: str) -> NDArray[np.int_]:
    """Ids of the drawn box, cylinder and capsule geoms that move with the hand."""
    bodies = set(hand_bodies(model, frame_site).tolist())
    out = [
        g
        for g in range(model.ngeom)
        if int(model.geom_bodyid[g]) in bodies
        and model.geom_group[g] in VISUAL_GROUPS
        and int(model.geom_type[g]) in _KINDS
        and model.geom_rgba[g, 3] > 0.0
    ]
    if not out:
        raise HandTrackingError("bad_input", "the hand has no box, cylinder or capsule geoms")
    return np.array(out, dtype=int)


def hand_geometry(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    frame_site: str,
    geoms: NDArray[np.int_] | None = None,
) -> HandGeometry:
    """The hand's primitives relative to `frame_site`, read from `data` after mj_kinematics.

    `data` holds the configuration the tracker believes (its finger joints set the finger
    geoms); only relative poses are used, so the arm joints in it do not matter. `geoms`
    (from `hand_geoms`) saves looking the hand's geoms up again.
    """
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, frame_site)
    ids = hand_geoms(model, frame_site) if geoms is None else geoms
    T_world_hand = make_transform(data.site_xmat[sid].reshape(3, 3), data.site_xpos[sid])
    T_hand_world = invert_transform(T_world_hand)
    prims = []
    for g in ids:
        T_world_geom = make_transform(data.geom_xmat[g].reshape(3, 3), data.geom_xpos[g])
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        kind = _KINDS[int(model.geom_type[g])]
        prims.append(
            Primitive(name, kind, model.geom_size[g].copy(), T_hand_world @ T_world_geom, int(g))
        )
    return HandGeometry(tuple(prims), ids.copy(), hand_bodies(model, frame_site))
