"""Scene construction: compile a scene's MJCF with the chosen objects and place them by seed."""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import mujoco
import numpy as np

from ._errors import ConfigurationError, UnknownNameError
from ._names import body_id, geom_id, joint_id
from ._spatial import (
    FloatArray,
    invert_transform,
    make_transform,
    matrix_to_quat_wxyz,
    quat_wxyz_to_matrix,
)
from ._spec import SceneSpec

PLACEMENT_MARGIN_M = 0.03  # free gap kept between objects and from the table edge
TARGET_CLEARANCE_M = 0.05  # no object is placed this close to a fixture (the target sheet)


def scene_objects(scene: SceneSpec) -> tuple[str, ...]:
    """Names of the movable objects (free-joint bodies) a scene's MJCF defines, in file order."""
    spec = mujoco.MjSpec.from_file(str(scene.mjcf))
    return tuple(b.name for b in spec.worldbody.bodies if _is_free(b))


def _is_free(body: mujoco.MjsBody) -> bool:
    return any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in body.joints)


def compose_scene(scene: SceneSpec, objects: tuple[str, ...] | None = None) -> mujoco.MjSpec:
    """The scene and its robot as one MjSpec, keeping only `objects` (all when None).

    The robot's spec is the root and the scene is attached to it, so the robot's <option> and
    <visual> hold and its joints and dofs come first in every vector; the scene is attached at
    the inverse of the robot's mount pose (the robot stands at its mount in the world frame).
    Names are kept as written (no prefix): objects and fixtures are public names.
    """
    env = mujoco.MjSpec.from_file(str(scene.mjcf))
    free = {b.name: b for b in env.worldbody.bodies if _is_free(b)}
    if objects is not None:
        unknown = [o for o in objects if o not in free]
        if unknown:
            raise UnknownNameError("object", unknown[0], free)
        for name, body in free.items():
            if name not in objects:
                env.delete(body)
    root = mujoco.MjSpec.from_file(str(scene.robot.mjcf))
    root.modelname = scene.name
    T_mount_world = invert_transform(
        make_transform(
            quat_wxyz_to_matrix(np.asarray(scene.robot_mount_quat_wxyz)),
            np.asarray(scene.robot_mount_pos_m),
        )
    )
    frame = root.worldbody.add_frame(
        pos=T_mount_world[:3, 3], quat=matrix_to_quat_wxyz(T_mount_world[:3, :3])
    )
    with _quiet_empty_prefix_warning():
        root.attach(env, frame=frame, prefix="")
    # The robot's keyframes list qpos for the robot alone; with the scene attached they no
    # longer fit (the World reads the home pose from the robot's own model instead).
    for key in list(root.keys):
        root.delete(key)
    return root


@contextmanager
def _quiet_empty_prefix_warning() -> Iterator[None]:
    """MuJoCo warns (in C, and again as a Python warning) that a spec attached with an empty
    prefix may not save to XML. We never save the composed model, and object and fixture names
    must stay as the scene wrote them, so that one warning is dropped; any other passes on."""
    previous = mujoco.get_mju_user_warning()

    def forward(msg: str) -> None:
        if "empty prefix" not in msg:
            if previous is not None:
                previous(msg)
            else:
                warnings.warn(f"MuJoCo: {msg}", RuntimeWarning, stacklevel=2)

    mujoco.set_mju_user_warning(forward)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Attaching a spec with an empty prefix")
            yield
    finally:
        mujoco.set_mju_user_warning(previous)


def compile_scene(scene: SceneSpec, objects: tuple[str, ...] | None = None) -> mujoco.MjModel:
    """Compile the scene with its robot (see `compose_scene`) and our model settings."""
    with _quiet_empty_prefix_warning():
        model = compose_scene(scene, objects).compile()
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
    scene: SceneSpec,
) -> list[Placement]:
    """Seeded non-overlapping poses on the scene's first surface: yaw and xy vary, resting
    height is kept, every object within `scene.reach_m` of the arm's first joint.

    `data` must hold the scene's nominal poses (after mj_forward at qpos0).
    """
    if not scene.surfaces:
        raise ConfigurationError(f"scene {scene.name!r} has no surface to place objects on")
    table = geom_id(model, scene.surfaces[0])
    t_c = data.geom_xpos[table, :2]
    t_h = model.geom_size[table, :2] - PLACEMENT_MARGIN_M
    shoulder = data.xpos[model.jnt_bodyid[joint_id(model, scene.robot.arm.joints[0])]][:2]
    keepout: list[tuple[FloatArray, FloatArray, FloatArray]] = []
    for fixture in scene.fixtures:
        fid = body_id(model, fixture)
        fp = object_footprint(model, data, fid)
        keepout.append(
            (data.xpos[fid, :2] + fp.center_xy_m, np.eye(2), fp.half_xy_m + TARGET_CLEARANCE_M)
        )
    nominal = {}
    for name in objects:
        bid = body_id(model, name)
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
        layout = _try_layout(order, nominal, rng, t_c, t_h, shoulder, list(keepout), scene.reach_m)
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
    reach_m: float,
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
            if np.linalg.norm(c - shoulder) > reach_m:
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
