"""The /viser/ relay: viser has no authentication and no Origin check, so the browser reaches
it only through here. HTTP and websocket need the login; viewers may only move the camera;
share-URL requests (viser's public tunnel) are dropped for everyone."""

from __future__ import annotations

import asyncio
import contextlib
from dataclasses import dataclass, field

import httpx
import msgspec
import websockets
from fastapi import APIRouter, HTTPException, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import JSONResponse, Response

from .auth import request_token
from .security import origin_allowed
from .viser_guard import RELAY_HEADER

router = APIRouter(include_in_schema=False)

ALWAYS_DROPPED = frozenset({"ShareUrlRequest", "ShareUrlDisconnect"})
VIEWER_ALLOWED = frozenset({"ViewerCameraMessage"})


@dataclass
class RelayStats:
    forwarded: int = 0
    dropped: dict[str, int] = field(default_factory=dict)

    def drop(self, kind: str) -> None:
        self.dropped[kind] = self.dropped.get(kind, 0) + 1


def message_type(raw: bytes) -> str:
    """The `type` of a viser client message (msgpack); '?' when it can't be read."""
    try:
        msg = msgspec.msgpack.decode(raw)
    except msgspec.DecodeError:
        return "?"
    return str(msg.get("type", "?")) if isinstance(msg, dict) else "?"


def allowed(kind: str, role: str) -> bool:
    if kind in ALWAYS_DROPPED:
        return False
    return role == "operator" or kind in VIEWER_ALLOWED


def _viser_port(request: Request | WebSocket) -> int:
    port = request.app.state.runtime.settings.viser_port
    if request.app.state.runtime.console is None:
        raise HTTPException(503, "the 3-D console is not running")
    return int(port)


@router.get("/viser")
@router.get("/viser/{path:path}")
async def viser_http(request: Request, path: str = "") -> Response:
    if request.app.state.auth.role_of(request_token(request)) is None:
        return JSONResponse({"detail": "log in first: open the console URL with ?token="}, 401)
    port = _viser_port(request)
    secret = request.app.state.runtime.viser_secret
    async with httpx.AsyncClient(timeout=10.0) as client:
        upstream = await client.get(
            f"http://127.0.0.1:{port}/{path}",
            params=dict(request.query_params),
            headers={RELAY_HEADER: secret},
        )
    headers = {
        k: v
        for k, v in upstream.headers.items()
        if k.lower() in ("content-type", "cache-control", "etag", "last-modified")
    }
    return Response(upstream.content, status_code=upstream.status_code, headers=headers)


@router.websocket("/viser")
@router.websocket("/viser/")
async def viser_ws(ws: WebSocket) -> None:
    rt = ws.app.state.runtime
    if not origin_allowed(ws.headers.get("origin"), rt.settings.hosts()):
        await ws.send_denial_response(JSONResponse({"detail": "Origin not allowed"}, 403))
        return
    role = ws.app.state.auth.role_of(request_token(ws))
    if role is None:
        await ws.send_denial_response(JSONResponse({"detail": "log in first"}, 401))
        return
    if rt.console is None:
        await ws.send_denial_response(JSONResponse({"detail": "3-D console not running"}, 503))
        return
    stats: RelayStats = ws.app.state.relay_stats
    protocols = ws.scope.get("subprotocols") or []
    async with websockets.connect(
        f"ws://127.0.0.1:{rt.settings.viser_port}/",
        subprotocols=protocols or None,
        max_size=None,
        compression=None,
        close_timeout=1.0,  # viser is in-process: a close it does not answer in 1 s never comes
        additional_headers={RELAY_HEADER: rt.viser_secret},
    ) as upstream:
        await ws.accept(subprotocol=upstream.subprotocol)

        async def client_to_viser() -> None:
            while True:
                msg = await ws.receive()
                if msg["type"] == "websocket.disconnect":
                    return
                raw = msg.get("bytes")
                if raw is None:
                    continue
                kind = message_type(raw)
                if allowed(kind, role):
                    stats.forwarded += 1
                    await upstream.send(raw)
                else:
                    stats.drop(kind)

        async def viser_to_client() -> None:
            async for data in upstream:
                if isinstance(data, bytes):
                    await ws.send_bytes(data)
                else:
                    await ws.send_text(data)

        tasks = [asyncio.create_task(client_to_viser()), asyncio.create_task(viser_to_client())]
        with contextlib.suppress(WebSocketDisconnect, websockets.ConnectionClosed, RuntimeError):
            done, pending = await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
            for t in pending:
                t.cancel()
            for t in done:
                t.result()
    with contextlib.suppress(RuntimeError):
        await ws.close()
