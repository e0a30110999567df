"""FastAPI application factory: the REST API and event stream over the Runtime."""

from __future__ import annotations

from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from importlib import resources
from typing import Any

from fastapi import FastAPI, Query, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, RedirectResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.middleware.trustedhost import TrustedHostMiddleware

from robot import __version__

from .auth import COOKIE
from .relay import RelayStats
from .relay import router as relay_router
from .routes import ROUTERS
from .runtime import Runtime
from .security import GuardMiddleware
from .settings import Settings


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the app; the Runtime (world, job queue, loop thread) lives with its lifespan."""
    settings = settings or Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        rt = Runtime(settings)
        app.state.runtime = rt
        app.state.auth = rt.auth
        rt.start()
        try:
            yield
        finally:
            rt.stop()

    app = FastAPI(
        title="bartop",
        version=__version__,
        lifespan=lifespan,
        description="Operator console and autonomy stack for a simulated ARM-S robot.",
    )
    hosts = settings.hosts()
    app.add_middleware(GuardMiddleware, allowed_hosts=hosts)
    app.add_middleware(TrustedHostMiddleware, allowed_hosts=hosts)
    for router in ROUTERS:
        app.include_router(router)
    app.include_router(relay_router)
    app.state.relay_stats = RelayStats()
    app.mount("/static", StaticFiles(directory=str(resources.files("static"))), name="static")

    @app.exception_handler(RequestValidationError)
    async def invalid_request(_: Request, exc: RequestValidationError) -> JSONResponse:
        errors = jsonable_encoder(exc.errors())
        parts = [f"{'.'.join(str(x) for x in e['loc'])}: {e['msg']}" for e in errors]
        return JSONResponse(
            {"detail": "invalid request: " + "; ".join(parts), "errors": errors}, status_code=422
        )

    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    def index(request: Request, token: str | None = Query(None, max_length=256)) -> Response:
        if token is not None:  # `/?token=` logs in: set the cookie, drop the token from the URL
            resp = RedirectResponse("/", status_code=303)
            if request.app.state.auth.role_of(token) is not None:
                resp.set_cookie(COOKIE, token, httponly=True, samesite="strict", path="/")
            return resp
        page = resources.files("static") / "index.html"
        if page.is_file():
            return HTMLResponse(page.read_text())
        return HTMLResponse(_PLACEHOLDER)

    return app


_PLACEHOLDER: Any = """<!doctype html><title>bartop</title>
<p>bartop API is running: see <a href="/docs">/docs</a>.</p>"""
