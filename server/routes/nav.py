"""The mobile base: its static map (for the console's map panel) and its navigation status."""

from __future__ import annotations

from typing import Any, Literal

from fastapi import APIRouter, HTTPException
from pydantic import BaseModel

from ..auth import CurrentViewer
from ..base_feed import has_base
from ..models import AUTH_RESPONSES, ErrorBody
from ._deps import RuntimeDep

router = APIRouter(tags=["navigation"], responses=AUTH_RESPONSES)

NO_BASE: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorBody, "description": "the scene's robot has no mobile base"}
}


class ZonePublic(BaseModel):
    name: str
    pose: list[float]  # x [m], y [m], yaw [rad]
    half_xy_m: list[float]


class MapPublic(BaseModel):
    """The static occupancy map the navigator plans and localises on. `runs` are row-major
    run lengths over `height` rows of `width` cells, alternating free and occupied and
    starting with free (possibly 0); row 0 is the one at y = origin, cell (ix, iy) covers
    origin + [ix, ix + 1) x [iy, iy + 1) cells of `resolution_m`."""

    scene: str
    resolution_m: float
    origin_xy_m: list[float]
    width: int
    height: int
    extent_m: list[float]  # x_min, x_max, y_min, y_max [m]
    encoding: Literal["rle"]
    runs: list[int]
    footprint_m: list[list[float]]  # the base's body-frame rectangles: x_min, x_max, y_min, y_max
    pallet_half_xy_m: list[float]  # a pallet's half extents along its own x and y [m]
    zones: list[ZonePublic]


class TrackingPublic(BaseModel):
    t_s: float
    along_m: float
    cross_m: float
    heading_rad: float


class DetectionPublic(BaseModel):
    pose: list[float]
    usable: bool


class BasePublic(BaseModel):
    """The `base` event's data: true pose, drive, and the running job's navigation."""

    scene: str
    job_id: int | None
    pose: list[float]  # true x [m], y [m], yaw [rad]
    speed_m_s: float
    steer_rad: float
    fork_lift_m: float
    mode: str  # idle | localising | tracking | arrived | lost | stopped
    estimate: list[float] | None  # the localised pose
    goal: list[float] | None
    path: list[list[float]]  # the reference path's (x, y), thinned
    path_rev: int
    tracking: TrackingPublic | None
    detection: DetectionPublic | None


def _require_base(rt: Any) -> None:
    if not has_base(rt.world):
        raise HTTPException(
            404, f"scene {rt.world.scene!r} has no mobile base (the warehouse scene has one)"
        )


@router.get("/api/map", response_model=MapPublic, responses=NO_BASE)
def get_map(rt: RuntimeDep, _: CurrentViewer) -> MapPublic:
    """The static map (walls, racks; no pallets or people), run-length encoded, with the
    scene's named zones."""
    _require_base(rt)
    return MapPublic.model_validate(rt.map_cache.get(rt.world))


@router.get("/api/base", response_model=BasePublic, responses=NO_BASE)
def get_base(rt: RuntimeDep, _: CurrentViewer) -> BasePublic:
    """What the `base` event carries, now (a client that just connected, or polls)."""
    _require_base(rt)
    return BasePublic.model_validate(rt.base_feed.event(rt.world, rt.jobs.active))
