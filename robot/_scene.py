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
POSES_PER_OBJECT = 300  # seeded poses drawn (and tested together) per object per attempt
LAYOUT_TRIES = 1000  # whole-layout attempts before a scene is declared too crowded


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


def object_footprint(
    model: mujoco.MjModel, data: mujoco.MjData, body_id: int, with_bodies: tuple[int, ...] = ()
) -> Footprint:
    """World-aligned xy bounds of all the geoms of the body's subtree (a fixture's moving parts
    included) and of `with_bodies`' subtrees at the current pose, relative to the body."""
    roots = {body_id, *with_bodies}
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for g in range(model.ngeom):
        if model.body_rootid[model.geom_bodyid[g]] not in roots:
            continue
        c_local = model.geom_aabb[g, :3]
        h_local = model.geom_aabb[g, 3:]
        R = data.geom_xmat[g].reshape(3, 3)
        c = data.geom_xpos[g] + R @ c_local
        h = np.abs(R) @ h_local
        lo, hi = np.minimum(lo, c - h), np.maximum(hi, c + h)
    body_xy = data.xpos[body_id, :2]
    return Footprint(((lo + hi) / 2)[:2] - body_xy, ((hi - lo) / 2)[:2])


def _overlaps(
    c1: FloatArray, R1: FloatArray, h1: FloatArray, c2: FloatArray, R2: FloatArray, h2: FloatArray
) -> np.ndarray:
    """Separating-axis test of N candidate 2-D oriented boxes against M placed ones: (N, M)
    True where they overlap. c1 (N, 2), R1 (N, 2, 2), h1 (2,); c2 (M, 2), R2 (M, 2, 2),
    h2 (M, 2): centres, rotations and half extents."""
    n, m = len(c1), len(c2)
    d = c2[None, :, :] - c1[:, None, :]  # (N, M, 2)
    # The four candidate separating axes of each pair: both boxes' columns, as rows.
    axes = np.concatenate(
        [
            np.broadcast_to(np.swapaxes(R1, 1, 2)[:, None], (n, m, 2, 2)),
            np.broadcast_to(np.swapaxes(R2, 1, 2)[None], (n, m, 2, 2)),
        ],
        axis=2,
    )  # (N, M, 4, 2)
    r1 = np.abs(np.einsum("nmkx,nxc->nmkc", axes, R1)) @ h1  # (N, M, 4)
    r2 = np.einsum("nmkc,mc->nmk", np.abs(np.einsum("nmkx,mxc->nmkc", axes, R2)), h2)
    gap = np.abs(np.einsum("nmkx,nmx->nmk", axes, d))
    return ~np.any(gap > r1 + r2, axis=2)


def _draw_poses(
    rng: np.random.Generator, t_c: FloatArray, t_h: FloatArray, n: int
) -> tuple[FloatArray, FloatArray]:
    """n (yaw [rad], table xy [m]) draws, bit for bit what n rounds of
    `rng.uniform(-pi, pi)` then `t_c + rng.uniform(-t_h, t_h)` give."""
    u = rng.random(3 * n).reshape(n, 3)
    yaw = -np.pi + (np.pi - -np.pi) * u[:, 0]
    xy = t_c + ((-t_h) + (t_h - (-t_h)) * u[:, 1:])
    return yaw, xy


def _rot2(yaw: FloatArray) -> FloatArray:
    """(N, 2, 2) rotations for N yaws [rad]."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


@dataclass(frozen=True)
class _Reach:
    """An object's reach point (body-relative, world-aligned at rest), its largest horizontal
    distance from the shoulder [m], and the yaw range of its x axis about the bearing from the
    shoulder (None: any) with its x axis' yaw at rest [rad]."""

    xy_m: FloatArray
    reach_m: float
    facing_rad: tuple[float, float] | None = None
    yaw0_rad: float = 0.0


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
    height is kept, every object's footprint centre lies within `scene.reach_m` of the arm's
    first joint, and every `scene.reach_points` point (a handle) within its own reach.

    A fixture's `carried` bodies are not placed on their own: they keep their nominal offset to
    the fixture, whose footprint covers them (the stapler's sheets stay in its jaw).

    `data` must hold the scene's nominal poses (after mj_forward at qpos0).
    """
    reach_points = {r.object: r for r in scene.reach_points}
    carriers = {
        f.name: tuple(c for c in f.carried if c in objects)
        for f in scene.fixtures
        if f.name in objects and f.carried
    }
    carried = {c for cs in carriers.values() for c in cs}
    nominal = {}
    for name in objects:
        bid = body_id(model, name)
        with_bodies = tuple(body_id(model, c) for c in carriers.get(name, ()))
        rp = reach_points.get(name)
        reach = None
        if rp is not None:  # object frame -> body-relative, world-aligned at rest
            R0 = data.xmat[bid].reshape(3, 3)
            xy_m = (R0 @ np.array([*rp.point_obj_m, 0.0]))[:2]
            reach = _Reach(
                xy_m,
                rp.reach_m if rp.reach_m is not None else scene.reach_m,
                rp.facing_rad,
                float(np.arctan2(R0[1, 0], R0[0, 0])),
            )
        fp = object_footprint(model, data, bid, with_bodies)
        if rp is not None and rp.clear_obj_m is not None:
            fp = _with_clearance(fp, data.xmat[bid].reshape(3, 3), rp.clear_obj_m)
        nominal[name] = (data.xpos[bid].copy(), data.xquat[bid].copy(), fp, reach)
    if not randomize or not objects:
        return [Placement(n, nominal[n][0], nominal[n][1]) for n in objects]
    placed = tuple(o for o in objects if o not in carried)
    if not scene.surfaces:
        raise ConfigurationError(f"scene {scene.name!r} has no surface to place objects on")
    table = geom_id(model, scene.surfaces[0])
    t_c = data.geom_xpos[table, :2]
    t_h = model.geom_size[table, :2] - PLACEMENT_MARGIN_M
    shoulder = data.xpos[model.jnt_bodyid[joint_id(model, scene.robot.arm.joints[0])]][:2]
    keepout: list[tuple[FloatArray, FloatArray, FloatArray]] = []
    for fixture in scene.fixtures:
        if fixture.name in objects:  # a free fixture is placed itself, not kept out of
            continue
        fid = body_id(model, fixture.name)
        fp = object_footprint(model, data, fid)
        keepout.append(
            (data.xpos[fid, :2] + fp.center_xy_m, np.eye(2), fp.half_xy_m + TARGET_CLEARANCE_M)
        )
    # Largest footprints first, and whole layouts re-drawn when one gets stuck: a crowded table
    # fills far more reliably than with greedy placement in file order.
    order = sorted(placed, key=lambda n: -float(np.prod(nominal[n][2].half_xy_m)))
    for _ in range(LAYOUT_TRIES):
        layout = _try_layout(order, nominal, rng, t_c, t_h, shoulder, list(keepout), scene.reach_m)
        if layout is not None:
            for carrier, cs in carriers.items():
                for c in cs:
                    layout[c] = _carry(layout[carrier], nominal[carrier], nominal[c], c)
            return [layout[n] for n in objects]
    raise ConfigurationError(
        f"could not place {len(objects)} objects without overlap; use fewer objects"
    )


def _with_clearance(
    fp: Footprint, R0: FloatArray, box_obj_m: tuple[float, float, float, float]
) -> Footprint:
    """The footprint grown to cover a box given in the object's frame (at its rest pose R0):
    the bounds of the footprint and of the box's corners, world-aligned as footprints are."""
    x_lo, x_hi, y_lo, y_hi = box_obj_m
    corners = np.array([[x, y, 0.0] for x in (x_lo, x_hi) for y in (y_lo, y_hi)]) @ R0.T
    lo = np.minimum(fp.center_xy_m - fp.half_xy_m, corners[:, :2].min(axis=0))
    hi = np.maximum(fp.center_xy_m + fp.half_xy_m, corners[:, :2].max(axis=0))
    return Footprint((lo + hi) / 2.0, (hi - lo) / 2.0)


def _try_layout(
    order: list[str],
    nominal: dict[str, tuple[FloatArray, FloatArray, Footprint, _Reach | None]],
    rng: np.random.Generator,
    t_c: FloatArray,
    t_h: FloatArray,
    shoulder: FloatArray,
    keepout: list[tuple[FloatArray, FloatArray, FloatArray]],
    reach_m: float,
) -> dict[str, Placement] | None:
    """One attempt at a whole layout. Per object, a batch of seeded poses is tested at once (on
    the table, the centre within `reach_m` and the reach point within its own, clear of
    everything placed) and the first that passes is taken, as drawing one pose at a time
    would take it. None when some object has no pose left."""
    out: dict[str, Placement] = {}
    for name in order:
        pos0, quat0, fp, reach = nominal[name]
        half = fp.half_xy_m + PLACEMENT_MARGIN_M / 2
        before = rng.bit_generator.state
        yaw, xy = _draw_poses(rng, t_c, t_h, POSES_PER_OBJECT)
        if reach is not None and reach.facing_rad is not None:
            # The same uniform draw mapped into the facing range about the bearing.
            lo, hi = reach.facing_rad
            bearing = np.arctan2(xy[:, 1] - shoulder[1], xy[:, 0] - shoulder[0])
            u = (yaw + np.pi) / (2.0 * np.pi)
            yaw = bearing + lo + (hi - lo) * u - reach.yaw0_rad
        R = _rot2(yaw)
        c = xy + R @ fp.center_xy_m
        ok = np.all(np.abs(R) @ fp.half_xy_m <= t_h - np.abs(c - t_c), axis=1)
        ok &= np.linalg.norm(c - shoulder, axis=1) <= reach_m
        if reach is not None:
            ok &= np.linalg.norm(xy + R @ reach.xy_m - shoulder, axis=1) <= reach.reach_m
        c2 = np.array([k[0] for k in keepout]).reshape(-1, 2)
        R2 = np.array([k[1] for k in keepout]).reshape(-1, 2, 2)
        h2 = np.array([k[2] for k in keepout]).reshape(-1, 2)
        ok &= ~np.any(_overlaps(c, R, half, c2, R2, h2), axis=1)
        passing = np.flatnonzero(ok)
        if passing.size == 0:
            return None
        i = int(passing[0])
        # Consume only the draws up to the pose taken, as drawing one pose at a time and
        # stopping at the first that fits does: a scene without reach points is laid out as
        # it always was.
        rng.bit_generator.state = before
        rng.random(3 * (i + 1))  # _draw_poses' three doubles per pose
        keepout.append((c[i], R[i], half))
        q_yaw = np.array([np.cos(yaw[i] / 2), 0.0, 0.0, np.sin(yaw[i] / 2)])
        out[name] = Placement(
            name, np.array([xy[i, 0], xy[i, 1], pos0[2]]), _quat_mul(q_yaw, quat0)
        )
    return out


def _carry(
    carrier: Placement,
    carrier0: tuple[FloatArray, FloatArray, Footprint, _Reach | None],
    body0: tuple[FloatArray, FloatArray, Footprint, _Reach | None],
    name: str,
) -> Placement:
    """Where a carried body goes: moved with its carrier by the carrier's placement (a turn
    about world z and a shift), so it keeps its nominal pose relative to the carrier."""
    q_turn = _quat_mul(carrier.quat_wxyz, _quat_conj(carrier0[1]))  # a yaw: heights are kept
    R = quat_wxyz_to_matrix(q_turn)
    pos = carrier.pos_m + R @ (body0[0] - carrier0[0])
    return Placement(name, pos, _quat_mul(q_turn, body0[1]))


def _quat_conj(q: FloatArray) -> FloatArray:
    return np.array([q[0], -q[1], -q[2], -q[3]])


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


def place_floor_objects(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    scene: SceneSpec,
    objects: tuple[str, ...],
    rng: np.random.Generator,
) -> None:
    """Shift and turn each of the scene's floor objects (pallets) about its nominal pose by
    the seeded uniform offsets its `FloorObject` allows (all drawn, present or not, so one
    object's pose does not depend on which others are loaded)."""
    for fo in scene.floor_objects:
        d = rng.uniform(-1.0, 1.0, 3)
        if fo.name not in objects:
            continue
        b = body_id(model, fo.name)
        a = model.jnt_qposadr[model.body_jntadr[b]]
        data.qpos[a] += d[0] * fo.spread_xy_m
        data.qpos[a + 1] += d[1] * fo.spread_xy_m
        yaw = d[2] * fo.spread_yaw_rad
        q0 = data.qpos[a + 3 : a + 7].copy()
        qz = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
        w0, x0, y0, z0 = qz
        w1, x1, y1, z1 = q0
        data.qpos[a + 3 : a + 7] = (
            w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1,
            w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
            w0 * y1 - x0 * z1 + y0 * w1 + z0 * x1,
            w0 * z1 + x0 * y1 - y0 * x1 + z0 * w1,
        )
