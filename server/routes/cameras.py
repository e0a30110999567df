"""Camera images: RGB as JPEG; depth as colour-mapped JPEG or 16-bit PNG in millimetres."""

from __future__ import annotations

import io
from typing import Annotated, Any, Literal

import numpy as np
from fastapi import APIRouter, HTTPException, Path, Response
from PIL import Image

from robot import CameraSpec

from ..auth import CurrentViewer
from ..models import AUTH_RESPONSES, CameraInfo, ErrorBody
from ..runtime import Runtime
from ._deps import RuntimeDep

router = APIRouter(tags=["cameras"], responses=AUTH_RESPONSES)
CameraName = Annotated[str, Path(min_length=1, max_length=64)]
NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorBody, "description": "no such camera (or no depth)"}
}


def _camera(
    cameras: dict[str, CameraSpec], name: str, kind: Literal["rgb", "depth"] | None = None
) -> CameraSpec:
    """The scene robot's camera of that name (404 naming the ones it has)."""
    if name not in cameras:
        raise HTTPException(404, f"unknown camera {name!r}; known: {', '.join(cameras)}")
    if kind == "depth" and cameras[name].kind != "depth":
        depth = [c for c, s in cameras.items() if s.kind == "depth"]
        raise HTTPException(404, f"camera {name!r} has no depth; depth cameras: {', '.join(depth)}")
    return cameras[name]


def _cameras(rt: Runtime) -> dict[str, CameraSpec]:
    return {c.name: c for c in rt.world.robot_spec.cameras}


def colour_map_depth(depth_m: np.ndarray, near_m: float = 0.3, far_m: float = 2.0) -> np.ndarray:
    """Depth as an RGB image (near = warm, far = cool, missing = black)."""
    x = np.clip((np.nan_to_num(depth_m, nan=far_m) - near_m) / (far_m - near_m), 0.0, 1.0)
    rgb = np.stack([1.0 - x, 1.0 - np.abs(2.0 * x - 1.0), x], axis=-1)
    rgb[~np.isfinite(depth_m)] = 0.0
    return np.asarray(rgb * 255, dtype=np.uint8)


@router.get("/api/cameras", response_model=list[CameraInfo])
def list_cameras(rt: RuntimeDep, _: CurrentViewer) -> list[CameraInfo]:
    return [
        CameraInfo(name=c.name, width=c.width, height=c.height, kind=c.kind)
        for c in rt.world.robot_spec.cameras
    ]


@router.get(
    "/api/cameras/{name}/image.jpg",
    response_class=Response,
    responses={**NOT_FOUND, 200: {"content": {"image/jpeg": {}}}},
)
def image(name: CameraName, rt: RuntimeDep, _: CurrentViewer) -> Response:
    if _camera(_cameras(rt), name).kind == "depth":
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
    _camera(_cameras(rt), name, "depth")
    d = rt.world.depth_image(name, noisy=True)
    mm = np.where(np.isfinite(d), np.clip(d * 1000.0, 0, 65535), 0).astype(np.uint16)
    buf = io.BytesIO()
    Image.fromarray(mm).save(buf, format="PNG")
    return Response(buf.getvalue(), media_type="image/png", headers={"Cache-Control": "no-store"})
