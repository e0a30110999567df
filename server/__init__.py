"""The composition root: FastAPI app, runtime, CLI. Imports everything; nothing imports it."""

from .app import create_app
from .runtime import Runtime
from .settings import Settings

__all__ = ["Runtime", "Settings", "create_app"]
