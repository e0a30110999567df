"""Grasp envelopes for a World's objects: parameters from the object's geoms, truncated by
the table (the palm keeps a finger clearance above it) and by free space (approach from above
the object's axis, never through the table)."""

from __future__ import annotations

from typing import Literal

import mujoco
import numpy as np

from .._names import body_id
from .._spatial import FloatArray, make_transform
from ._collision import robot_capsules
from ._envelopes import (
    UP,
    Envelope,
    PlaneBand,
    box_envelope,
    cylinder_side_envelope,
    top_envelope,
)
from ._errors import GraspingError
from ._tasks import KinematicState

EnvelopeKind = Literal["auto", "cylinder_side", "top", "box"]
ENVELOPE_KINDS = ("auto", "cylinder_side", "top", "box")


def object_box(world: object, name: str) -> tuple[FloatArray, FloatArray]:
    """T_world_box (the object's orientation, centred on its geoms' bounding box) and its full
    extents [m] in that frame."""
    from .._world import World

    if not isinstance(world, World):
        raise GraspingError(f"expected a robot.World, got {type(world).__name__}")
    if name not in world.objects:
        from .._errors import UnknownNameError

        raise UnknownNameError("object", name, world.objects)
    m, d = world.mj_model, world.clone_data()
    bid = body_id(m, name)
    R_b, p_b = d.xmat[bid].reshape(3, 3), d.xpos[bid]
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for g in np.nonzero(m.geom_bodyid == bid)[0]:
        # Corners of each geom's own bounding box, expressed in the body frame.
        R_g = R_b.T @ d.geom_xmat[g].reshape(3, 3)
        c_g = R_b.T @ (d.geom_xpos[g] - p_b)
        ext = np.abs(R_g) @ _geom_half_extent(int(m.geom_type[g]), m.geom_size[g])
        lo, hi = np.minimum(lo, c_g - ext), np.maximum(hi, c_g + ext)
    centre = p_b + R_b @ (0.5 * (lo + hi))
    return make_transform(R_b.copy(), centre), hi - lo


FINGER_GAP_M = 0.03  # finger tips keep this much above the table (collision d_safe + margin)


def _table(table_z: float | None, clearance: float) -> tuple[PlaneBand, ...]:
    if table_z is None:
        return ()
    return (PlaneBand(UP.copy(), table_z + clearance, np.inf, name="table"),)


def finger_reach_m(world: object) -> float:
    """How far the fingers (at the hand's current joint angles) reach past the palm origin
    along the approach axis [m]: the height the palm must keep above a surface."""
    from .._world import World

    if not isinstance(world, World):
        raise GraspingError(f"expected a robot.World, got {type(world).__name__}")
    s = world.state()
    kin = KinematicState(world.robot, s.q_rad)
    caps = robot_capsules(world.robot)
    a, b = caps.world(kin)
    R, o = kin.pose(kin.frame_id(world.robot_spec.ee_site))
    z = R[:, 2]
    fingers = caps.finger
    reach = np.maximum((a[fingers] - o) @ z, (b[fingers] - o) @ z) + caps.radius[fingers]
    return float(max(reach.max(), 0.0))


def _geom_half_extent(gtype: int, size: FloatArray) -> FloatArray:
    if gtype == mujoco.mjtGeom.mjGEOM_SPHERE:
        return np.full(3, size[0])
    if gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return np.array([size[0], size[0], size[1] + size[0]])
    if gtype == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return np.array([size[0], size[0], size[1]])
    return np.asarray(size[:3], dtype=float)


def object_envelope(world: object, name: str, kind: EnvelopeKind = "auto") -> Envelope:
    """The envelope for grasping object `name`, sized from its geoms and cut by the scene.

    auto: a ball-like object (extents within 25 %) gets a top grasp; a long object whose two
    short extents agree within 25 % (a flashlight, a handle) a cylindrical side grasp about
    its long axis; anything else a box grasp on its upward face.
    """
    from .._world import World

    if kind not in ENVELOPE_KINDS:
        raise GraspingError(f"unknown envelope kind {kind!r}; known: {', '.join(ENVELOPE_KINDS)}")
    T, size = object_box(world, name)
    table_z = world.table_height_m() if isinstance(world, World) else None
    order = np.argsort(size)
    s_small, s_mid, s_long = size[order]
    if kind == "auto":
        if s_long <= 1.25 * s_small:
            kind = "top"
        elif s_mid <= 1.25 * s_small and s_long > 1.5 * s_mid:
            kind = "cylinder_side"
        else:
            kind = "box"
    R, c = T[:3, :3], T[:3, 3]
    # Scene truncation: the palm stays above the table by the open fingers' reach plus a
    # safety gap, and the envelope's far bound reaches at least 5 cm past that height.
    clearance = finger_reach_m(world) + FINGER_GAP_M
    z_min = (table_z if table_z is not None else -np.inf) + clearance
    top_z = c[2] + 0.5 * float(np.abs(R[2]) @ size)
    if kind == "top":
        top = np.array([c[0], c[1], top_z])
        h1 = max(0.12, z_min - top_z + 0.05)
        env = top_envelope(top, radius_xy_m=max(0.25 * s_small, 0.01), height_m=(0.04, h1))
        env = env.truncated(*_table(table_z, clearance))
    elif kind == "cylinder_side":
        axis = R[:, order[2]]
        radius = 0.25 * (s_small + s_mid)
        s1 = max(0.12, z_min - c[2] - radius + 0.05)
        env = cylinder_side_envelope(
            c,
            axis,
            radius,
            s_long,
            standoff_m=(0.03, s1),
            table_z_m=table_z,
            clearance_m=clearance,
            free_dir=UP.copy(),
        )
    else:
        up_axis = int(np.argmax(np.abs(R[2])))
        face = ("+" if R[2, up_axis] > 0 else "-") + "xyz"[up_axis]
        s1 = max(0.12, z_min - top_z + 0.05)
        env = box_envelope(
            T, size, face, standoff_m=(0.03, s1), table_z_m=table_z, clearance_m=clearance
        )
    meta = dict(env.meta)
    meta["object"] = name
    return Envelope(env.kind, env.terms, env.frame, env.pull_dir, meta)
