"""The live event stream: state, tree, tree_delta, job, announce, log, estop, executor, ..."""

from __future__ import annotations

import asyncio
import json

from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from fastapi.responses import JSONResponse

from ..auth import request_token
from ..events import MailboxOverflow
from ..runtime import Runtime
from ..security import origin_allowed

router = APIRouter(tags=["events"])


@router.websocket("/api/events")
async def events(ws: WebSocket) -> None:
    """Authenticated (token or cookie) and same-origin checks happen before the handshake."""
    rt: Runtime = ws.app.state.runtime
    token = request_token(ws) or ws.query_params.get("token")
    if not origin_allowed(ws.headers.get("origin"), rt.settings.hosts()):
        await ws.send_denial_response(JSONResponse({"detail": "Origin not allowed"}, 403))
        return
    if rt.auth.role_of(token) is None:
        await ws.send_denial_response(JSONResponse({"detail": "missing or invalid token"}, 401))
        return
    await ws.accept()
    box = rt.hub.subscribe(asyncio.get_running_loop())
    # A new client first gets the current job and its tree, so it can draw without waiting.
    active = rt.jobs.active
    if active is not None:
        snap = active.executor.snapshot()
        await ws.send_text(
            json.dumps({"type": "tree", "t": rt.world.now(), "data": {**snap, "job_id": active.id}})
        )
    await ws.send_text(
        json.dumps({"type": "estop", "t": rt.world.now(), "data": {"estop": rt.world.estopped}})
    )
    await _send_safety(ws, rt)
    reader = asyncio.create_task(_drain_incoming(ws))
    try:
        while not reader.done():
            getter = asyncio.create_task(box.get_batch())
            done, _ = await asyncio.wait({getter, reader}, return_when=asyncio.FIRST_COMPLETED)
            if getter not in done:
                getter.cancel()
                break
            try:
                batch = getter.result()
            except MailboxOverflow:
                # Try-again-later: its client reconnects and re-reads state through REST.
                await ws.close(code=1013, reason="too slow: reconnect and re-read the jobs")
                break
            for text in batch:
                await ws.send_text(text)
    except (WebSocketDisconnect, RuntimeError):
        pass
    finally:
        rt.hub.unsubscribe(box)
        reader.cancel()


async def _send_safety(ws: WebSocket, rt: Runtime) -> None:
    """A new client gets the safety layer's current status at once (fields, state, limits),
    as it gets the e-stop: the `safety` stream itself only carries changes."""
    status = rt.world.safety_status()
    if status is not None:
        await ws.send_text(
            json.dumps({"type": "safety", "t": status.t_s, "data": status.to_dict()})
        )


async def _drain_incoming(ws: WebSocket) -> None:
    """The stream is one-way; reading notices when the client goes away."""
    try:
        while True:
            await ws.receive_text()
    except (WebSocketDisconnect, RuntimeError):
        return
