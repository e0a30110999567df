"""Point clouds: observations from a depth camera, voxel filtering, cropping, robot self-filter."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import NDArray

from .._names import joint_id
from .._sensors import Intrinsics
from .._spatial import FloatArray
from ._errors import PerceptionError

if TYPE_CHECKING:
    from .._world import World

BORDER_PX = 2  # points from pixels this close to the image edge mark a cluster as truncated


@dataclass(frozen=True)
class Observation:
    """One depth view in the (believed) world frame.

    `at_border` flags points from pixels near the image edge: a cluster holding such points
    may continue outside the view. `rgb` (optional) is an aligned colour image of camera
    `rgb_camera` with its own intrinsics and believed pose, for the colour score term.
    """

    points_world_m: FloatArray
    at_border: NDArray[np.bool_]
    camera_centre_world_m: FloatArray
    T_world_camera: FloatArray
    rgb: NDArray[np.uint8] | None = field(default=None, repr=False)
    K_rgb: Intrinsics | None = None
    T_world_rgb: FloatArray | None = None
    # The depth image behind the points (optional): `pixel_index[i]` is point i's flat pixel
    # index in `depth_m` (K.height × K.width). The camera self-calibration needs the image.
    depth_m: NDArray[np.floating] | None = field(default=None, repr=False)
    K: Intrinsics | None = None
    pixel_index: NDArray[np.int_] | None = field(default=None, repr=False)


@dataclass(frozen=True)
class TableModel:
    """What the map knows about the table: its top's centre, half extents and height [m]."""

    centre_xy_m: FloatArray
    half_xy_m: FloatArray
    height_m: float


def check_points(points: object, what: str = "points") -> FloatArray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise PerceptionError("bad_input", f"{what} must be an N×3 array, got shape {p.shape}")
    return p


def observation_from_depth(
    depth: NDArray[np.floating], K: Intrinsics, T_world_cam: FloatArray
) -> Observation:
    """Back-project a z-depth image (NaN = no return) through a camera pose into the world."""
    d = np.asarray(depth, dtype=float)
    if d.shape != (K.height, K.width):
        raise PerceptionError(
            "bad_input", f"depth image must be {K.height}×{K.width} for these intrinsics"
        )
    valid = np.isfinite(d) & (d > 0)
    if not valid.any():
        raise PerceptionError("no_depth", "the depth image is empty (no finite depth pixel)")
    v, u = np.nonzero(valid)
    z = d[v, u]
    pts_cam = np.stack([(u - K.cx) / K.f_px * z, -(v - K.cy) / K.f_px * z, -z], axis=1)
    pts = pts_cam @ T_world_cam[:3, :3].T + T_world_cam[:3, 3]
    border = (u < BORDER_PX) | (v < BORDER_PX)
    border |= (u >= K.width - BORDER_PX) | (v >= K.height - BORDER_PX)
    return Observation(
        pts,
        border,
        T_world_cam[:3, 3].copy(),
        T_world_cam.copy(),
        depth_m=d,
        K=K,
        pixel_index=v * K.width + u,
    )


def voxel_downsample(points: FloatArray, voxel_m: float) -> FloatArray:
    """Centroid of the points in each occupied cubic voxel (order: by voxel key)."""
    p = check_points(points)
    if len(p) == 0:
        return p
    keys = np.floor(p / voxel_m).astype(np.int64)
    _, inv, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    out = np.zeros((len(counts), 3))
    np.add.at(out, inv, p)
    return out / counts[:, None]


def crop_table_region(
    points: FloatArray, table: TableModel, margin_m: float = 0.02, max_height_m: float = 0.35
) -> NDArray[np.bool_]:
    """Mask of points over the table top (±margin) from just below it to max_height above."""
    p = check_points(points)
    inside = np.all(np.abs(p[:, :2] - table.centre_xy_m) <= table.half_xy_m + margin_m, axis=1)
    z = p[:, 2] - table.height_m
    return inside & (z > -0.08) & (z < max_height_m)


def table_model(world: World) -> TableModel:
    """The table top from the scene model (map knowledge, as OpenRAVE held it for the paper)."""
    if not world.scene_spec.surfaces:
        raise PerceptionError("no_table", f"scene {world.scene!r} has no support surface")
    s = world.surface()
    return TableModel(np.array(s.center_xy_m), np.array(s.half_xy_m), s.top_z_m)


def robot_geom_boxes(world: World) -> list[tuple[FloatArray, FloatArray, FloatArray]]:
    """(centre, R_world_box, half extents) of every robot geom at the measured joint angles."""
    m = world.mj_model
    d = world.clone_data()
    s = world.state()
    d.qpos[world.robot_qpos_addresses] = s.q_rad
    mujoco.mj_kinematics(m, d)
    roots = set()
    for j in world.robot_spec.joints:
        roots.add(int(m.body_rootid[m.jnt_bodyid[joint_id(m, j)]]))
    out = []
    for g in range(m.ngeom):
        if int(m.body_rootid[m.geom_bodyid[g]]) not in roots:
            continue
        R = d.geom_xmat[g].reshape(3, 3).copy()
        out.append((d.geom_xpos[g] + R @ m.geom_aabb[g, :3], R, m.geom_aabb[g, 3:].copy()))
    return out


def robot_mask(
    points: FloatArray,
    boxes: list[tuple[FloatArray, FloatArray, FloatArray]],
    margin_m: float = 0.03,
) -> NDArray[np.bool_]:
    """Points within `margin_m` of a robot geom's box (the arm seen by its own head)."""
    p = check_points(points)
    hit = np.zeros(len(p), dtype=bool)
    for c, R, h in boxes:
        r = float(np.linalg.norm(h)) + margin_m
        near = np.nonzero(np.sum((p - c) ** 2, axis=1) < r * r)[0]
        if len(near) == 0:
            continue
        local = (p[near] - c) @ R
        hit[near[np.all(np.abs(local) <= h + margin_m, axis=1)]] = True
    return hit


def observe(world: World, camera: str = "tof", rgb_camera: str | None = None) -> Observation:
    """Capture a depth view (the realism preset's noise, believed extrinsics), minus the robot.

    With `rgb_camera` and working GL an RGB frame rides along for the colour score term.
    """
    assert world.cameras is not None
    depth = world.depth_image(camera, noisy=True)
    obs = observation_from_depth(
        depth, world.cameras.intrinsics(camera), world.T_world_camera(camera, believed=True)
    )
    keep = ~robot_mask(obs.points_world_m, robot_geom_boxes(world))
    if not keep.any():
        raise PerceptionError("no_depth", "the depth camera sees nothing but the robot")
    rgb = K_rgb = T_rgb = None
    if rgb_camera is not None and world.gl_available:
        rgb = world.render_rgb(rgb_camera)
        K_rgb = world.cameras.intrinsics(rgb_camera)
        T_rgb = world.T_world_camera(rgb_camera, believed=True)
    return Observation(
        obs.points_world_m[keep],
        obs.at_border[keep],
        obs.camera_centre_world_m,
        obs.T_world_camera,
        rgb,
        K_rgb,
        T_rgb,
        obs.depth_m,
        obs.K,
        None if obs.pixel_index is None else obs.pixel_index[keep],
    )
