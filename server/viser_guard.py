"""Closes viser's side door: its port answers only requests that carry this run's relay secret.

viser 1.1.1 has no authentication and no Origin check of its own, and a loopback port is
reachable by every local user and by any web page the operator opens. So the relay sends a
per-run secret header with every request it makes to viser, and viser's websockets server is
started with a `process_request` hook that refuses (403, at the HTTP handshake, before any
scene data) every request without it. viser offers no hook of its own for this, so the
console is built while `websockets.asyncio.server.serve` is wrapped; the wrap is checked to have
taken effect, so a viser that starts its server some other way fails loudly instead of
silently serving an open port.
"""

from __future__ import annotations

import hmac
import http
import secrets
import threading
from collections.abc import Callable
from typing import Any, TypeVar

RELAY_HEADER = "X-Bartop-Relay"
REFUSED_TEXT = "viser is reached only through bartop's /viser/ relay: open the console URL\n"

T = TypeVar("T")
_patch_lock = threading.Lock()


class ViserGuardError(RuntimeError):
    """The relay secret could not be enforced on viser's port."""


def new_secret() -> str:
    return secrets.token_urlsafe(32)


def secret_ok(presented: str | None, secret: str) -> bool:
    if presented is None:
        return False
    # compare_digest raises on non-ASCII str: compare bytes (a header is latin-1 on the wire).
    return hmac.compare_digest(presented.encode("latin-1", "replace"), secret.encode())


def guarded_process_request(
    secret: str, inner: Callable[[Any, Any], Any] | None
) -> Callable[[Any, Any], Any]:
    """A websockets `process_request` that refuses requests without the secret, then defers
    to viser's own handler (its static files) for the rest."""

    def check(connection: Any, request: Any) -> Any:
        if not secret_ok(request.headers.get(RELAY_HEADER), secret):
            return connection.respond(http.HTTPStatus.FORBIDDEN, REFUSED_TEXT)
        return None if inner is None else inner(connection, request)

    return check


def build_guarded(factory: Callable[[], T], secret: str) -> T:
    """Run `factory` (which starts a ViserServer) with the secret enforced on its port, and
    with viser's start-up banner (its own, unauthenticated URL) kept off the terminal."""
    import rich
    import websockets.asyncio.server as ws_server

    original = ws_server.serve
    wrapped: list[int] = []

    def serve(handler: Any, *args: Any, process_request: Any = None, **kw: Any) -> Any:
        wrapped.append(1)
        return original(
            handler, *args, process_request=guarded_process_request(secret, process_request), **kw
        )

    console = rich.get_console()
    with _patch_lock:
        ws_server.serve = serve  # type: ignore[misc,assignment]
        was_quiet, console.quiet = console.quiet, True
        try:
            built = factory()
        finally:
            ws_server.serve = original  # type: ignore[misc]
            console.quiet = was_quiet
    if not wrapped:
        stop = getattr(getattr(built, "server", None), "stop", None)
        if callable(stop):
            stop()
        raise ViserGuardError(
            "viser did not start through websockets.asyncio.server.serve, so its port can't be "
            "closed to everyone but the relay; refusing to run the 3-D console (set "
            "BARTOP_CONSOLE=false, or pin viser==1.1.1)"
        )
    return built
