"""Scene construction: compile a scene's MJCF with the chosen objects and place them by seed."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ._assets import ARM_JOINTS, TABLE_GEOM, scene_path
from ._errors import ConfigurationError, UnknownNameError
from ._spatial import FloatArray

PLACEMENT_MARGIN_M = 0.03  # free gap kept between objects and from the table edge
TARGET_CLEARANCE_M = 0.05  # no object is placed this close to the target sheet
REACH_M = 0.80  # objects are placed within this horizontal distance of the shoulder


def scene_objects(scene: str) -> tuple[str, ...]:
    """Names of the movable objects (free-joint bodies) a scene defines, in file order."""
    spec = mujoco.MjSpec.from_file(str(scene_path(scene)))
    return tuple(b.name for b in spec.worldbody.bodies if _is_free(b))


def _is_free(body: mujoco.MjsBody) -> bool:
    return any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in body.joints)


def compile_scene(scene: str, objects: tuple[str, ...] | None) -> mujoco.MjModel:
    """Compile the scene keeping only `objects` (all when None); unknown names are an error."""
    spec = mujoco.MjSpec.from_file(str(scene_path(scene)))
    free = {b.name: b for b in spec.worldbody.bodies if _is_free(b)}
    if objects is not None:
        unknown = [o for o in objects if o not in free]
        if unknown:
            raise UnknownNameError("object", unknown[0], free)
        for name, body in free.items():
            if name not in objects:
                spec.delete(body)
    # Keyframes list qpos for every object; with objects removed they no longer fit.
    for key in list(spec.keys):
        spec.delete(key)
    model = spec.compile()
    # Shadows dominate software-GL rendering cost (FACTS.md): off, an RGB frame costs half.
    model.vis.quality.shadowsize = 0
    # Islands at rest sleep (MuJoCo 4) and wake on contact: resting objects cost nothing, which
    # took the bench scene from rtf ~17 to ~30 with the controller running. A pushed object
    # still moves (measured: 90 mm push either way), so grasping is unaffected.
    model.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    return model


@dataclass(frozen=True)
class Footprint:
    """An object's table footprint at its resting orientation: an OBB in the body's xy."""

    center_xy_m: FloatArray  # footprint centre relative to the body origin (world-aligned)
    half_xy_m: FloatArray  # half extents along world x and y at yaw 0


def object_footprint(model: mujoco.MjModel, data: mujoco.MjData, body_id: int) -> Footprint:
    """World-aligned xy bounds of all the body's geoms at the current pose, body-relative."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for g in range(model.ngeom):
        if model.geom_bodyid[g] != body_id:
            continue
        c_local = model.geom_aabb[g, :3]
        h_local = model.geom_aabb[g, 3:]
        R = data.geom_xmat[g].reshape(3, 3)
        c = data.geom_xpos[g] + R @ c_local
        h = np.abs(R) @ h_local
        lo, hi = np.minimum(lo, c - h), np.maximum(hi, c + h)
    body_xy = data.xpos[body_id, :2]
    return Footprint(((lo + hi) / 2)[:2] - body_xy, ((hi - lo) / 2)[:2])


def _obb_overlap(
    c1: FloatArray, R1: FloatArray, h1: FloatArray, c2: FloatArray, R2: FloatArray, h2: FloatArray
) -> bool:
    """Separating-axis test for two 2-D oriented boxes (centres, rotations, half extents)."""
    d = c2 - c1
    for axis in (R1[:, 0], R1[:, 1], R2[:, 0], R2[:, 1]):
        r1 = h1[0] * abs(axis @ R1[:, 0]) + h1[1] * abs(axis @ R1[:, 1])
        r2 = h2[0] * abs(axis @ R2[:, 0]) + h2[1] * abs(axis @ R2[:, 1])
        if abs(d @ axis) > r1 + r2:
            return False
    return True


def _rot2(yaw: float) -> FloatArray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class Placement:
    name: str
    pos_m: FloatArray
    quat_wxyz: FloatArray


def place_objects(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    objects: tuple[str, ...],
    rng: np.random.Generator,
    randomize: bool,
) -> list[Placement]:
    """Seeded non-overlapping poses on the table top: yaw and xy vary, resting height is kept.

    `data` must hold the scene's nominal poses (after mj_forward at qpos0).
    """
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
    if table < 0:
        raise ConfigurationError(f"scene has no {TABLE_GEOM!r} geom to place objects on")
    t_c = data.geom_xpos[table, :2]
    t_h = model.geom_size[table, :2] - PLACEMENT_MARGIN_M
    shoulder = data.xpos[
        model.jnt_bodyid[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, ARM_JOINTS[0])]
    ][:2]
    keepout: list[tuple[FloatArray, FloatArray, FloatArray]] = []
    target = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "target_paper")
    if target >= 0:
        fp = object_footprint(model, data, target)
        keepout.append(
            (data.xpos[target, :2] + fp.center_xy_m, np.eye(2), fp.half_xy_m + TARGET_CLEARANCE_M)
        )
    nominal = {}
    for name in objects:
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        nominal[name] = (
            data.xpos[bid].copy(),
            data.xquat[bid].copy(),
            object_footprint(model, data, bid),
        )
    if not randomize:
        return [Placement(n, nominal[n][0], nominal[n][1]) for n in objects]
    # Largest footprints first, and whole layouts re-drawn when one gets stuck: a crowded table
    # fills far more reliably than with greedy placement in file order.
    order = sorted(objects, key=lambda n: -float(np.prod(nominal[n][2].half_xy_m)))
    for _ in range(200):
        layout = _try_layout(order, nominal, rng, t_c, t_h, shoulder, list(keepout))
        if layout is not None:
            return [layout[n] for n in objects]
    raise ConfigurationError(
        f"could not place {len(objects)} objects without overlap; use fewer objects"
    )


def _try_layout(
    order: list[str],
    nominal: dict[str, tuple[FloatArray, FloatArray, Footprint]],
    rng: np.random.Generator,
    t_c: FloatArray,
    t_h: FloatArray,
    shoulder: FloatArray,
    keepout: list[tuple[FloatArray, FloatArray, FloatArray]],
) -> dict[str, Placement] | None:
    out: dict[str, Placement] = {}
    for name in order:
        pos0, quat0, fp = nominal[name]
        half = fp.half_xy_m + PLACEMENT_MARGIN_M / 2
        for _ in range(300):
            yaw = rng.uniform(-np.pi, np.pi)
            xy = t_c + rng.uniform(-t_h, t_h)
            R = _rot2(yaw)
            c = xy + R @ fp.center_xy_m
            if not np.all(np.abs(R) @ fp.half_xy_m <= t_h - np.abs(c - t_c)):
                continue
            if np.linalg.norm(c - shoulder) > REACH_M:
                continue
            if not any(_obb_overlap(c, R, half, c2, R2, h2) for c2, R2, h2 in keepout):
                break
        else:
            return None
        keepout.append((c, R, half))
        q_yaw = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
        out[name] = Placement(name, np.array([xy[0], xy[1], pos0[2]]), _quat_mul(q_yaw, quat0))
    return out


def _quat_mul(a: FloatArray, b: FloatArray) -> FloatArray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )
