"""The task catalog with each task's params JSON schema."""

from __future__ import annotations

from fastapi import APIRouter

from tasks import CATALOG

from ..auth import CurrentViewer
from ..models import AUTH_RESPONSES, TaskInfo

router = APIRouter(tags=["tasks"], responses=AUTH_RESPONSES)


@router.get("/api/tasks", response_model=list[TaskInfo])
def list_tasks(_: CurrentViewer) -> list[TaskInfo]:
    return [
        TaskInfo(
            name=t.name, title=t.title, description=t.description, params_schema=t.params_schema()
        )
        for t in CATALOG
    ]
