"""The job queue as a whole: paused after an unclean stop until an operator resumes it."""

from __future__ import annotations

from fastapi import APIRouter

from ..auth import CurrentOperator, CurrentViewer
from ..models import AUTH_RESPONSES, ExecutorStatus
from ._deps import RuntimeDep

router = APIRouter(tags=["executor"], responses=AUTH_RESPONSES)


def _status(rt: RuntimeDep) -> ExecutorStatus:
    j = rt.jobs
    return ExecutorStatus(
        paused=j.queue_paused,
        reason=j.queue_paused_reason,
        current_job=None if j.active is None else j.active.id,
    )


@router.get("/api/executor", response_model=ExecutorStatus)
def get_executor(rt: RuntimeDep, _: CurrentViewer) -> ExecutorStatus:
    return _status(rt)


@router.post("/api/executor/pause", response_model=ExecutorStatus)
def pause_queue(rt: RuntimeDep, who: CurrentOperator) -> ExecutorStatus:
    """Start no further queued job (the running one carries on)."""
    rt.jobs.set_queue_paused(True, who.role, "paused by an operator")
    return _status(rt)


@router.post("/api/executor/resume", response_model=ExecutorStatus)
def resume_queue(rt: RuntimeDep, who: CurrentOperator) -> ExecutorStatus:
    rt.jobs.set_queue_paused(False, who.role)
    return _status(rt)
