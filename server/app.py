"""FastAPI application factory: the REST API over the Runtime."""

from __future__ import annotations

from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI, Request

from robot import __version__

from .runtime import Runtime
from .settings import Settings


def create_app(settings: Settings | None = None, runtime: Runtime | None = None) -> FastAPI:
    """Build the app; the Runtime starts with the app's lifespan and stops with it."""
    settings = settings or Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        rt = runtime or Runtime(settings)
        app.state.runtime = rt
        rt.start()
        try:
            yield
        finally:
            rt.stop()

    app = FastAPI(title="bartop", version=__version__, lifespan=lifespan)

    @app.get("/api/health")
    def health(request: Request) -> dict[str, Any]:
        rt: Runtime = request.app.state.runtime
        return {
            "status": "ok" if rt.running else "stopped",
            "version": __version__,
            "sim_time": rt.latest_state.t_s,
            "estop": rt.world.estopped,
            "mode": rt.settings.pacing,
        }

    @app.get("/api/robot")
    def robot_state(request: Request) -> dict[str, Any]:
        rt: Runtime = request.app.state.runtime
        return rt.latest_state.to_dict()

    return app
