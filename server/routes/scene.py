"""The scene: objects with their true poses, and reset (only when no job runs)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException

from ..auth import CurrentOperator, CurrentViewer
from ..jobs import JobError
from ..models import AUTH_RESPONSES, ErrorBody, Scene, SceneReset
from ._deps import RuntimeDep

router = APIRouter(tags=["scene"], responses=AUTH_RESPONSES)


@router.get("/api/scene", response_model=Scene)
def get_scene(rt: RuntimeDep, _: CurrentViewer) -> Any:
    return rt.scene()


@router.post(
    "/api/scene/reset",
    response_model=Scene,
    responses={409: {"model": ErrorBody}, 422: {"model": ErrorBody}},
)
def reset_scene(body: SceneReset, rt: RuntimeDep, who: CurrentOperator) -> Any:
    try:
        rt.reset_scene(body.scene, body.seed, who.role)
    except JobError as exc:
        raise HTTPException(exc.status, exc.message) from None
    return rt.scene()
