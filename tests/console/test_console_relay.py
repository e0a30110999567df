"""The /viser/ relay: login required, viewers send camera moves only, share URLs dropped."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from pathlib import Path

import msgspec
import pytest
import viser
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketDenialResponse

from server import Settings, create_app

TOKEN = "relay-op-token"
PROTOCOL = [f"viser-v{viser.__version__}"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    data: Path = tmp_path_factory.mktemp("relay")
    settings = Settings(
        data_dir=data,
        realism="ideal",
        pacing="fast",
        token=TOKEN,
        viser_port=_free_port(),
        allowed_hosts=["testserver"],
    )
    with TestClient(create_app(settings)) as c:
        yield c


def _viewer(client: TestClient) -> dict[str, str]:
    return {"Authorization": f"Bearer {client.app.state.auth.issue('viewer')}"}  # type: ignore[attr-defined]


def _msg(kind: str, **fields: object) -> bytes:
    return msgspec.msgpack.encode({"type": kind, **fields})


def test_no_login_gives_401_on_http_and_websocket(client: TestClient) -> None:
    client.cookies.clear()
    assert client.get("/viser/").status_code == 401
    with (
        pytest.raises(WebSocketDenialResponse) as denied,
        client.websocket_connect("/viser/", subprotocols=PROTOCOL),
    ):
        pass
    assert denied.value.status_code == 401
    forged = {"Cookie": "bartop_session=forged"}
    assert client.get("/viser/", headers=forged).status_code == 401


def test_logged_in_gets_the_viser_client(client: TestClient) -> None:
    r = client.get("/viser/", headers={"Authorization": f"Bearer {TOKEN}"})
    assert r.status_code == 200 and "<html" in r.text.lower()


def test_viewer_clicks_are_dropped_and_camera_moves_pass(client: TestClient) -> None:
    stats = client.app.state.relay_stats  # type: ignore[attr-defined]
    before_fwd, before_click = stats.forwarded, stats.dropped.get("SceneNodeClickMessage", 0)
    with client.websocket_connect("/viser/", headers=_viewer(client), subprotocols=PROTOCOL) as ws:
        ws.receive_bytes()  # viser's first frame: the relay is connected end to end
        ws.send_bytes(
            _msg(
                "SceneNodeClickMessage",
                name="/world/hammer",
                instance_index=None,
                ray_origin=[0, 0, 0],
                ray_direction=[0, 0, 1],
                screen_pos=[0.5, 0.5],
            )
        )
        ws.send_bytes(_msg("GuiUpdateMessage", uuid="x", updates={"value": False}))
        ws.send_bytes(
            _msg(
                "ViewerCameraMessage",
                wxyz=[1, 0, 0, 0],
                position=[1, 1, 1],
                image_height=480,
                image_width=640,
                fov=1.0,
                near=0.01,
                far=100.0,
                look_at=[0, 0, 0],
                up_direction=[0, 0, 1],
            )
        )
        ws.receive_bytes()
    assert stats.dropped.get("SceneNodeClickMessage", 0) == before_click + 1
    assert stats.dropped.get("GuiUpdateMessage", 0) >= 1
    assert stats.forwarded == before_fwd + 1


def test_share_url_requests_are_dropped_even_for_operators(client: TestClient) -> None:
    stats = client.app.state.relay_stats  # type: ignore[attr-defined]
    before = stats.dropped.get("ShareUrlRequest", 0)
    with client.websocket_connect(
        "/viser/", headers={"Authorization": f"Bearer {TOKEN}"}, subprotocols=PROTOCOL
    ) as ws:
        ws.receive_bytes()
        ws.send_bytes(_msg("ShareUrlRequest"))
        ws.send_bytes(_msg("ShareUrlRequest"))
        ws.receive_bytes()
    assert stats.dropped.get("ShareUrlRequest", 0) == before + 2


def test_foreign_origin_is_refused(client: TestClient) -> None:
    with (
        pytest.raises(WebSocketDenialResponse) as denied,
        client.websocket_connect(
            "/viser/",
            headers={"Authorization": f"Bearer {TOKEN}", "Origin": "http://evil.example"},
            subprotocols=PROTOCOL,
        ),
    ):
        pass
    assert denied.value.status_code == 403
