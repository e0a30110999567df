"""Health (no token needed), browser login, and the audit log."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException, Query
from fastapi.responses import RedirectResponse

from robot import __version__

from ..auth import COOKIE, CurrentOperator
from ..models import AUTH_RESPONSES, ErrorBody, Health
from ._deps import RuntimeDep

router = APIRouter()


@router.get("/api/health", response_model=Health, tags=["system"])
def health(rt: RuntimeDep) -> Health:
    return Health(
        status="ok" if rt.running else "stopped",
        version=__version__,
        sim_time=rt.world.sim_time_s,
        estop=rt.world.estopped,
        mode=rt.settings.pacing,
        rtf=rt.rtf,
    )


@router.get(
    "/login",
    response_class=RedirectResponse,
    status_code=303,
    tags=["system"],
    responses={401: {"model": ErrorBody}, 422: {"model": ErrorBody}},
)
def login(rt: RuntimeDep, token: str = Query(..., min_length=1, max_length=256)) -> Any:
    """Exchange `?token=` for an HttpOnly SameSite cookie, then go to the console."""
    if rt.auth.role_of(token) is None:
        raise HTTPException(401, "invalid token")
    resp = RedirectResponse("/", status_code=303)
    # Not `Secure`: on plain http to loopback browsers would drop it. Behind TLS the proxy
    # should add Secure (see README, "Exposing bartop").
    resp.set_cookie(COOKIE, token, httponly=True, samesite="strict", path="/")
    return resp


@router.get("/api/audit", tags=["system"], responses=AUTH_RESPONSES)
def audit(
    rt: RuntimeDep, _: CurrentOperator, limit: int = Query(100, ge=1, le=1000)
) -> list[dict[str, Any]]:
    """The append-only log of operator actions, newest first."""
    return rt.store.audit_log(limit)
