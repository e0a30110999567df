"""Transport guards: request-body cap, Host allow-list and same-origin checks."""

from __future__ import annotations

import json
from collections.abc import Awaitable, Callable, Iterable, MutableMapping
from typing import Any
from urllib.parse import urlsplit

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]

MAX_BODY_BYTES = 1 << 20


async def _reject(send: Send, status: int, detail: str) -> None:
    body = json.dumps({"detail": detail}).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
                (b"connection", b"close"),
            ],
        }
    )
    await send({"type": "http.response.body", "body": body})


def origin_allowed(origin: str | None, allowed_hosts: Iterable[str]) -> bool:
    """No Origin (a non-browser client) or an Origin whose host is one of ours."""
    if origin is None:
        return True
    host = urlsplit(origin).hostname
    return host is not None and host in set(allowed_hosts)


class GuardMiddleware:
    """Caps request bodies (413 before the rest is read: uvicorn itself has no limit) and
    refuses cross-site state-changing requests (a foreign Origin)."""

    def __init__(
        self, app: ASGIApp, allowed_hosts: list[str], max_body_bytes: int = MAX_BODY_BYTES
    ) -> None:
        self.app = app
        self.allowed_hosts = allowed_hosts
        self.max_body = max_body_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.decode().lower(): v.decode("latin-1") for k, v in scope["headers"]}
        if scope["method"] not in ("GET", "HEAD", "OPTIONS") and not origin_allowed(
            headers.get("origin"), self.allowed_hosts
        ):
            await _reject(send, 403, "cross-site request refused (Origin not allowed)")
            return
        length = headers.get("content-length")
        if length is not None:
            if not length.isdigit():
                await _reject(send, 400, "invalid Content-Length")
                return
            if int(length) > self.max_body:
                await _reject(send, 413, f"request body over {self.max_body} bytes")
                return
        # Read at most max_body + 1 bytes, then replay them: a chunked body can't lie its size.
        chunks: list[bytes] = []
        size = 0
        more = True
        while more:
            msg = await receive()
            if msg["type"] == "http.disconnect":
                return
            chunk = msg.get("body", b"")
            size += len(chunk)
            if size > self.max_body:
                await _reject(send, 413, f"request body over {self.max_body} bytes")
                return
            chunks.append(chunk)
            more = msg.get("more_body", False)
        body = b"".join(chunks)
        sent = False

        async def replay() -> Message:
            nonlocal sent
            if not sent:
                sent = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)
