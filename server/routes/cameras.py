"""Camera images: RGB as JPEG; depth as colour-mapped JPEG or 16-bit PNG in millimetres."""

from __future__ import annotations

import io
import itertools
from typing import Annotated, Any, Literal

import numpy as np
from fastapi import APIRouter, HTTPException, Path, Response
from PIL import Image
from pydantic import BaseModel, Field

from robot import CameraSpec, quat_wxyz_to_matrix
from robot.perception.hands import last_hand_overlay

from ..auth import CurrentViewer
from ..models import AUTH_RESPONSES, CameraInfo, Detection, ErrorBody
from ..runtime import Runtime
from ._deps import RuntimeDep

DEPTH_NEAR_M, DEPTH_FAR_M = 0.3, 2.0  # the colour map's span (the console draws its legend)
# A box's 8 corners as sign triples and its 12 edges (corner pairs differing in one axis).
CORNER_SIGNS = np.array(list(itertools.product((-1, 1), repeat=3)), dtype=float)
BOX_EDGES = [
    (i, j)
    for i, j in itertools.combinations(range(8), 2)
    if (np.abs(CORNER_SIGNS[i] - CORNER_SIGNS[j]) > 0).sum() == 1
]

router = APIRouter(tags=["cameras"], responses=AUTH_RESPONSES)
CameraName = Annotated[str, Path(min_length=1, max_length=64)]
NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorBody, "description": "no such camera (or no depth)"}
}


def _camera(rt: Runtime, name: str, kind: Literal["rgb", "depth"] | None = None) -> CameraSpec:
    """The scene robot's camera of that name (404 naming the ones it has)."""
    cameras = {c.name: c for c in rt.world.robot_spec.cameras}
    if name not in cameras:
        raise HTTPException(404, f"unknown camera {name!r}; known: {', '.join(cameras)}")
    if kind == "depth" and cameras[name].kind != "depth":
        depth = [c for c, s in cameras.items() if s.kind == "depth"]
        raise HTTPException(404, f"camera {name!r} has no depth; depth cameras: {', '.join(depth)}")
    return cameras[name]


def colour_map_depth(
    depth_m: np.ndarray, near_m: float = DEPTH_NEAR_M, far_m: float = DEPTH_FAR_M
) -> np.ndarray:
    """Depth as an RGB image (near = warm, far = cool, missing = black)."""
    x = np.clip((np.nan_to_num(depth_m, nan=far_m) - near_m) / (far_m - near_m), 0.0, 1.0)
    rgb = np.stack([1.0 - x, 1.0 - np.abs(2.0 * x - 1.0), x], axis=-1)
    rgb[~np.isfinite(depth_m)] = 0.0
    return np.asarray(rgb * 255, dtype=np.uint8)


@router.get("/api/cameras", response_model=list[CameraInfo])
def list_cameras(rt: RuntimeDep, _: CurrentViewer) -> list[CameraInfo]:
    return [
        CameraInfo(
            name=c.name,
            width=c.width,
            height=c.height,
            kind=c.kind,
            depth_range_m=(DEPTH_NEAR_M, DEPTH_FAR_M) if c.kind == "depth" else None,
        )
        for c in rt.world.robot_spec.cameras
    ]


def project_detections(rt: Runtime, name: str) -> list[Detection]:
    """The running job's localised objects as box outlines in camera `name`'s image.

    Projected through the true camera pose (the pose the image is rendered from), so a
    calibration or localisation error shows as an outline off the object."""
    job = rt.jobs.active
    localized = job.ctx.blackboard.get("localized", None) if job is not None else None
    if not localized:
        return []
    world = rt.world
    if world.cameras is None:
        return []
    K = world.cameras.intrinsics(name)
    T_cam_world = np.linalg.inv(world.T_world_camera(name, believed=False))
    sizes = {o.name: np.asarray(o.size_m, dtype=float) for o in world.objects_info()}
    out = []
    for obj, loc in dict(localized).items():
        pose = loc["pose"]
        T = np.eye(4)
        T[:3, :3] = quat_wxyz_to_matrix(np.asarray(pose["quat_wxyz"], dtype=float))
        T[:3, 3] = pose["pos"]
        half = sizes.get(obj, np.full(3, 0.05)) / 2.0
        corners_obj = CORNER_SIGNS * half
        corners_world = corners_obj @ T[:3, :3].T + T[:3, 3]
        p_cam = corners_world @ T_cam_world[:3, :3].T + T_cam_world[:3, 3]
        if np.any(p_cam[:, 2] >= -1e-3):
            continue  # a corner behind the camera: no meaningful outline
        u = K.cx + K.f_px * p_cam[:, 0] / -p_cam[:, 2]
        v = K.cy - K.f_px * p_cam[:, 1] / -p_cam[:, 2]
        if u.max() < 0 or v.max() < 0 or u.min() > K.width or v.min() > K.height:
            continue  # entirely outside the image
        out.append(
            Detection(
                name=obj,
                score=float(loc.get("score", 0.0)),
                box_px=(float(u.min()), float(v.min()), float(u.max()), float(v.max())),
                outline_px=[(float(a), float(b)) for a, b in zip(u, v, strict=True)],
                edges=BOX_EDGES,
            )
        )
    return out


@router.get("/api/cameras/{name}/detections", response_model=list[Detection], responses=NOT_FOUND)
def detections(name: CameraName, rt: RuntimeDep, _: CurrentViewer) -> list[Detection]:
    """The running job's localised objects drawn into this camera's image (empty when no job
    has localised anything)."""
    _camera(rt, name)
    return project_detections(rt, name)


@router.get(
    "/api/cameras/{name}/image.jpg",
    response_class=Response,
    responses={**NOT_FOUND, 200: {"content": {"image/jpeg": {}}}},
)
def image(name: CameraName, rt: RuntimeDep, _: CurrentViewer) -> Response:
    if _camera(rt, name).kind == "depth":
        pixels = colour_map_depth(rt.world.depth_image(name, noisy=True))
    else:
        pixels = rt.world.render_rgb(name)
    buf = io.BytesIO()
    Image.fromarray(pixels).save(buf, format="JPEG", quality=85)
    return Response(buf.getvalue(), media_type="image/jpeg", headers={"Cache-Control": "no-store"})


@router.get(
    "/api/cameras/{name}/depth.png",
    response_class=Response,
    responses={**NOT_FOUND, 200: {"content": {"image/png": {}}}},
)
def depth(name: CameraName, rt: RuntimeDep, _: CurrentViewer) -> Response:
    """16-bit PNG of z-depth in millimetres; 0 means no return."""
    _camera(rt, name, "depth")
    d = rt.world.depth_image(name, noisy=True)
    mm = np.where(np.isfinite(d), np.clip(d * 1000.0, 0, 65535), 0).astype(np.uint16)
    buf = io.BytesIO()
    Image.fromarray(mm).save(buf, format="PNG")
    return Response(buf.getvalue(), media_type="image/png", headers={"Cache-Control": "no-store"})


Polyline = list[tuple[float, float]]


class HandOverlay(BaseModel):
    """The latest hand track drawn into one camera's image (pixels, origin top-left)."""

    camera: str
    status: Literal["none", "tracked", "not_visible", "not_converged"] = Field(
        ..., description="none: nothing tracked yet, or not in this camera's image"
    )
    t: float | None = Field(None, description="simulated time of the tracked frame [s]")
    probability: float = Field(0.0, description="the convergence classifier's p(converged)")
    fk: list[Polyline] = Field(
        default_factory=list, description="the hand where forward kinematics puts it"
    )
    tracked: list[Polyline] = Field(
        default_factory=list, description="the hand where the stereo cameras see it"
    )
    fk_offset_mm: float | None = Field(None, description="seen − FK hand position [mm]")


@router.get("/api/cameras/{name}/hand_overlay", response_model=HandOverlay, responses=NOT_FOUND)
def hand_overlay(name: CameraName, rt: RuntimeDep, _: CurrentViewer) -> HandOverlay:
    """The last `track_hand` result's hand outlines in this (stereo) camera's image: the FK
    hand and the tracked hand, each one polyline per visible hand edge. Drawn through the
    believed camera pose, so the tracked outline lies on the hand in the image and the FK
    outline shows where the robot believed it was."""
    _camera(rt, name)
    payload = last_hand_overlay(rt.world)
    if payload is None or name not in payload["outlines"]:
        return HandOverlay(camera=name, status="none")
    lines = payload["outlines"][name]
    offset = None
    if payload["T_world_hand"] is not None:
        seen = np.asarray(payload["T_world_hand"])[:3, 3]
        fk = np.asarray(payload["T_world_hand_fk"])[:3, 3]
        offset = round(float(np.linalg.norm(seen - fk)) * 1e3, 2)
    return HandOverlay(
        camera=name,
        status=payload["status"],
        t=float(payload["t"]),
        probability=float(payload["probability"]),
        fk=[[(float(u), float(v)) for u, v in pl] for pl in lines["fk"]],
        tracked=[[(float(u), float(v)) for u, v in pl] for pl in lines["tracked"]],
        fk_offset_mm=offset,
    )
